"""``mops assess RUN_DIR``: the certification assessment of a run's final design (thesis Sec. 6.7, Fig. 6.18).

The run file's ``assessment:`` block (docs/assess.md, docs/run-file.md) names a Monte Carlo analysis of
the run, the risk quantities with their limits, sides and probabilities, the probabilities to estimate
and the statistic functions (``"module:name"``, resolved as criteria are). :func:`assess` flies the
block's landings of a seed the run did not tune with at the design of the last completed step, through
the machinery of :func:`mops.record.reader.evaluate_design` (the statistics are the criteria of a set-up made
from the block), and judges each quantity by its normal-model limit (thesis eq. 6.8), the GPD tail
limit with its interval shown beside. For every quantity it ranks the landings by their margin to the
limit in sample standard deviations and re-simulates the closest ones from their (seed, index) with
the block's ``log`` signals. :func:`write` puts the table of limits (markdown and JSON), the failed
landings, the closest landings and the figures into ``RUN_DIR/assess/``: the exceedance panels drawn
here, the touchdowns and the time histories by the views set-ups register (:mod:`mops.registry`).

:func:`assess_subset` (``mops assess --method subset``) measures each quantity's probability of passing
its limit by subset simulation instead (docs/rare-events.md), through the analysis's standard-normal
path (its ``from_normals`` attribute, which brings the estimator), the normal-model assessment beside.

The analysis result must give ``result[sample]`` (one value per landing, landings 0 .. n - 1 of the
seed) and, where it flags them, ``result.failed``; this module imports nothing from ``criteria``,
``models`` or ``setups``.
"""

from __future__ import annotations

import dataclasses
import json
import os
import sys
import time
from collections.abc import Iterator, Mapping, MutableMapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from mops.core.functions import resolve_function
from mops.runfile import (ADDED, AssessmentConfig, AssessQuantityConfig, CriterionConfig, LoadedRun, SetupConfig,
                          StepAnalysisConfig, StepConfig, load_run, tuning_seeds)
from mops.errors import MopsError
from mops.engine.evaluation import AnalysisFailure
from mops.commands.explore import view_for
from mops.record.reader import Reevaluation, RunFolder, evaluate_design

__all__ = ["AssessError", "Assessment", "assess", "write", "exceedance_figure", "margins", "limits_table",
           "closest_table", "SubsetAssessment", "assess_subset", "write_subset", "subset_table", "subset_n_per_level",
           "LandingRecord"]

SETUP = "assessment"  # the set-up made from the block (its statistics as passive criteria)
GRID = 200  # points of the normal model's exceedance line
GPD_POINTS = 25  # probabilities of the GPD tail estimate's curve
FIGURE_DPI = 110  # resolution of the PNGs [dots per inch]
FIGURE_WIDTH_IN = 8.0  # width of the exceedance figure [in]: 880 px, shown at about 800 px in the docs
FIGURE_FONT_PT = 10.0  # tick and label font size of the exceedance figure [pt]: at least 9 pt at 800 px


class AssessError(MopsError, ValueError):
    """The assessment cannot run: no ``assessment:`` block, the run's own seed, no completed step."""


@dataclass
class Assessment:
    """The outcome of :func:`assess`: ``summary`` (the ``--json`` line), ``rows`` (the table of limits,
    one per quantity), ``probabilities`` (name -> estimate), ``failed`` and ``closest`` landings as
    (seed, index) with values, ``result`` (the analysis result) and ``histories`` (quantity -> the
    re-simulated closest landings), ``seconds`` per stage."""

    run: str
    step: str
    case: str
    seed: int
    landings: int
    design: dict[str, float]
    rows: list[dict[str, Any]]
    probabilities: dict[str, dict[str, Any]]
    failed: list[dict[str, int]]
    closest: dict[str, list[dict[str, Any]]]
    result: Any = field(repr=False)
    block: AssessmentConfig = field(repr=False)
    function: str = ""  # the analysis's "module:name" (its registered view draws the touchdowns)
    histories: dict[str, Any] = field(default_factory=dict, repr=False)
    seconds: dict[str, float] = field(default_factory=dict)
    subset: dict[str, dict[str, Any]] = field(default_factory=dict, repr=False)  # rows of assess_subset, drawn beside

    @property
    def passed(self) -> bool:
        """Every quantity within its limit (normal model) and no failed landing."""
        return not self.failed and all(r["met"] for r in self.rows)

    @property
    def summary(self) -> dict[str, Any]:
        """``landings``, ``seed``, ``failed`` (count), ``lim_<quantity>`` (normal-model limit),
        ``p_<probability>`` and ``pass``."""
        return {"landings": self.landings, "seed": self.seed, "failed": len(self.failed),
                **{f"lim_{r['quantity']}": r["normal"] for r in self.rows},
                **{f"p_{n}": p["estimate"] for n, p in self.probabilities.items()}, "pass": self.passed}


def _statistic(block: AssessmentConfig, kind: str, args: Mapping[str, Any], unit: str,
               description: str) -> CriterionConfig:
    return CriterionConfig(analysis=block.analysis, function=getattr(block.statistics, kind),
                           args={**args, **block.statistics.args.get(kind, {})},
                           unit=unit, role="passive", description=description)


def _criteria(block: AssessmentConfig) -> dict[str, CriterionConfig]:
    """The block's statistics as passive criteria: per quantity the normal and tail limits and the
    standard deviation, per probability its estimate, and the failed share."""
    out = {}
    for name, q in block.quantities.items():
        at = {"name": q.sample, "probability": q.probability, "side": q.side}
        out[f"{name}.normal"] = _statistic(block, "limit", at, q.unit, f"{q.description}: normal-model limit")
        out[f"{name}.gpd"] = _statistic(block, "tail", at, q.unit, f"{q.description}: GPD tail limit")
        out[f"{name}.sd"] = _statistic(block, "stdev", {"name": q.sample}, q.unit, f"{q.description}: sample sd")
        out[f"{name}.p_limit"] = _statistic(block, "exceedance", {"name": q.sample, "limit": q.limit, "side": q.side},
                                            "-", f"{q.description}: probability of passing the limit (normal)")
    for name, p in block.probabilities.items():
        out[f"p.{name}"] = _statistic(block, "exceedance", {"name": p.sample, "limit": p.value, "side": p.side}, "-",
                                      p.description)
    first = next(iter(block.quantities.values()))
    out["failed"] = _statistic(block, "failed", {"name": first.sample}, "-", "share of failed landings")
    return out


def _evaluate(loaded: LoadedRun, block: AssessmentConfig, design: Mapping[str, float], case: str,
              args: Mapping[str, Any], criteria: Mapping[str, CriterionConfig]) -> Reevaluation:
    """The block's analysis with ``args`` over its own, and ``criteria`` on it, at ``design`` on ``case``."""
    step = StepConfig(name=SETUP, setups=[SETUP], cases=[case],
                      analyses={block.analysis: StepAnalysisConfig(args={**block.args, **args})})
    config = loaded.config.model_copy(update={"setups": {SETUP: SetupConfig(tunables=[], criteria=dict(criteria))},
                                              "steps": [step]})
    return evaluate_design(dataclasses.replace(loaded, config=config), design, 0)


def _values(results: Reevaluation) -> dict[str, float | None]:
    return {c.name: c.value for c in results.criteria}


def _failed_mask(result: Any, samples: list[str]) -> np.ndarray:
    bad = np.zeros(len(np.asarray(result[samples[0]])), dtype=bool)
    if getattr(result, "failed", None) is not None:
        bad |= np.asarray(result.failed, dtype=bool)
    for s in samples:
        bad |= ~np.isfinite(np.asarray(result[s], dtype=float))
    return bad


def margins(values: np.ndarray, q: AssessQuantityConfig, sd: float) -> np.ndarray:
    """Margin of each value to the quantity's limit in sample standard deviations (negative beyond it)."""
    gap = q.limit - values if q.side == "upper" else values - q.limit
    return gap / sd if sd > 0 else np.where(gap >= 0, np.inf, -np.inf)


def _interval(block: AssessmentConfig, result: Any, q: AssessQuantityConfig) -> list[float] | None:
    try:
        lo, hi = block.statistics.call("tail_interval", result, q.sample, probability=q.probability, side=q.side)
    except (ValueError, RuntimeError):
        return None
    return [float(lo), float(hi)]


def _say(stream: TextIO | None, text: str) -> None:
    if stream is not None:
        print(f"assess: {text}", file=stream, flush=True)


def _assessed(run_dir: str | Path) -> tuple[RunFolder, LoadedRun, AssessmentConfig]:
    """The run folder, its run file and its ``assessment:`` block; AssessError where it has no block or no
    completed step."""
    folder = RunFolder(run_dir)
    loaded = load_run(folder.path / "run.yaml")
    block = loaded.config.assessment
    if block is None:
        raise AssessError(f"{folder.path / 'run.yaml'} declares no assessment: block (docs/assess.md)")
    if not folder.steps:
        raise AssessError(f"{folder.path}: no completed step, no design to assess")
    return folder, loaded, block


def assess(run_dir: str | Path, *, landings: int | None = None, seed: int | None = None,
           allow_tuning_seed: bool = False, histories: bool = True, stream: TextIO | None = sys.stderr) -> Assessment:
    """Assess the final design of a run folder on Monte Carlo landings (module doc).

    Parameters
    ----------
    run_dir
        The run folder (``run.yaml`` with an ``assessment:`` block, and a completed step).
    landings
        Landings to fly; default the block's ``landings``.
    seed
        The Monte Carlo seed; default the block's ``seed``. A seed the run tunes with is refused
        unless ``allow_tuning_seed``.
    histories
        Re-simulate the closest landings of each quantity (``closest`` of the block) with its ``log``.
    stream
        Where progress lines go (None: nowhere).

    Returns
    -------
    Assessment
    """
    folder, loaded, block = _assessed(run_dir)
    done = folder.step(-1)
    seed = block.seed if seed is None else int(seed)
    used = tuning_seeds(loaded.config, block.analysis)
    if seed in used and not allow_tuning_seed:
        raise AssessError(f"seed {seed} is a seed the run tuned {block.analysis!r} with ({sorted(used)}): the "
                          "assessment needs landings the run has not seen; give another --seed, or "
                          "--allow-tuning-seed to assess on the tuning landings anyway")
    n = block.landings if landings is None else int(landings)
    if n < 2:
        raise AssessError(f"--landings must be at least 2, not {n}")
    added = {c: p for s in folder.steps for c, p in (s.added_cases or {}).items()}
    loaded = loaded.with_cases(added, ADDED)
    case = block.case or loaded.case_names(loaded.config.steps[done.index].cases)[0]
    design = done.values
    t0 = time.perf_counter()
    _say(stream, f"{n} landings of seed {seed} at the design of step {done.name!r} on case {case} ...")
    ev = _evaluate(loaded, block, design, case, {"n": n, "seed": seed}, _criteria(block))
    result = ev.results[(block.analysis, case)]
    if isinstance(result, AnalysisFailure):
        raise AssessError(f"analysis {block.analysis!r} failed at the design: {result.error}")
    seconds = {"landings": time.perf_counter() - t0}
    _say(stream, f"flown in {seconds['landings']:.1f} s")
    stats = _values(ev)
    samples = list(dict.fromkeys([q.sample for q in block.quantities.values()]
                                 + [p.sample for p in block.probabilities.values()]))
    bad = _failed_mask(result, samples)
    rows, closest = [], {}
    for name, q in block.quantities.items():
        lim, sd = stats[f"{name}.normal"], stats[f"{name}.sd"]
        met = lim is not None and (lim <= q.limit if q.side == "upper" else lim >= q.limit)
        values = np.asarray(result[q.sample], dtype=float)
        valid = np.flatnonzero(~bad)
        m = margins(values[valid], q, sd) if sd is not None else np.full(valid.size, np.nan)
        order = valid[np.argsort(m, kind="stable")][: block.closest]
        closest[name] = [{"seed": seed, "index": int(i), "value": float(values[i]),
                          "margin_sd": float(margins(values[i : i + 1], q, sd)[0]) if sd is not None else None}
                         for i in order]
        rows.append({"quantity": name, "sample": q.sample, "description": q.description, "unit": q.unit,
                     "side": q.side, "limit": q.limit, "probability": q.probability, "normal": lim,
                     "gpd": stats[f"{name}.gpd"], "gpd_interval": _interval(block, result, q), "sd": sd,
                     "p_limit": stats[f"{name}.p_limit"], "met": bool(met),
                     "beyond": int(np.sum(values[valid] > q.limit if q.side == "upper" else values[valid] < q.limit))})
    probabilities = {name: {"sample": p.sample, "value": p.value, "side": p.side, "unit": p.unit,
                            "description": p.description, "estimate": stats[f"p.{name}"]}
                     for name, p in block.probabilities.items()}
    failed = [{"seed": seed, "index": int(i)} for i in np.flatnonzero(bad)]
    out = Assessment(loaded.config.run, done.name, case, seed, n, dict(design), rows, probabilities, failed, closest,
                     result, block, loaded.config.analyses[block.analysis].function, seconds=seconds)
    if histories and block.closest:
        t1 = time.perf_counter()
        one = {"failed": _criteria(block)["failed"]}
        for name, picked in closest.items():
            if not picked:
                continue
            idx = [p["index"] for p in picked]
            _say(stream, f"re-simulating the {len(idx)} landings of {name} closest to its limit ...")
            again = _evaluate(loaded, block, design, case, {"seed": seed, "indices": idx, "log": list(block.log)}, one)
            out.histories[name] = hist = again.results[(block.analysis, case)]
            sample = block.quantities[name].sample
            if not isinstance(hist, AnalysisFailure):
                redo = np.asarray(hist[sample], dtype=float)
                for p, v in zip(picked, redo, strict=True):
                    p["reproduced"] = bool(v == p["value"])
        out.seconds["histories"] = time.perf_counter() - t1
    return out


# ----------------------------------------------------------------------------------------------
# figures and files


def _display_unit(unit: str) -> tuple[float, str]:
    """(factor, unit) a quantity in ``unit`` is drawn in: angles in degrees, the rest as given."""
    return (180.0 / np.pi, "deg") if unit == "rad" else (1.0, unit)


def _gpd_curve(block: AssessmentConfig, result: Any, q: AssessQuantityConfig,
               bottom: float) -> tuple[list[float], list[float]]:
    """The GPD tail estimate as a curve: (limit x [unit of the quantity], its probability P [-]) for P from
    0.1 down to ``bottom``, by the block's ``tail`` statistic; probabilities it cannot fit are left out."""
    xs, ps = [], []
    for p in np.logspace(-1.0, np.log10(bottom), GPD_POINTS):
        try:
            xs.append(float(block.statistics.call("tail", result, q.sample, probability=float(p), side=q.side)))
        except (ValueError, RuntimeError):
            continue
        ps.append(float(p))
    return xs, ps


def _panel(ax: Any, block: AssessmentConfig, result: Any, row: Mapping[str, Any],
           subset: Mapping[str, Any] | None = None) -> None:
    """One exceedance panel (thesis Fig. 6.18): P(X > x) (P(X < x) for a lower limit) against x, log
    scale, the empirical curve, the normal model, the GPD tail estimate with its interval at the
    quantity's probability, the forbidden region, the limit, the probability line; with a ``subset`` row
    (:func:`assess_subset`) its levels (P(X beyond the level's value) = p0^j) and its estimate at the limit
    with the 95 % bound. Angles are drawn in degrees; the legend stands right of the axes."""
    q = block.quantities[row["quantity"]]
    f, unit = _display_unit(q.unit)
    x = np.asarray(result[q.sample], dtype=float)
    x = x[np.isfinite(x)]
    upper = q.side == "upper"
    xs, lp = block.statistics.call("curve", x if upper else -x)
    xs = xs if upper else -xs
    sign = ">" if upper else "<"
    ax.plot(f * xs, 10.0**lp, ".", ms=2, label=f"{x.size} landings", gid="empirical")
    marks = [v for v in (row["normal"], row["gpd"], q.limit) if v is not None and np.isfinite(v)]
    lo, hi = min(x.min(), *marks), max(x.max(), *marks)
    pad = 0.08 * (hi - lo) or 1.0
    grid = np.linspace(lo - pad, hi + pad, GRID)
    ax.plot(f * grid, [block.statistics.call("exceedance", result, q.sample, limit=float(g), side=q.side)
                       for g in grid], "-", lw=1, color="C1", label="normal model", gid="normal_model")
    bottom = q.probability / 10.0
    if subset is not None:
        xs_l = [lv["value"] for lv in subset["levels"]]  # the last at the limit unless bounded
        ps_l = np.cumprod([lv["p_conditional"] for lv in subset["levels"]]).tolist()
        ax.plot(f * np.asarray(xs_l), ps_l, "s-", ms=3, lw=0.8, color="C3",
                label=f"subset simulation, {subset['landings']} landings", gid="subset")
        ax.plot([f * q.limit], [subset["p95"]], "v", color="C3", ms=6,
                label=f"95 % bound {subset['p95']:.2g}" + (" (bounded)" if subset["bounded"] else ""), gid="subset_p95")
        bottom = min(bottom, subset["p95"] / 3.0, *(p / 3.0 for p in ps_l))
        lo, hi = min(lo, *xs_l), max(hi, *xs_l)
        pad = 0.08 * (hi - lo) or 1.0
    if row["gpd"] is not None:
        gx, gp = _gpd_curve(block, result, q, bottom)
        ax.plot(f * np.asarray(gx), gp, "-.", lw=1.2, color="C2", label="GPD tail fit", gid="gpd_curve")
        iv = row["gpd_interval"]
        ax.plot([f * row["gpd"]], [q.probability], "D", ms=5, color="C2",
                label=f"GPD limit {f * row['gpd']:.4g} {unit}", gid="gpd_limit")
        if iv:
            ax.axvspan(f * iv[0], f * iv[1], color="C2", alpha=0.15, gid="gpd_interval",
                       label=f"GPD limit, 90 % interval\n[{f * iv[0]:.4g}, {f * iv[1]:.4g}] {unit}")
    if row["normal"] is not None:
        ax.axvline(f * row["normal"], color="C1", ls="--", lw=1, label=f"normal limit {f * row['normal']:.4g} {unit}",
                   gid="normal_limit")
    region = (q.limit, hi + pad) if upper else (lo - pad, q.limit)
    ax.axvspan(f * region[0], f * region[1], color="r", alpha=0.12,
               label=f"forbidden ({sign} {f * q.limit:.4g} {unit})", gid="forbidden")
    ax.axvline(f * q.limit, color="r", lw=1.2, label=f"limit {f * q.limit:.4g} {unit}", gid="limit")
    ax.axhline(q.probability, color="k", ls=":", lw=1, label=f"P = {q.probability:g}", gid="probability")
    ax.set_yscale("log")
    ax.set(xlabel=f"{q.description or q.sample} [{unit}]", ylabel=f"P({q.sample} {sign} x) [-]",
           ylim=(bottom, 1.5), xlim=(f * (lo - pad), f * (hi + pad)))
    ax.set_title(f"{q.description or row['quantity']}: {'met' if row['met'] else 'NOT MET'}", fontsize=FIGURE_FONT_PT)
    ax.xaxis.label.set_fontsize(FIGURE_FONT_PT)
    ax.yaxis.label.set_fontsize(FIGURE_FONT_PT)
    ax.tick_params(labelsize=FIGURE_FONT_PT)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=FIGURE_FONT_PT - 1, loc="center left", bbox_to_anchor=(1.02, 0.5), frameon=False)


def exceedance_figure(assessment: Assessment) -> Any:
    """The exceedance panels of every quantity in one figure (thesis Fig. 6.18), one below the other,
    ``FIGURE_WIDTH_IN`` wide."""
    import matplotlib.pyplot as plt

    k = len(assessment.rows)
    fig, axes = plt.subplots(k, 1, figsize=(FIGURE_WIDTH_IN, 3.1 * k + 0.4), layout="constrained", squeeze=False)
    for ax, row in zip(axes[:, 0], assessment.rows, strict=True):
        _panel(ax, assessment.block, assessment.result, row, assessment.subset.get(row["quantity"]))
    fig.suptitle(f"{assessment.run}: {assessment.landings} landings, seed {assessment.seed}, step {assessment.step}",
                 fontsize=FIGURE_FONT_PT + 1)
    return fig


def _num(v: Any, fmt: str = ".4g") -> str:
    return "-" if v is None else format(v, fmt)


def limits_table(a: Assessment) -> str:
    """The table of limits (markdown): per quantity its limit, the normal-model limit that decides and
    the GPD tail limit with its interval beside; then the estimated probabilities."""
    lines = [f"# Assessment of {a.run}: {a.landings} landings, seed {a.seed}, step {a.step}, case {a.case}", "",
             f"Failed landings: {len(a.failed)}. Verdict: {'PASS' if a.passed else 'FAIL'}.", "",
             "| quantity | limit | side | probability | normal-model limit (decides) | GPD tail limit | GPD 90 % "
             "interval | P(beyond limit), normal | landings beyond | met |", "|---" * 10 + "|"]
    for r in a.rows:
        iv = r["gpd_interval"]
        lines.append(f"| {r['quantity']} ({r['description']}) | {r['limit']:g} {r['unit']} | {r['side']} | "
                     f"{r['probability']:g} | {_num(r['normal'])} | {_num(r['gpd'])} | "
                     f"{f'{iv[0]:.4g} .. {iv[1]:.4g}' if iv else '-'} | {_num(r['p_limit'], '.3g')} | {r['beyond']} | "
                     f"{'yes' if r['met'] else 'NO'} |")
    if a.probabilities:
        lines += ["", "| probability | estimate (normal model) | log10 |", "|---|---|---|"]
        for name, p in a.probabilities.items():
            e = p["estimate"]
            lg = f"{np.log10(e):.2f}" if e is not None and e > 0 else "-"
            sign = ">" if p["side"] == "upper" else "<"
            lines.append(f"| {name}: P({p['sample']} {sign} {p['value']:g} {p['unit']}) "
                         f"| {_num(e, '.3g')} | {lg} |")
    return "\n".join(lines) + "\n"


def closest_table(a: Assessment) -> str:
    """Per quantity the landings closest to its limit, by (seed, index), margin in sample sd."""
    lines = [f"# Landings closest to each limit ({a.run}, seed {a.seed})", ""]
    for r in a.rows:
        lines += [f"## {r['quantity']} (limit {r['limit']:g} {r['unit']}, {r['side']})", "",
                  "| seed | index | value | margin [sd] | re-simulated alike |", "|---|---|---|---|---|"]
        for p in a.closest[r["quantity"]]:
            same = p.get("reproduced")
            lines.append(f"| {p['seed']} | {p['index']} | {p['value']:.5g} | {_num(p['margin_sd'], '.3f')} | "
                         f"{'-' if same is None else 'yes' if same else 'NO'} |")
        lines.append("")
    return "\n".join(lines)


def write(a: Assessment, run_dir: str | Path) -> list[Path]:
    """Write ``assess/`` (module doc) and return the files written."""
    import matplotlib.pyplot as plt

    out = Path(run_dir) / "assess"
    out.mkdir(exist_ok=True)
    files = []

    def put(name: str, text: str) -> None:
        (out / name).write_text(text)
        files.append(out / name)

    def save(name: str, fig: Any) -> None:
        fig.savefig(out / name, dpi=FIGURE_DPI)
        plt.close(fig)
        files.append(out / name)

    put("limits.md", limits_table(a))
    put("limits.json", json.dumps({"run": a.run, "step": a.step, "case": a.case, "design": a.design,
                                   "summary": a.summary, "quantities": a.rows, "probabilities": a.probabilities,
                                   "seconds": a.seconds}, indent=1) + "\n")
    put("failed.json", json.dumps(a.failed) + "\n")
    put("closest.md", closest_table(a))
    put("closest.json", json.dumps(a.closest, indent=1) + "\n")
    save("exceedance.png", exceedance_figure(a))
    save("touchdowns.png", view_for(a.result, a.function)(a.result))
    for name, hist in a.histories.items():
        fig = view_for(hist)(hist)
        fig.suptitle(f"{name}: the {len(a.closest[name])} landings closest to its limit (seed {a.seed})", fontsize=10)
        save(f"closest_{name}.png", fig)
    return files


# ----------------------------------------------------------------------------------------------
# rare-event assessment: subset simulation (docs/rare-events.md)

SUBSET_P0 = 0.1  # conditional probability of each subset level
SUBSET_FLOOR = 1e-9  # below this 95 % bound a quantity is answered "P below the bound"
SUBSET_KEEP = 5  # lowest-margin landings kept per quantity, their vectors stored for replay
SUBSET_PROBE_N = 500
"""Samples per level of the first estimate of every quantity: enough to bound a quantity below
:data:`SUBSET_FLOOR` (ten levels, CoV about 0.8 at 1e-10: bound 3e-10) or to locate its probability,
which sets the N of the second estimate (:func:`subset_n_per_level`)."""
COV2_N_PER_LEVEL = 35.0
"""CoV^2 N / levels of the subset estimate, measured on ``mops bench rare`` (100 seeds, N = 3000: 28 at
1e-4, 33 at 1e-6, 35 at 1e-7): :func:`subset_n_per_level` chooses N = 35 levels / target CoV^2."""


def subset_n_per_level(probability: float, target_cov: float, p0: float = SUBSET_P0) -> int:
    """Samples per level N for a coefficient of variation ``target_cov`` at ``probability``
    (:data:`COV2_N_PER_LEVEL`), rounded up to a multiple of 1 / p0."""
    levels = max(1, int(np.ceil(np.log(probability) / np.log(p0) - 1e-9)))
    per = int(round(1.0 / p0))
    return int(np.ceil(COV2_N_PER_LEVEL * levels / target_cov**2 / per)) * per


def _subset_cost(probability: float, n: int, p0: float = SUBSET_P0) -> int:
    """Landings a subset estimate of ``probability`` with N = ``n`` takes, a fifth more for the scatter of
    the level count: N (1 + (levels - 1) (1 - p0)) 1.2."""
    levels = max(1, int(np.ceil(np.log(probability) / np.log(p0) - 1e-9)))
    return int(1.2 * n * (1 + (levels - 1) * (1 - p0)))


def _margin(q: AssessQuantityConfig, values: Mapping[str, np.ndarray], failed: np.ndarray,
            failed_beyond: bool = True) -> np.ndarray:
    """The limit state of quantity ``q`` [its unit]: limit - x (upper side) or x - limit (lower); a failed
    landing NaN (the estimator counts it as beyond the limit: conservative) or, not ``failed_beyond``,
    +inf (within the limit)."""
    x = np.asarray(values[q.sample], dtype=float)
    m = q.limit - x if q.side == "upper" else x - q.limit
    return np.where(np.asarray(failed, dtype=bool) | ~np.isfinite(x), np.nan if failed_beyond else np.inf, m)


class LandingRecord(MutableMapping[str, np.ndarray]):
    """The estimator's record (batch key "level:step" -> limit-state values) kept as each batch's landing
    scalars and failed flags (``.npz`` per batch, written whole or not at all) in ``folder``; level 0's
    batches in ``shared``, read by every quantity run with the same seed and N (the crude Monte Carlo
    level is the same landings for all). A batch is written from ``pending["batch"]``, the scalars the
    limit state last flew."""

    def __init__(self, folder: Path, shared: Path, q: AssessQuantityConfig, pending: dict[str, Any],
                 failed_beyond: bool = True):
        self.folder, self.shared, self.q, self.pending = folder, shared, q, pending
        self.failed_beyond = failed_beyond
        for f in (folder, shared):
            f.mkdir(parents=True, exist_ok=True)

    def path(self, key: str) -> Path:
        """The file of batch ``key``."""
        return (self.shared if key.startswith("0:") else self.folder) / f"{key.replace(':', '_')}.npz"

    def batch(self, key: str) -> tuple[dict[str, np.ndarray], np.ndarray]:
        """The landing scalars by name and failed flags of batch ``key``."""
        path = self.path(key)
        if not path.exists():
            raise KeyError(key)
        with np.load(path) as z:
            return {k: z[k] for k in z.files if k != "__failed__"}, z["__failed__"]

    def __contains__(self, key: object) -> bool:
        return isinstance(key, str) and self.path(key).exists()

    def __getitem__(self, key: str) -> np.ndarray:
        values, failed = self.batch(key)
        return np.where(np.isnan(m := _margin(self.q, values, failed, self.failed_beyond)), -np.inf, m)

    def __setitem__(self, key: str, value: np.ndarray) -> None:
        values, failed = self.pending.pop("batch")
        path = self.path(key)
        tmp = path.with_name(f".{path.stem}.tmp.npz")
        np.savez(tmp, __failed__=failed, **values)
        os.replace(tmp, path)

    def __delitem__(self, key: str) -> None:
        self.path(key).unlink()

    def __iter__(self) -> Iterator[str]:
        files = [*sorted(self.shared.glob("0_*.npz")), *sorted(self.folder.glob("*.npz"))]
        return (p.stem.replace("_", ":") for p in files if not p.name.startswith("."))

    def __len__(self) -> int:
        return sum(1 for _ in self)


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

    @property
    def passed(self) -> bool:
        """Every quantity's one-sided 95 % bound below its probability."""
        return all(r["met"] for r in self.rows)

    @property
    def summary(self) -> dict[str, Any]:
        """The ``--json`` line: per quantity ``p_``, ``cov_``, ``p95_`` (cov None and p None when only
        bounded), ``landings_total``, ``seed``, the normal-model ``lim_`` beside, ``pass``."""
        out: dict[str, Any] = {"method": "subset", "seed": self.seed, "failed_landings": self.failed_landings,
                               "landings_total": self.landings_total}
        for r in self.rows:
            out.update({f"p_{r['quantity']}": r["p"], f"cov_{r['quantity']}": r["cov"],
                        f"p95_{r['quantity']}": r["p95"]})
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


def assess_subset(run_dir: str | Path, *, target_cov: float = 0.3, max_landings: int = 60_000,
                  seed: int | None = None, allow_tuning_seed: bool = False, landings: int | None = None,
                  normal: bool = True, failed_landings: str = "beyond", quantities: list[str] | None = None,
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
        Most landings of all quantities together: each quantity may use the budget the ones before it left,
        shared over those still to run; a quantity that would pass it ends with a bound.
    seed
        Seeds the chains; default the block's seed (a tuning seed is refused unless ``allow_tuning_seed``).
    landings, normal
        The normal-model assessment beside (:func:`assess` on ``landings``), unless ``normal`` is False.
    failed_landings
        ``"beyond"``: a failed landing counts as beyond every limit (conservative); ``"within"``: as
        within (P of the quantity among landings that touched down; records in ``<quantity>_n<N>_within``).
    quantities
        The block's quantities to estimate (default all).
    stream
        Progress lines (None: none).

    Returns
    -------
    SubsetAssessment
    """
    if not 0.0 < target_cov < 1.0:
        raise AssessError(f"--target-cov must lie in (0, 1), not {target_cov}")
    folder, loaded, block = _assessed(run_dir)
    seed = block.seed if seed is None else int(seed)
    used = tuning_seeds(loaded.config, block.analysis)
    if seed in used and not allow_tuning_seed:
        raise AssessError(f"seed {seed} is a seed the run tuned {block.analysis!r} with ({sorted(used)}): give "
                          "another --seed, or --allow-tuning-seed")
    beside = assess(run_dir, landings=landings, seed=seed, allow_tuning_seed=allow_tuning_seed, histories=False,
                    stream=stream) if normal else None
    done = folder.step(-1)
    added = {c: p for s in folder.steps for c, p in (s.added_cases or {}).items()}
    loaded = loaded.with_cases(added, ADDED)
    case = block.case or loaded.case_names(loaded.config.steps[done.index].cases)[0]
    case_params = dict(loaded.cases[case].params)
    design = dict(done.values)
    rare, args = _rare_path(loaded, block)
    dimension = int(rare.dimension(**args))
    root = folder.path / "assess" / "subset" / f"seed{seed}"
    level0, t0 = set(), time.perf_counter()
    if failed_landings not in ("beyond", "within"):
        raise AssessError(f"failed landings count as 'beyond' or 'within' the limits, not {failed_landings!r}")
    beyond = failed_landings == "beyond"
    names = list(block.quantities) if quantities is None else list(quantities)
    unknown = set(names) - set(block.quantities)
    if unknown:
        raise AssessError(f"no quantities {sorted(unknown)} in the assessment block ({sorted(block.quantities)})")
    spent = {"total": 0}

    def estimate(name: str, n: int, budget: int) -> tuple[Any, LandingRecord, float]:
        q = block.quantities[name]
        pending: dict[str, Any] = {}
        record = LandingRecord(root / f"{name}_n{n}{'' if beyond else '_within'}", root / f"level0_n{n}", q, pending,
                               beyond)

        def limit_state(u: np.ndarray) -> np.ndarray:
            values, failed, _ = rare(design, case_params, u, **args)
            pending["batch"] = (values, failed)
            return _margin(q, values, failed, beyond)

        shared = n if n in level0 else 0
        _say(stream, f"{name}: subset simulation, N = {n} per level, at most {budget} landings, d = {dimension} ...")
        t1 = time.perf_counter()
        res = rare.subset(limit_state, dimension, seed=seed, n_per_level=n, p0=SUBSET_P0,
                          max_evaluations=budget + shared, floor=SUBSET_FLOOR, keep=SUBSET_KEEP, record=record)
        level0.add(n)
        spent["total"] += res.evaluations - shared
        _say(stream, f"{name}: " + (f"P = {res.probability:.3g}, CoV {res.cov:.2f}" if not res.bounded else "bounded")
             + f", 95 % bound {res.upper95:.3g}, {res.evaluations} landings, {time.perf_counter() - t1:.0f} s")
        return res, record, time.perf_counter() - t1

    # stage 1: every quantity at N = SUBSET_PROBE_N, each at most half its share of the budget left;
    # stage 2: those estimated with a CoV above the target again, in the block's order, at the N their
    # estimate asks for (:func:`subset_n_per_level`) and the landings it takes (:func:`_subset_cost`)
    # while the budget lasts; a second estimate that ends bounded leaves the first
    done_q: dict[str, tuple[Any, LandingRecord, float]] = {}
    for k, name in enumerate(names):
        budget = (max_landings - spent["total"]) // (2 * (len(names) - k))
        done_q[name] = estimate(name, SUBSET_PROBE_N, budget)
    again = [nm for nm in names if not done_q[nm][0].bounded and done_q[nm][0].cov > target_cov]
    first = {nm: done_q[nm][0] for nm in again}
    for name in again:
        p = done_q[name][0].probability
        n = subset_n_per_level(p, target_cov)
        budget = min(max_landings - spent["total"], _subset_cost(p, n))
        if budget < n * (2.0 - SUBSET_P0):  # not even level 0 and one more: the first estimate stays
            _say(stream, f"{name}: no second estimate (N = {n}): {budget} landings left")
            continue
        res, record, sec = estimate(name, n, budget)
        if not res.bounded or done_q[name][0].bounded:
            done_q[name] = (res, record, sec + done_q[name][2])
    normal_rows = {r["quantity"]: r for r in beside.rows} if beside else {}
    rows = [_subset_row(name, block.quantities[name], *done_q[name][:2], rare, design, case_params, args, block,
                        normal_rows.get(name), done_q[name][2]) for name in names]
    for row in rows:
        if (r1 := first.get(row["quantity"])) is not None and r1 is not done_q[row["quantity"]][0]:
            row["first_estimate"] = {"p": r1.probability, "cov": r1.cov, "p95": float(r1.upper95),
                                     "landings": int(r1.evaluations), "n_per_level": int(r1.n_per_level)}
    return SubsetAssessment(loaded.config.run, done.name, case, seed, target_cov, max_landings, rows, beside,
                            spent["total"], {"subset": time.perf_counter() - t0}, failed_landings)


def _subset_row(name: str, q: AssessQuantityConfig, res: Any, record: LandingRecord, rare: Any,
                design: Mapping[str, float], case_params: Mapping[str, float], args: Mapping[str, Any],
                block: AssessmentConfig, normal_row: Mapping[str, Any] | None, seconds: float) -> dict[str, Any]:
    """One quantity's row: the estimate, its levels as values of the quantity, and the lowest-margin
    landings, their vectors stored (``lowest.npy`` in the quantity's record folder) and flown again."""
    sign = -1.0 if q.side == "upper" else 1.0
    levels = [{"value": q.limit + sign * lv.b, "p_conditional": lv.p, "gamma": lv.gamma,
               "acceptance": lv.acceptance, "landings": lv.evaluations} for lv in res.levels]
    recorded = [record.batch(key) for key, _ in res.lowest_batch]
    lowest = [{"address": list(a), "batch": key, "row": row, "margin": g,
               "values": {s: float(v[s][row]) for s in v}, "failed": bool(f[row])}
              for (g, a), (key, row), (v, f) in zip(res.lowest, res.lowest_batch, recorded)]
    if lowest:
        np.save(record.folder / "lowest.npy", res.lowest_u)
        again, failed, _ = rare(design, case_params, res.lowest_u, **args)
        for j, low in enumerate(lowest):
            low["reproduced"] = bool(failed[j] == low["failed"] and all(
                np.array_equal(again[s][j], v, equal_nan=True) for s, v in low["values"].items()))
    failed_flown = int(sum(np.sum(record.batch(k)[1]) for k in record))
    p95 = float(res.upper95)
    return {"quantity": name, "sample": q.sample, "description": q.description, "unit": q.unit, "side": q.side,
            "limit": q.limit, "probability": q.probability, "p": res.probability, "cov": res.cov,
            "cov_independent": res.cov_independent, "p95": p95, "bounded": bool(res.bounded),
            "met": p95 < q.probability, "landings": int(res.evaluations), "n_per_level": int(res.n_per_level),
            "levels": levels, "lowest": lowest, "failed_flown": failed_flown, "seconds": seconds,
            "normal": normal_row["normal"] if normal_row else None, "gpd": normal_row["gpd"] if normal_row else None,
            "gpd_interval": normal_row["gpd_interval"] if normal_row else None}


def subset_table(a: SubsetAssessment) -> str:
    """The subset assessment's table (markdown): per quantity P(beyond the limit), CoV, the one-sided 95 %
    bound that decides, the landings, and the normal-model and GPD limits beside."""
    lines = [f"# Subset simulation of {a.run}: step {a.step}, case {a.case}, chains' seed {a.seed}, target CoV "
             f"{a.target_cov:g}, {a.landings_total} landings, failed landings counted {a.failed_landings} the limits",
             "",
             f"Verdict: {'PASS' if a.passed else 'FAIL'} (each quantity's one-sided 95 % bound below its probability).",
             "", "| quantity | limit | probability | P(beyond) | CoV | 95 % bound (decides) | landings | N per level "
             "| failed landings flown | normal-model limit | GPD limit | met |", "|---" * 12 + "|"]
    for r in a.rows:
        p = f"below {r['p95']:.3g} at 95 %" if r["bounded"] else f"{r['p']:.3g}"
        sign = ">" if r["side"] == "upper" else "<"
        lines.append(f"| {r['quantity']} | {sign} {r['limit']:g} {r['unit']} | {r['probability']:g} | {p} | "
                     f"{_num(r['cov'], '.2f')} | {r['p95']:.3g} | {r['landings']} | {r['n_per_level']} | "
                     f"{r['failed_flown']} | {_num(r['normal'])} | {_num(r['gpd'])} | {'yes' if r['met'] else 'NO'} |")
    lines += ["", "## Lowest-margin landings (vectors in assess/subset/, replayed)", ""]
    for r in a.rows:
        lines += [f"### {r['quantity']}", "", f"| level, step, chain | {r['sample']} | failed | replayed alike |",
                  "|---|---|---|---|"]
        for low in r["lowest"]:
            lines.append(f"| {', '.join(map(str, low['address']))} | {low['values'][r['sample']]:.5g} | "
                         f"{'yes' if low['failed'] else 'no'} | {'yes' if low.get('reproduced') else 'NO'} |")
        lines.append("")
    return "\n".join(lines)


def write_subset(a: SubsetAssessment, run_dir: str | Path) -> list[Path]:
    """Write ``subset.md`` and ``subset.json`` into ``RUN_DIR/assess/`` and, with the normal-model assessment beside,
    its files with the exceedance panels carrying the subset estimates."""
    out = Path(run_dir) / "assess"
    out.mkdir(exist_ok=True)
    files = []
    if a.normal is not None:
        a.normal.subset = {r["quantity"]: r for r in a.rows}
        files += write(a.normal, run_dir)
    (out / "subset.md").write_text(subset_table(a))
    (out / "subset.json").write_text(json.dumps({"run": a.run, "step": a.step, "case": a.case, "seed": a.seed,
                                                 "target_cov": a.target_cov, "max_landings": a.max_landings,
                                                 "summary": a.summary, "quantities": a.rows,
                                                 "seconds": a.seconds}, indent=1) + "\n")
    return [out / "subset.md", out / "subset.json", *files]
