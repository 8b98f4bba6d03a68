"""The rare-event assessment: subset simulation (docs/rare-events.md).

:func:`assess_subset` (``mops assess --method subset``) measures each quantity's probability of passing
its limit by subset simulation, through the analysis's standard-normal path (its ``from_normals``
attribute, which brings the estimator), the normal-model assessment (:func:`mops.commands.assess.normal.assess`)
beside.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from mops.commands.assess import memory
from mops.commands.assess.budget import SUBSET_P0, _next_wave, _spent, landings_for_target
from mops.commands.assess.folder import AssessError, assessed, say
from mops.commands.assess.landings import LandingRecord, failure_counts, level_value, limit_state_of
from mops.commands.assess.normal import Assessment, assess
from mops.core.batching import worker_threads
from mops.core.functions import resolve_function
from mops.engine.parallel import Parallelism
from mops.runfile import (
    ADDED,
    AssessmentConfig,
    AssessQuantityConfig,
    LoadedRun,
    tuning_seeds,
)

__all__ = ["SubsetAssessment", "assess_subset", "sd_log10", "verdict", "estimate_verdict", "shown_verdict"]

SUBSET_FLOOR = 1e-9  # below this 95 % bound a quantity is answered "P below the bound"
SUBSET_KEEP = 5  # lowest-margin landings kept per quantity, their vectors stored for replay
SUBSET_PROBE_N = 500
"""Samples per level of the first estimate of every quantity: enough to bound a quantity below
:data:`SUBSET_FLOOR` (ten levels, CoV about 0.8 at 1e-10: bound 3e-10) or to locate its probability,
which sets the N of the second estimate (:func:`subset_n_per_level`)."""
def verdict(p95: float, p05: float | None, allowed: float) -> str:
    """A quantity's verdict from its estimate's one-sided 95 % bounds and its ``allowed`` probability: ``met``
    (the upper bound below it), ``not met`` (the lower bound above it) or ``undecided`` (between the bounds:
    more landings decide)."""
    if p95 < allowed:
        return "met"
    return "not met" if p05 is not None and p05 > allowed else "undecided"


def estimate_verdict(res: Any, allowed: float) -> str:
    """The :func:`verdict` of a subset estimate ``res`` (a :class:`criteria.rare.SubsetResult`) by its bounds."""
    return verdict(float(res.upper95), res.lower95, allowed)


def shown_verdict(verdict_: str) -> str:
    """A verdict as the tables and figures write it: ``met``, ``NOT MET``, ``UNDECIDED``."""
    return verdict_ if verdict_ == "met" else verdict_.upper()


def sd_log10(cov: float | None) -> float | None:
    """Standard deviation of log10 of a log-normal estimate of coefficient of variation ``cov`` [decades]:
    sqrt(ln(1 + cov^2)) / ln 10 (a CoV of 1.1e15 is a spread of 3.6 decades); None for None."""
    return None if cov is None else float(np.sqrt(np.log1p(cov * cov)) / np.log(10.0))


@dataclass
class SubsetAssessment:
    """The outcome of :func:`assess_subset`: per quantity a row (``rows``: p, cov, p95, landings, the
    levels, the lowest-margin landings and their replay), the normal-model assessment beside
    (``normal``, an :class:`Assessment` of the block's landings), ``landings_total`` (landings flown for
    the subset estimates, level 0 counted once per N) and ``seconds``."""

    run: str
    step: str
    case: str
    seed: int
    target_cov: float
    max_landings: int
    rows: list[dict[str, Any]]
    normal: Assessment | None
    landings_total: int
    seconds: dict[str, float] = field(default_factory=dict)
    failed_landings: str = "beyond"
    first_landings: int | None = None

    @property
    def passed(self) -> bool:
        """Every quantity's one-sided 95 % bound below its probability."""
        return all(r["met"] for r in self.rows)

    @property
    def summary(self) -> dict[str, Any]:
        """The ``--json`` line: per quantity ``p_``, ``cov_``, ``sd_log10_`` (the spread in decades), ``p95_``
        (cov, sd and p None when only bounded), ``p05_`` (the one-sided 95 % lower bound, None when bounded),
        ``verdict_`` (:func:`verdict`), ``landings_for_target_`` (what an estimate at the target CoV would take,
        :func:`~mops.commands.assess.budget.landings_for_target`; None at the target or bounded),
        ``landings_total``, ``seed``, the normal-model ``lim_`` beside, ``pass``."""
        out: dict[str, Any] = {"method": "subset", "seed": self.seed, "failed_landings": self.failed_landings,
                               "first_landings": self.first_landings, "landings_total": self.landings_total}
        for r in self.rows:
            out.update({f"p_{r['quantity']}": r["p"], f"cov_{r['quantity']}": r["cov"],
                        f"sd_log10_{r['quantity']}": r["sd_log10"], f"p95_{r['quantity']}": r["p95"],
                        f"p05_{r['quantity']}": r["p05"], f"verdict_{r['quantity']}": r["verdict"],
                        f"landings_for_target_{r['quantity']}": r["landings_for_target"]})
        if self.normal is not None:
            out.update({k: v for k, v in self.normal.summary.items() if k.startswith("lim_")})
            out["pass_normal"] = self.normal.passed
        out["pass"] = self.passed
        return out



def _rare_path(loaded: LoadedRun, block: AssessmentConfig) -> tuple[Any, dict[str, Any]]:
    """The analysis's standard-normal path (its ``from_normals`` attribute, as ``batched`` is one) and the
    analysis's arguments without the (seed, index) ones."""
    spec = loaded.config.analyses[block.analysis]
    rare = getattr(resolve_function(spec.function), "from_normals", None)
    if rare is None:
        raise AssessError(f"analysis {spec.function!r} takes no vectors of standard normals (no from_normals): "
                          "--method subset needs them (docs/rare-events.md)")
    args = {k: v for k, v in {**spec.args, **block.args}.items() if k not in ("n", "seed", "first", "indices", "log")}
    return rare, args



@dataclass
class _Flight:
    """The final design's landings as the estimates fly them: the analysis's standard-normal path ``rare``
    with its arguments ``args``, the ``design`` (held tunables beneath), the case's parameters, the
    normals per landing, the block's quantities, the run folder (absolute: workers load it), the records'
    folder ``root`` and how failed landings count (``beyond``)."""

    rare: Any
    args: dict[str, Any]
    design: dict[str, float]
    case_params: dict[str, float]
    dimension: int
    quantities: Mapping[str, AssessQuantityConfig]
    run_dir: str
    root: Path
    beyond: bool
    first: int | None = None

    def level0(self, n: int) -> int:
        """Level 0's landings of an estimate at N = ``n``: N, or the shared level 0's."""
        return n if self.first is None else self.first

    def record(self, name: str, n: int, pending: dict[str, Any] | None = None) -> LandingRecord:
        """The record of quantity ``name``'s estimate at N = ``n`` (level 0 in the folder shared by every
        quantity at that N)."""
        tag = "" if self.first is None else f"_f{self.first}"
        return LandingRecord(self.root / f"{name}_n{n}{tag}{'' if self.beyond else '_within'}", self.level0_folder(n),
                             self.quantities[name], {} if pending is None else pending, self.beyond)

    def level0_folder(self, n: int) -> Path:
        """Where level 0 of the estimates at N = ``n`` is recorded (shared by all that read it)."""
        return self.root / (f"level0_n{n}" if self.first is None else f"level0_f{self.first}_b{SUBSET_PROBE_N}")


def _flight(folder: Any, loaded: LoadedRun, block: AssessmentConfig, seed: int, beyond: bool,
            first: int | None = None) -> tuple[_Flight, Any, str, LoadedRun]:
    """The :class:`_Flight` of a run folder's final design, with its last step, case and the run loaded with
    the cases the steps added."""
    done = folder.step(-1)
    added = {c: p for s in folder.steps for c, p in (s.added_cases or {}).items()}
    loaded = loaded.with_cases(added, ADDED)
    case = block.case or loaded.case_names(loaded.config.steps[done.index].cases)[0]
    rare, args = _rare_path(loaded, block)
    # the held tunables beneath the design's, as the engine passes them
    flight = _Flight(rare, args, {**done.held.values, **done.values},
                     dict(loaded.cases[case].params), int(rare.dimension(**args)), block.quantities,
                     str(Path(folder.path).resolve()), folder.path / "assess" / "subset" / f"seed{seed}", beyond, first)
    return flight, done, case, loaded


def _estimate(flight: _Flight, name: str, n: int, budget: int, seed: int,
              stream: TextIO | None) -> tuple[Any, float]:
    """Quantity ``name``'s subset estimate at N = ``n`` with at most ``budget`` landings besides level 0
    (read from the record when another estimate flew it: one at that N, or any with a shared level 0),
    recorded; its result and seconds."""
    q = flight.quantities[name]
    pending: dict[str, Any] = {}
    record = flight.record(name, n, pending)

    def limit_state(u: np.ndarray) -> np.ndarray:
        values, failed, _ = flight.rare(flight.design, flight.case_params, u, **flight.args)
        pending["batch"] = (values, failed)
        return limit_state_of(q, values, failed, flight.beyond)

    say(stream, f"{name}: subset simulation, N = {n} per level, at most {budget} landings past level 0, "
                f"d = {flight.dimension} ...")
    t1 = time.perf_counter()
    shared = {} if flight.first is None else {"n_first": flight.first, "first_batch": SUBSET_PROBE_N}

    def progress(level: Any, reached: float, spent: int) -> None:
        say(stream, f"{name}: level {level.index} at {level_value(q, level.b):.4g} {q.unit}: P = {reached:.3g} "
                    f"beyond it, {spent} landings, {time.perf_counter() - t1:.0f} s")

    res = flight.rare.subset(limit_state, flight.dimension, seed=seed, n_per_level=n, p0=SUBSET_P0,
                             max_evaluations=budget + flight.level0(n), floor=SUBSET_FLOOR, keep=SUBSET_KEEP,
                             record=record, progress=progress, **shared)
    say(stream, f"{name}: " + (f"P = {res.probability:.3g}, CoV {res.cov:.2f}" if not res.bounded else "bounded")
         + f", 95 % bound {res.upper95:.3g}, {res.evaluations} landings, {time.perf_counter() - t1:.0f} s")
    return res, time.perf_counter() - t1


def _estimate_job(run_dir: str, seed: int, beyond: bool, first: int | None, name: str, n: int,
                  budget: int) -> tuple[Any, float]:
    """:func:`_estimate` in a parallel worker (one thread: the workers are the parallel level), the run
    folder loaded there; its records written into the run folder, which the worker must see."""
    worker_threads(1)
    folder, loaded, block = assessed(run_dir)
    return _estimate(_flight(folder, loaded, block, seed, beyond, first)[0], name, n, budget, seed, sys.stderr)


def _fly(flight: _Flight, wave: list[tuple[str, int, int]], seed: int, parallel: Parallelism,
         stream: TextIO | None) -> list[tuple[Any, float]]:
    """The estimates (quantity, N, budget past level 0) of ``wave``: in turn, or on the workers
    :func:`memory.jobs_for` gives (each N's level 0 flown first, once, in this process, so that the workers
    read it); the same numbers either way. Refused before anything is flown where an estimate would not fit
    in the memory it runs in (this machine's, or the Dask workers' limit: :func:`memory.refuse_beyond`)."""
    jobs = memory.jobs_for(wave, flight.dimension, parallel, stream)
    if jobs == 1:
        return [_estimate(flight, name, n, budget, seed, stream) for name, n, budget in wave]
    from joblib import Parallel, delayed

    with parallel.context() as client:
        if client is not None:
            memory.refuse_on_dask(wave, flight.dimension, client)
        first_at: dict[Path, tuple[str, int]] = {}
        for name, n, _ in wave:
            first_at.setdefault(flight.level0_folder(n), (name, n))
        for name, n in first_at.values():
            say(stream, f"level 0 of N = {n}: {flight.level0(n)} landings, read by every estimate that shares "
                        "it ...")
            _estimate(flight, name, n, 0, seed, None)  # level 0 only (the budget past it 0), or read from the record
        say(stream, f"{len(wave)} estimates on {jobs} {parallel.backend} workers ...")
        calls = [delayed(_estimate_job)(flight.run_dir, seed, flight.beyond, flight.first, name, n, budget)
                 for name, n, budget in wave]
        return list(Parallel(n_jobs=jobs, backend=parallel.joblib_backend)(calls))


def assess_subset(run_dir: str | Path, *, target_cov: float = 0.3, max_landings: int = 60_000,
                  seed: int | None = None, allow_tuning_seed: bool = False, landings: int | None = None,
                  normal: bool = True, failed_landings: str = "beyond", quantities: list[str] | None = None,
                  first_landings: int | None = None, jobs: int = 1, backend: str = "loky", scheduler: str | None = None,
                  stream: TextIO | None = sys.stderr) -> SubsetAssessment:
    """P(beyond the limit) of every quantity of a run's assessment block at its final design by subset
    simulation (docs/rare-events.md), resumable from ``RUN_DIR/assess/subset/``.

    Parameters
    ----------
    run_dir
        The run folder (as :func:`assess`).
    target_cov
        Coefficient of variation aimed at: sets the samples per level (:func:`subset_n_per_level`).
    max_landings
        Most landings of all quantities together (level 0 of an N counted once): the first estimates at
        most an equal share each, then further ones in waves, each planned from what the ones before it left
        (:func:`_next_wave`) and from its quantity's latest estimate (at a larger N), the quantities
        whose verdict is undecided first, until every quantity is at the target or the budget affords no more.
    seed
        Seeds the chains; default the block's seed (a tuning seed is refused unless ``allow_tuning_seed``).
    landings, normal
        The normal-model assessment beside (:func:`assess` on ``landings``), unless ``normal`` is False.
    failed_landings
        ``"beyond"``: a diverged landing counts as beyond every limit (conservative), one still in the air
        at the end by what is known of it (:func:`~mops.commands.assess.landings.limit_state_of`: long, not
        short; within the limits of its unknown quantities, counted in ``failed_kinds``); ``"within"``: every
        failed landing as within (P of the quantity among landings that touched down; records in
        ``<quantity>_n<N>_within``).
    quantities
        The block's quantities to estimate (default all).
    first_landings
        A level 0 of this many crude Monte Carlo landings (a multiple of :data:`SUBSET_PROBE_N`), flown once and
        shared by every estimate, which seeds its chains with its p0 N lowest (so it starts p0 N /
        ``first_landings`` down, not p0): the first levels without chains (docs/rare-events.md). None: each
        estimate's level 0 is its N (shared by the estimates at that N).
    jobs, backend, scheduler
        Estimates run at once on ``jobs`` workers (``-1``: all cores) of joblib's ``backend`` (``"loky"``,
        or ``"dask"``: a cluster at ``scheduler``, a local one if None; its workers must see the run
        folder); the numbers do not depend on them.
    stream
        Progress lines (None: none).

    Returns
    -------
    SubsetAssessment
    """
    if not 0.0 < target_cov < 1.0:
        raise AssessError(f"--target-cov must lie in (0, 1), not {target_cov}")
    if failed_landings not in ("beyond", "within"):
        raise AssessError(f"failed landings count as 'beyond' or 'within' the limits, not {failed_landings!r}")
    folder, loaded, block = assessed(run_dir)
    seed = block.seed if seed is None else int(seed)
    used = tuning_seeds(loaded.config, block.analysis)
    if seed in used and not allow_tuning_seed:
        raise AssessError(f"seed {seed} is a seed the run tuned {block.analysis!r} with ({sorted(used)}): give "
                          "another --seed, or --allow-tuning-seed")
    names = list(block.quantities) if quantities is None else list(quantities)
    unknown = set(names) - set(block.quantities)
    if unknown:
        raise AssessError(f"no quantities {sorted(unknown)} in the assessment block ({sorted(block.quantities)})")
    parallel = Parallelism(jobs, backend, scheduler)
    if first_landings is not None and (first_landings < SUBSET_PROBE_N or first_landings % SUBSET_PROBE_N
                                       or first_landings >= max_landings):
        raise AssessError(f"--first-landings must be a multiple of {SUBSET_PROBE_N} below --max-landings "
                          f"({max_landings}), not {first_landings}")
    beside = assess(run_dir, landings=landings, seed=seed, allow_tuning_seed=allow_tuning_seed, histories=False,
                    stream=stream) if normal else None
    flight, done, case, loaded = _flight(folder, loaded, block, seed, failed_landings == "beyond", first_landings)
    t0 = time.perf_counter()
    # first estimates: every quantity at N = SUBSET_PROBE_N, at most an equal share of the budget each;
    # further estimates: those above the target CoV (those left undecided first), in waves planned from what the
    # estimates before left (:func:`_next_wave`), each from its quantity's latest estimate at a larger N:
    # the numbers do not depend on --jobs; one that ends bounded leaves the estimate before
    share = (max_landings - (first_landings or 0)) // len(names)  # past level 0: its own, or the shared one
    first_wave = [(name, SUBSET_PROBE_N, share - (SUBSET_PROBE_N if first_landings is None else 0)) for name in names]
    done_q = dict(zip(names, _fly(flight, first_wave, seed, parallel, stream)))
    flown = [(SUBSET_PROBE_N, res.evaluations) for res, _ in done_q.values()]
    first = {nm: done_q[nm][0] for nm in names if not done_q[nm][0].bounded and done_q[nm][0].cov > target_cov}
    waiting = dict(first)
    while waiting:  # waves of further estimates, each planned from what the waves before it left
        undecided = {nm for nm, r in waiting.items()
                     if estimate_verdict(r, block.quantities[nm].probability) == "undecided"}
        wave, out = _next_wave(waiting, target_cov, max_landings - _spent(flown, first_landings), first_landings,
                                 undecided)
        if not wave:
            for line in out:
                say(stream, line)
            break
        for (name, n, _), (res, sec) in zip(wave, _fly(flight, wave, seed, parallel, stream)):
            flown.append((n, res.evaluations))
            del waiting[name]
            if not res.bounded or done_q[name][0].bounded:
                done_q[name] = (res, sec + done_q[name][1])
            if not res.bounded and res.cov > target_cov:  # planned again from itself, while the budget lasts
                waiting[name] = res
    normal_rows = {r["quantity"]: r for r in beside.rows} if beside else {}
    rows = [_subset_row(name, block.quantities[name], done_q[name][0], flight.record(name, done_q[name][0].n_per_level),
                        flight, normal_rows.get(name), done_q[name][1]) for name in names]
    for row in rows:
        row["landings_for_target"], row["for_target_capped"] = landings_for_target(
            done_q[row["quantity"]][0], target_cov, first_landings) or (None, False)
        if (r1 := first.get(row["quantity"])) is not None and r1 is not done_q[row["quantity"]][0]:
            row["first_estimate"] = {"p": r1.probability, "cov": r1.cov, "p95": float(r1.upper95),
                                     "landings": int(r1.evaluations), "n_per_level": int(r1.n_per_level)}
    return SubsetAssessment(loaded.config.run, done.name, case, seed, target_cov, max_landings, rows, beside,
                            _spent(flown, first_landings), {"subset": time.perf_counter() - t0}, failed_landings,
                            first_landings)



def _subset_row(name: str, q: AssessQuantityConfig, res: Any, record: LandingRecord, flight: _Flight,
                normal_row: Mapping[str, Any] | None, seconds: float) -> dict[str, Any]:
    """One quantity's row: the estimate, its levels as values of the quantity, and the lowest-margin
    landings, their vectors stored (``lowest.npy`` in the quantity's record folder) and flown again."""
    levels = [{"value": level_value(q, lv.b), "p_conditional": lv.p, "gamma": lv.gamma,
               "acceptance": lv.acceptance, "landings": lv.evaluations} for lv in res.levels]
    recorded = [record.batch(key) for key, _ in res.lowest_batch]
    lowest = [{"address": list(a), "batch": key, "row": row, "margin": g,
               "values": {s: float(v[s][row]) for s in v}, "failed": bool(f[row]), "kind": int(f[row])}
              for (g, a), (key, row), (v, f) in zip(res.lowest, res.lowest_batch, recorded)]
    if lowest:
        np.save(record.folder / "lowest.npy", res.lowest_u)
        again, failed, _ = flight.rare(flight.design, flight.case_params, res.lowest_u, **flight.args)
        for j, low in enumerate(lowest):
            low["reproduced"] = bool(int(failed[j]) == low["kind"] and all(
                np.array_equal(again[s][j], v, equal_nan=True) for s, v in low["values"].items()))
    kinds: dict[str, int] = {}
    for key in record:
        for kind, count in failure_counts(q, *record.batch(key)).items():
            kinds[kind] = kinds.get(kind, 0) + count
    failed_flown = kinds["diverged"] + kinds["unfinished"]
    p95, p05 = float(res.upper95), res.lower95
    decided = estimate_verdict(res, q.probability)
    return {"quantity": name, "sample": q.sample, "description": q.description, "unit": q.unit, "side": q.side,
            "limit": q.limit, "probability": q.probability, "p": res.probability, "cov": res.cov,
            "sd_log10": sd_log10(res.cov),
            "cov_independent": res.cov_independent, "p95": p95, "p05": p05, "bounded": bool(res.bounded),
            "met": decided == "met", "verdict": decided,
            "landings": int(res.evaluations), "n_per_level": int(res.n_per_level),
            "levels": levels, "lowest": lowest, "failed_flown": failed_flown, "failed_kinds": kinds,
            "seconds": seconds,
            "normal": normal_row["normal"] if normal_row else None, "gpd": normal_row["gpd"] if normal_row else None,
            "gpd_interval": normal_row["gpd_interval"] if normal_row else None}
