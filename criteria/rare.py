"""Rare-event probabilities by subset simulation in the standard-normal space (docs/rare-events.md).

Subset simulation (Au & Beck 2001, docs/references.md) writes a small probability P(g(U) <= 0), U
standard normal in d dimensions, as a product of conditional probabilities of nested levels
g <= b_1 > ... > b_m = 0, each about ``p0``: level 0 is crude Monte Carlo of ``n_per_level``
samples; the ``p0 n_per_level`` samples with the smallest g seed Markov chains that fill the next
level with samples conditional on g <= b_j. The chains move by Au & Beck's modified Metropolis
algorithm: each component takes a uniform step, kept with the ratio of the standard normal densities,
and the candidate is accepted when g <= b_j. Its cost is linear in d, so it serves a landing's
~45 000 inputs as well as the 100-dimensional test problems.

All chains advance together: every step is one batch of ``p0 n_per_level`` points for the limit
state (the compiled simulator's batch). Memory holds the chains' states only (O(p0 n d)), never a
level's samples. Coefficient of variation: every chain descends from one of the chains of level 1, its
root; the variance of log P is level 0's binomial term plus the cluster variance over the roots of each
lineage's shares summed over the levels (:func:`_lineage_var`), which counts the correlation within
chains and between levels. Au & Beck's sum over independent levels ((1 - p_j) / (p_j N) (1 + gamma_j),
gamma_j from the chains' indicator correlation) is kept beside as ``cov_independent``: it is low by a
factor of 1.16 to 1.31 on the benchmark problems (100 seeds), the lineage CoV within 0.98 to 1.14.

Reproducibility: every batch's normals come from ``numpy.random.default_rng([seed, level, step])``
and every limit-state value goes through ``record`` (a mapping from "level:step" to the batch's g
values, e.g. :class:`NpyRecord` on disk): run again with the same seed and record, and the recorded
batches are read instead of evaluated (resume), and :func:`regenerate` rebuilds any sample's vector
from the seed and the record without evaluating anything (replay).

Why written here, not taken from a library (measured, docs/rare-events.md): OpenTURNS'
``SubsetSampling`` (1.28) keeps dense d x d matrices (5.2 GB at d = 10 000; a landing has d ~ 45 000);
UQpy 4.2 installs PyTorch with CUDA libraries. OpenTURNS' estimator is run beside this one on the
100-dimensional problems of ``mops bench rare`` (:mod:`criteria.bench_rare`).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator, MutableMapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.stats import norm

__all__ = ["SubsetResult", "Level", "subset_simulation", "regenerate", "NpyRecord", "upper_bound", "lower_bound",
           "PROPOSAL_WIDTH", "Z95"]

PROPOSAL_WIDTH = 2.0
"""Width of the uniform component steps of the chains (Au & Beck 2001 use a unit spread; OpenTURNS'
``SubsetSampling`` default proposal range is 2)."""
CANDIDATE_BLOCK = 1 << 22
"""Numbers per block of a chain step's keep decisions (:func:`_candidates`): 32 MB of temporaries, where a
step of a landing's chains (p0 N vectors of 66 021 normals) is gigabytes."""
MAX_LEVELS = 30
"""Most levels of one run (p0^30 = 1e-30 at p0 = 0.1): a limit state that never reaches 0 stops there, bounded."""
Z95 = float(norm.ppf(0.95))
"""One-sided 95 % standard-normal quantile (1.645)."""

LimitState = Callable[[np.ndarray], np.ndarray]
"""g(U (n, d)) -> (n,): failure where g <= 0; NaN counts as failure (module doc of :func:`subset_simulation`)."""
Progress = Callable[["Level", float, int], None]
"""Called after each level with the level, P(g <= its threshold) so far and the evaluations spent."""


@dataclass(frozen=True)
class Level:
    """One level: its ``index`` (0: crude Monte Carlo), its threshold ``b`` (the next level's samples have
    g <= b; 0 on the last), conditional probability ``p`` of g <= b among this level's samples, ``gamma``
    (chain correlation factor), ``acceptance`` (mean acceptance of its chain steps, None on level 0) and
    ``evaluations``."""

    index: int
    b: float
    p: float
    gamma: float
    acceptance: float | None
    evaluations: int


@dataclass
class SubsetResult:
    """Outcome of :func:`subset_simulation`.

    ``probability``: the estimate of P(g <= 0), None when it was only bounded (``bounded``);
    ``cov``: its coefficient of variation (None when bounded); ``upper95``: one-sided 95 % upper
    bound; ``evaluations``; ``levels``; ``bounded``: True when the run stopped before reaching g <= 0
    (the ``floor`` was passed or the budget spent), then ``upper95`` bounds P(g <= b) at the last
    threshold reached, an upper bound of P(g <= 0); ``lowest``: the smallest g values of the last
    level with their vectors (``lowest_u``, rows) and their addresses (level, step, chain) for
    :func:`regenerate`; ``lowest_batch``: for each, the record key and row of the batch its g value was
    evaluated in; ``cov_independent``: Au & Beck's CoV with the levels taken as independent (lower:
    module doc)."""

    probability: float | None
    cov: float | None
    upper95: float
    evaluations: int
    levels: list[Level]
    bounded: bool
    seed: int
    n_per_level: int
    p0: float
    lowest: list[tuple[float, tuple[int, int, int]]] = field(default_factory=list)
    lowest_u: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)), repr=False)
    cov_independent: float | None = None
    lowest_batch: list[tuple[str, int]] = field(default_factory=list)

    @property
    def lower95(self) -> float | None:
        """One-sided 95 % lower bound of the estimate (:func:`lower_bound`); None when only bounded."""
        return None if self.probability is None or self.cov is None else lower_bound(self.probability, self.cov)


def upper_bound(p: float, cov: float) -> float:
    """One-sided 95 % upper bound of a probability estimate ``p`` with coefficient of variation ``cov``,
    the estimate taken as log-normal (a product of level estimates): p exp(1.645 sqrt(ln(1 + cov^2)))."""
    return float(p * np.exp(Z95 * np.sqrt(np.log1p(cov * cov))))


def lower_bound(p: float, cov: float) -> float:
    """One-sided 95 % lower bound of a probability estimate ``p`` with coefficient of variation ``cov``, the
    estimate taken as log-normal (:func:`upper_bound`): p exp(-1.645 sqrt(ln(1 + cov^2)))."""
    return float(p * np.exp(-Z95 * np.sqrt(np.log1p(cov * cov))))


class NpyRecord(MutableMapping[str, np.ndarray]):
    """A record of limit-state batches on disk: one ``.npy`` per key in ``folder`` (written to a
    temporary name and renamed, so a killed run leaves whole batches only)."""

    def __init__(self, folder: str | Path):
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)

    def _path(self, key: str) -> Path:
        return self.folder / f"{key.replace(':', '_')}.npy"

    def __getitem__(self, key: str) -> np.ndarray:
        path = self._path(key)
        if not path.exists():
            raise KeyError(key)
        return np.load(path)

    def __setitem__(self, key: str, value: np.ndarray) -> None:
        tmp = self.folder / f".{key.replace(':', '_')}.tmp.npy"
        np.save(tmp, np.asarray(value))
        os.replace(tmp, self._path(key))

    def __delitem__(self, key: str) -> None:
        self._path(key).unlink()

    def __iter__(self) -> Iterator[str]:
        return (p.stem.replace("_", ":") for p in sorted(self.folder.glob("*.npy")) if not p.name.startswith("."))

    def __len__(self) -> int:
        return sum(1 for _ in self)


def _normals(seed: int, level: int, step: int, shape: tuple[int, int]) -> np.ndarray:
    return np.random.default_rng([int(seed), int(level), int(step)]).standard_normal(shape)


def _candidates(u: np.ndarray, rng: np.random.Generator, width: float = PROPOSAL_WIDTH) -> np.ndarray:
    """Modified Metropolis candidates (Au & Beck 2001) of the chain states ``u`` (Nc, d): per component a
    uniform step of ``width``, kept with probability min(1, phi(new) / phi(old)).

    The steps are ``rng.uniform(-width / 2, width / 2)``'s numbers, made as it makes them (a standard uniform
    times the range plus the low end, bit for bit), in place: a landing's chains move 10^7 components a step,
    and fresh temporaries of that size cost as much as the random numbers (and the memory of the chains' states
    again: the keep decisions go by blocks of :data:`CANDIDATE_BLOCK` numbers, drawn in the order one call draws
    them)."""
    cand = rng.random(u.shape)
    cand *= width
    cand += -0.5 * width
    cand += u
    rows = max(1, CANDIDATE_BLOCK // max(1, u.shape[1]))
    for r in range(0, len(u), rows):  # the keep decisions block by block: the same numbers, no full-size temporaries
        old, new = u[r:r + rows], cand[r:r + rows]
        ratio = np.multiply(old, old)
        ratio -= np.square(new)
        ratio *= 0.5
        np.exp(ratio, out=ratio)  # phi(new) / phi(old)
        np.copyto(new, old, where=rng.random(old.shape) >= ratio)
    return cand


class _Evaluator:
    """The limit state through the record: a recorded batch is read, a new one evaluated and recorded."""

    def __init__(self, g: LimitState | None, record: MutableMapping[str, np.ndarray] | None):
        self.g, self.record, self.evaluations = g, record, 0

    def __call__(self, key: str, u: np.ndarray) -> np.ndarray:
        self.evaluations += len(u)
        if self.record is not None and key in self.record:
            values = np.asarray(self.record[key], dtype=float)
            if values.shape != (len(u),):
                raise ValueError(f"recorded batch {key} has {values.shape} values, the run asks for {len(u)}")
            return values
        if self.g is None:
            raise KeyError(f"batch {key} is not in the record (regenerate needs a complete record)")
        values = np.asarray(self.g(u), dtype=float).reshape(len(u))
        values = np.where(np.isnan(values), -np.inf, values)  # a failed evaluation counts as failure
        if self.record is not None:
            self.record[key] = values
        return values


def _gamma(indicator: np.ndarray, p: float) -> float:
    """Au & Beck (2001) eq. 29: correlation factor of a level's estimate from the indicators (Nc, Ns) of
    its chains (row: one chain, column: its step), p the level's conditional probability."""
    nc, ns = indicator.shape
    r0 = p * (1.0 - p)
    if ns < 2 or r0 <= 0.0:
        return 0.0
    n = nc * ns
    x = indicator.astype(float)
    gamma = 0.0
    for tau in range(1, ns):
        r = float(np.sum(x[:, :-tau] * x[:, tau:])) / (n - tau * nc) - p * p
        gamma += 2.0 * (1.0 - tau * nc / n) * r / r0
    return max(gamma, 0.0)


def _lineage_terms(indicator: np.ndarray, roots: np.ndarray, p: float, n_roots: int) -> np.ndarray:
    """Per root lineage, its linearised share in log p_j of one level j >= 1: (s_r - p n_r) / (p N), s_r
    the samples with g <= b_j of the chains descending from root r, n_r all their samples, N the level's
    samples; ``indicator`` (Nc, Ns) of the chains, ``roots`` (Nc,) each chain's root (:func:`_lineage_var`)."""
    nc, ns = indicator.shape
    s = np.bincount(roots, weights=indicator.sum(axis=1), minlength=n_roots)
    n = np.bincount(roots, minlength=n_roots) * ns
    return (s - p * n) / (p * nc * ns)


def _lineage_var(terms: np.ndarray, p_first: float, n_per_level: int) -> float:
    """Variance of log P: level 0's binomial term (1 - p_0) / (p_0 N) plus the cluster (sandwich) variance
    of the levels >= 1 over the root lineages, R / (R - 1) sum_r (sum_j term_rj)^2. Every chain of a level
    descends from one of the R chains of level 1, which start from independent level-0 samples: summing a
    lineage's shares over the levels before squaring counts the correlation within chains (Au & Beck's
    gamma) and between levels (the seeds of level j + 1 are states of level j's chains), which Au & Beck's
    sum over independent levels leaves out (docs/rare-events.md, measured)."""
    r = len(terms)
    level0 = (1.0 - p_first) / (p_first * n_per_level) if p_first > 0 else 0.0
    return float(level0 + (r / (r - 1) if r > 1 else 1.0) * np.sum(terms * terms))


class _Lowest:
    """The k samples of smallest g among those offered to it, ties to the one offered first (the order a
    stable sort of all of them gives), with their vectors in k slots and per sample 7 integers ``meta``
    (address: level, step, chain; root; evaluated at: level, step, row). An offered sample is copied only
    when it enters: a landing's vector is 0.5 MB, and copying every chain state at every step cost as much
    as drawing the candidates."""

    def __init__(self, u: np.ndarray, g: np.ndarray, seq: np.ndarray, meta: np.ndarray):
        self.u, self.g, self.seq, self.meta = u, g, seq, meta  # taken, not copied

    @classmethod
    def empty(cls, k: int, dimension: int) -> _Lowest:
        """No sample yet: every slot free (g = +inf, offered last)."""
        return cls(np.empty((k, dimension)), np.full(k, np.inf), np.full(k, np.iinfo(np.int64).max),
                   np.zeros((k, 7), dtype=int))

    def offer(self, u: np.ndarray, g: np.ndarray, seq: np.ndarray, meta: np.ndarray) -> None:
        """Offer samples ``u`` (m, d) with values ``g``, offer order ``seq`` (later samples larger) and ``meta``."""
        k = len(self.g)
        order = np.lexsort((np.concatenate([self.seq, seq]), np.concatenate([self.g, g])))[:k]
        entering = order[order >= k] - k
        free = np.setdiff1d(np.arange(k), order[order < k])
        self.u[free], self.g[free] = u[entering], g[entering]
        self.seq[free], self.meta[free] = seq[entering], meta[entering]

    def sorted(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(vectors, g, meta) of the k samples, smallest g first (ties: offered first)."""
        order = np.lexsort((self.seq, self.g))
        return self.u[order], self.g[order], self.meta[order]


def _meta(level: int, step: int, nc: int, roots: np.ndarray, evaluated: np.ndarray) -> np.ndarray:
    """:class:`_Lowest`'s integers of the nc chain states of (``level``, ``step``)."""
    return np.column_stack([np.full(nc, level), np.full(nc, step), np.arange(nc), roots, evaluated])


def _first_level(n_per_level: int, nc: int, first: tuple[int | None, int | None]) -> tuple[int, int]:
    """Level 0's samples and batch size: ``first`` = (samples, batch), None for N and p0 N; checked."""
    n_first, batch = first[0] or n_per_level, first[1] or nc
    if n_first < nc or n_first % batch:
        raise ValueError(f"level 0 takes at least p0 N = {nc} samples in whole batches of {batch}, not {n_first}")
    return n_first, batch


def _run(evaluate: _Evaluator, dimension: int, seed: int, n_per_level: int, p0: float, max_evaluations: int | None,
         floor: float | None, keep: int, width: float, stop_at: tuple[int, int] | None = None,
         first: tuple[int | None, int | None] = (None, None), progress: Progress | None = None):
    nc = int(round(p0 * n_per_level))
    ns = n_per_level // nc
    if nc < 1 or ns * nc != n_per_level:
        raise ValueError(f"n_per_level {n_per_level} must be a multiple of 1 / p0 = {1 / p0:g}")
    n_first, batch = _first_level(n_per_level, nc, first)
    # level 0: crude Monte Carlo of n_first samples in batches; keep the nc smallest
    lowest = _Lowest.empty(nc, dimension)
    all_g = np.empty((batch, n_first // batch))
    rows, chains = np.arange(batch), np.arange(nc)
    for step in range(n_first // batch):
        u = _normals(seed, 0, step, (batch, dimension))
        if stop_at == (0, step):
            return u
        g = evaluate(f"0:{step}", u)
        all_g[:, step] = g
        at = np.column_stack([np.zeros(batch, int), np.full(batch, step), rows])
        lowest.offer(u, g, step * batch + rows, _meta(0, step, batch, np.zeros(batch, int), at))
        del u  # a level-0 batch is as large as the chains' states: not held past its step
    seeds_u, seeds_g, meta = lowest.sorted()
    seeds_a, seeds_e = meta[:, :3], meta[:, 4:]  # each seed's address, and where it was evaluated: (level, step, row)
    seeds_r = chains  # the root of each seed: the level-1 chain its lineage starts (:func:`_lineage_var`)
    chain_r = seeds_r
    terms = np.zeros(nc)  # per root, the sum over levels >= 1 of its linearised share (:func:`_lineage_var`)
    levels: list[Level] = []
    log_p, cov2, level, acceptance = 0.0, 0.0, 0, None
    while True:
        flat = np.sort(all_g.ravel())
        failures = int(np.sum(flat <= 0.0))
        last = failures >= nc
        b = 0.0 if last else float(flat[nc - 1])
        samples = n_first if level == 0 else n_per_level
        p = failures / samples if last else nc / samples
        indicator = all_g <= b
        gamma = 0.0 if level == 0 else _gamma(indicator, p)
        if p > 0:
            cov2 += (1.0 - p) / (p * samples) * (1.0 + gamma)
            log_p += np.log(p)
            if level > 0:
                terms += _lineage_terms(indicator, chain_r, p, nc)
        levels.append(Level(level, b, p, gamma, acceptance, n_first if level == 0 else n_per_level - nc))
        spent = sum(lv.evaluations for lv in levels)
        if progress is not None:
            progress(levels[-1], float(np.exp(log_p)), spent)
        lowest = [(float(g), tuple(int(x) for x in a)) for g, a in zip(seeds_g[:keep], seeds_a[:keep])]
        batches = [(f"{e[0]}:{e[1]}", int(e[2])) for e in seeds_e[:keep]]
        var_log = _lineage_var(terms, levels[0].p, n_first)
        cov = float(np.sqrt(np.expm1(var_log)))
        if last:
            prob = float(np.exp(log_p))
            return SubsetResult(prob, cov, upper_bound(prob, cov), spent, levels, False, seed, n_per_level, p0, lowest,
                                seeds_u[:keep], float(np.sqrt(cov2)), batches)
        reached = float(np.exp(log_p))  # P(g <= b): an upper bound of P(g <= 0) while b > 0
        bound = upper_bound(reached, cov)
        if ((floor is not None and bound < floor) or len(levels) >= MAX_LEVELS
                or (max_evaluations is not None and spent + n_per_level - nc > max_evaluations)):
            return SubsetResult(None, None, bound, spent, levels, True, seed, n_per_level, p0, lowest, seeds_u[:keep],
                                None, batches)
        level += 1
        # chains from the nc seeds, all advancing one step per batch (modified Metropolis)
        accepted = []
        state_u, state_g, state_e = seeds_u.copy(), seeds_g.copy(), seeds_e.copy()
        all_g = np.empty((nc, ns))
        all_g[:, 0] = state_g
        if stop_at == (level, 0):
            return state_u
        chain_r = seeds_r
        lowest = _Lowest(seeds_u, seeds_g, chains.copy(), _meta(level, 0, nc, chain_r, seeds_e))
        for step in range(1, ns):
            cand = _candidates(state_u, np.random.default_rng([seed, level, step]), width)
            g = evaluate(f"{level}:{step}", cand)
            ok = g <= b
            np.copyto(state_u, cand, where=ok[:, None])
            state_g[ok] = g[ok]
            del cand  # not held while the next candidates are drawn
            state_e[ok] = np.column_stack([np.full(nc, level), np.full(nc, step), chains])[ok]
            if stop_at == (level, step):
                return state_u
            all_g[:, step] = state_g
            accepted.append(float(np.mean(ok)))
            lowest.offer(state_u, state_g, step * nc + chains, _meta(level, step, nc, chain_r, state_e))
        seeds_u, seeds_g, meta = lowest.sorted()
        seeds_a, seeds_r, seeds_e = meta[:, :3], meta[:, 3], meta[:, 4:]
        acceptance = float(np.mean(accepted)) if accepted else None


def subset_simulation(limit_state: LimitState, dimension: int, *, seed: int, n_per_level: int = 3000,
                      p0: float = 0.1, max_evaluations: int | None = None, floor: float | None = None,
                      keep: int = 5, record: MutableMapping[str, np.ndarray] | None = None,
                      width: float = PROPOSAL_WIDTH, n_first: int | None = None,
                      first_batch: int | None = None, progress: Progress | None = None) -> SubsetResult:
    """P(g(U) <= 0) for U standard normal in ``dimension`` dimensions by subset simulation (module doc).

    Parameters
    ----------
    limit_state
        g(U (n, d)) -> (n,), called with batches of ``p0 n_per_level`` points; failure where g <= 0.
        A NaN value counts as a failure (g = -inf): for a landing that diverged, conservative.
    dimension
        d, the number of independent standard normal inputs.
    seed
        Seeds every batch's normals (module doc).
    n_per_level
        Samples per level N (a multiple of 1 / p0); 3000 gives a coefficient of variation of about
        0.25 at 1e-6 (docs/rare-events.md).
    p0
        Conditional probability of each level.
    max_evaluations
        Budget: no level is started that would pass it (the result is then ``bounded``).
    floor
        Stop as soon as the 95 % bound of the level reached is below ``floor`` (e.g. 1e-9): the result
        is then "P below ``upper95`` at 95 %" (``bounded``).
    keep
        How many of the last level's smallest-g samples to return with their vectors.
    record
        Mapping "level:step" -> g values of each batch (resume and replay); None: not recorded.
    width
        Width of the chains' uniform component steps (default :data:`PROPOSAL_WIDTH`; any width keeps the
        chains' stationary law; docs/rare-events.md compares widths); :func:`regenerate` needs the same.
    n_first, first_batch
        Level 0's crude Monte Carlo samples (default N) and the batches they are drawn and evaluated in
        (default p0 N; batch k's normals from ``default_rng([seed, 0, k])``): level 0 gives P(g <= b_1) =
        p0 N / ``n_first`` at the variance of its p0 N seeds (1 / (p0 N)) whatever ``n_first``, so a larger
        level 0 does the first levels without chains, and estimates with the same ``seed`` and
        ``first_batch`` read the same level 0 from one record (:func:`regenerate` needs the same).
    progress
        Called after each level (:data:`Progress`): a long estimate's progress, e.g. on stderr.

    Returns
    -------
    SubsetResult
    """
    return _run(_Evaluator(limit_state, record), int(dimension), int(seed), int(n_per_level), float(p0),
                max_evaluations, floor, int(keep), _width(width), first=(n_first, first_batch), progress=progress)


def regenerate(record: MutableMapping[str, np.ndarray], dimension: int, *, seed: int, address: tuple[int, int, int],
               n_per_level: int = 3000, p0: float = 0.1, width: float = PROPOSAL_WIDTH, n_first: int | None = None,
               first_batch: int | None = None) -> np.ndarray:
    """The vector (d,) of the sample at ``address`` (level, step, chain) of a run of
    :func:`subset_simulation` with the same ``seed``, ``n_per_level``, ``p0``, ``width``, ``n_first`` and
    ``first_batch``, rebuilt from the seed and the run's ``record`` without evaluating the limit state."""
    level, step, chain = (int(a) for a in address)
    states = _run(_Evaluator(None, record), int(dimension), int(seed), int(n_per_level), float(p0), None, None, 0,
                  _width(width), stop_at=(level, step), first=(n_first, first_batch))
    return states[chain]


def _width(width: float) -> float:
    """The chains' step width, checked positive."""
    if not float(width) > 0.0:
        raise ValueError(f"the step width must be positive, not {width}")
    return float(width)
