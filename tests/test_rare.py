"""Subset simulation (criteria.rare): known answers, reproducibility, resume and replay from the record."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import chi2, norm

from criteria import rare
from criteria.bench_rare import _passes, problems, summarise
from criteria.rare import NpyRecord, _candidates, _Lowest, lower_bound, regenerate, subset_simulation, upper_bound

D = 20


def linear(beta: float, d: int = D):
    return lambda u: beta - u.sum(axis=1) / np.sqrt(d)


def test_linear_1e5_over_seeds_within_its_reported_error():
    p_true = 1e-5
    runs = [subset_simulation(linear(-norm.ppf(p_true)), D, seed=s, n_per_level=1000) for s in range(12)]
    p = np.array([r.probability for r in runs])
    cov = np.median([r.cov for r in runs])
    assert 0.6 < np.median(p) / p_true < 1.6
    assert 0.2 < cov < 0.5
    assert all(r.evaluations <= 1000 + 5 * 900 for r in runs)  # at most 6 levels


def test_chi_square_tail():
    c = chi2.isf(1e-4, D)
    runs = [subset_simulation(lambda u: c - (u * u).sum(axis=1), D, seed=s, n_per_level=1000) for s in range(10)]
    assert 0.5 < np.median([r.probability for r in runs]) / 1e-4 < 2.0


def test_same_seed_same_numbers_and_other_seed_other_numbers():
    g = linear(3.0)
    a, b, c = (subset_simulation(g, D, seed=s, n_per_level=500) for s in (7, 7, 8))
    assert a.probability == b.probability and a.cov == b.cov
    assert a.probability != c.probability


def test_failed_evaluations_count_as_failures():
    """A NaN limit state (a diverged landing) is a failure: P(NaN) = 1 here."""
    r = subset_simulation(lambda u: np.full(len(u), np.nan), 3, seed=0, n_per_level=100)
    assert r.probability == 1.0


def test_floor_gives_a_bound_below_it():
    r = subset_simulation(linear(8.0), D, seed=1, n_per_level=500, floor=1e-6)
    assert r.bounded and r.probability is None and r.cov is None
    assert r.upper95 < 1e-6
    assert r.upper95 > norm.sf(8.0)  # a true bound


def test_progress_after_every_level():
    """``progress`` gets each level (numbered from 0, crude Monte Carlo), P beyond its threshold so far (p0^j,
    then the estimate) and the evaluations spent, as the result has them."""
    seen = []
    r = subset_simulation(linear(4.0), D, seed=3, n_per_level=500, progress=lambda lv, p, n: seen.append((lv, p, n)))
    assert [lv for lv, _, _ in seen] == r.levels and len(r.levels) > 2
    assert [lv.index for lv in r.levels] == list(range(len(r.levels)))
    assert [p for _, p, _ in seen[:-1]] == pytest.approx([0.1 ** (j + 1) for j in range(len(seen) - 1)])
    assert seen[-1][1] == r.probability and seen[-1][2] == r.evaluations
    assert [n for _, _, n in seen] == sorted(n for _, _, n in seen)


def test_budget_stops_before_passing_it():
    r = subset_simulation(linear(6.0), D, seed=1, n_per_level=500, max_evaluations=2000)
    assert r.bounded and r.evaluations <= 2000


def test_resume_reads_the_record_and_replay_regenerates_the_vectors(tmp_path):
    calls = []

    def g(u):
        calls.append(len(u))
        return 3.5 - u.sum(axis=1) / np.sqrt(D)

    record = NpyRecord(tmp_path / "record")
    first = subset_simulation(g, D, seed=3, n_per_level=500, record=record)
    n_calls = len(calls)
    again = subset_simulation(g, D, seed=3, n_per_level=500, record=NpyRecord(tmp_path / "record"))
    assert len(calls) == n_calls  # nothing evaluated again
    assert again.probability == first.probability
    for (value, address), u in zip(first.lowest, first.lowest_u):
        v = regenerate(record, D, seed=3, address=address, n_per_level=500)
        np.testing.assert_array_equal(v, u)
        assert g(v[None])[0] == value
    assert len(calls) == n_calls + len(first.lowest)


def test_upper_bound_above_the_estimate():
    assert upper_bound(1e-6, 0.3) > 1e-6
    assert upper_bound(1e-6, 0.3) == pytest.approx(1e-6 * np.exp(1.6449 * np.sqrt(np.log(1.09))), rel=1e-4)


def test_lower_bound_mirrors_the_upper_one_in_log():
    assert lower_bound(1e-6, 0.3) == pytest.approx(1e-6 * np.exp(-1.6449 * np.sqrt(np.log(1.09))), rel=1e-4)
    assert lower_bound(2e-5, 0.5) * upper_bound(2e-5, 0.5) == pytest.approx(4e-10, rel=1e-12)
    assert lower_bound(1e-6, 0.0) == upper_bound(1e-6, 0.0) == 1e-6


def test_bench_problems_exact_answers_and_pass_rule():
    named = {n: (p, g) for n, p, g in problems(d=4)}
    p, g = named["series_1e-04"]
    assert p == pytest.approx(1e-4, rel=1e-9)
    rng = np.random.default_rng(0)
    u = rng.standard_normal((400_000, 4)) * 1.0
    # a looser series problem checked by crude Monte Carlo: same formula at beta = 1
    b = 1.0
    mc = np.mean(np.minimum(b - u[:, :2].sum(1) / np.sqrt(2), b - u[:, 2:].sum(1) / np.sqrt(2)) <= 0)
    assert mc == pytest.approx(1 - (1 - norm.sf(b)) ** 2, abs=3e-3)
    good = summarise("x", 1e-6, np.array([1e-6, 1.2e-6, 0.8e-6]), np.array([0.2, 0.2, 0.2]), np.array([1, 1, 1]))
    assert _passes(good, 20_000)
    assert not _passes({**good, "p_median": 2e-6}, 20_000)
    assert not _passes({**good, "evaluations": 25_000}, 20_000)


def test_lineage_cov_matches_the_scatter_over_seeds_where_independent_levels_fall_short():
    """The reported CoV counts the correlation between levels: over 40 seeds the observed CoV is within
    a factor 1.3 of the median reported one (1.05 here), which is above Au & Beck's independent-level
    CoV (0.38 against 0.32)."""
    p_true = 1e-5
    runs = [subset_simulation(linear(-norm.ppf(p_true)), D, seed=100 + s, n_per_level=1000, keep=0) for s in range(40)]
    p = np.array([r.probability for r in runs])
    observed = np.std(p, ddof=1) / np.mean(p)
    reported = np.median([r.cov for r in runs])
    assert 1 / 1.3 < observed / reported < 1.3
    assert reported > np.median([r.cov_independent for r in runs])


def test_lowest_samples_name_the_batch_their_value_was_evaluated_in(tmp_path):
    record = NpyRecord(tmp_path / "record")
    r = subset_simulation(linear(3.5), D, seed=4, n_per_level=500, record=record)
    assert len(r.lowest_batch) == len(r.lowest) == 5
    for (value, _), (key, row) in zip(r.lowest, r.lowest_batch):
        assert record[key][row] == value


def test_a_narrower_step_is_accepted_more_often_and_replays_with_its_own_width(tmp_path):
    g = linear(3.5)
    wide, narrow = (subset_simulation(g, D, seed=5, n_per_level=500, width=w, record=NpyRecord(tmp_path / f"w{w}"))
                    for w in (2.0, 0.5))
    assert min(lv.acceptance for lv in narrow.levels[1:]) > max(lv.acceptance for lv in wide.levels[1:])
    (value, address), u = narrow.lowest[0], narrow.lowest_u[0]
    np.testing.assert_array_equal(regenerate(NpyRecord(tmp_path / "w0.5"), D, seed=5, address=address,
                                             n_per_level=500, width=0.5), u)
    if address[0] > 0:  # a chain state: the default width would have moved it elsewhere
        assert not np.array_equal(regenerate(NpyRecord(tmp_path / "w0.5"), D, seed=5, address=address,
                                             n_per_level=500), u)


def test_the_step_width_must_be_positive():
    with pytest.raises(ValueError, match="positive"):
        subset_simulation(linear(3.0), D, seed=1, n_per_level=100, width=0.0)


def test_the_lowest_kept_are_those_a_stable_sort_of_every_offered_sample_gives():
    """:class:`criteria.rare._Lowest` against its definition: the k smallest of all samples offered, ties to
    the one offered first (values rounded so that ties are many), vectors and integers alike."""
    rng = np.random.default_rng(5)
    k, d, batches = 7, 4, 6
    u = rng.standard_normal((batches, k, d))
    g = np.round(rng.standard_normal((batches, k)), 1)
    g[2, 3] = np.inf
    meta = rng.integers(0, 100, (batches, k, 7))
    lowest = _Lowest.empty(k, d)
    for b in range(batches):
        lowest.offer(u[b], g[b], b * k + np.arange(k), meta[b])
    order = np.argsort(g.ravel(), kind="stable")[:k]
    kept_u, kept_g, kept_meta = lowest.sorted()
    assert np.array_equal(kept_g, g.ravel()[order])
    assert np.array_equal(kept_u, u.reshape(-1, d)[order]) and np.array_equal(kept_meta, meta.reshape(-1, 7)[order])


@pytest.mark.parametrize("block", [rare.CANDIDATE_BLOCK, 900])
def test_candidates_are_modified_metropolis_steps_of_numpys_uniform_draws(block, monkeypatch):
    """``_candidates`` against Au & Beck's rule written out: uniform steps of the width (numpy's ``uniform``),
    each kept when a second uniform is below phi(new) / phi(old), else the component stays; the keep
    decisions made in one block or in blocks of 3 chains (the last one of 2) alike."""
    monkeypatch.setattr(rare, "CANDIDATE_BLOCK", block)
    u = np.random.default_rng(1).standard_normal((20, 300))
    for width in (2.0, 0.7):
        rng = np.random.default_rng([3, 1, 4])
        step = rng.uniform(-0.5 * width, 0.5 * width, u.shape)
        keep = rng.random(u.shape) < norm.pdf(u + step) / norm.pdf(u)
        expected = np.where(keep, u + step, u)
        got = _candidates(u, np.random.default_rng([3, 1, 4]), width)
        moved = got != u
        assert np.array_equal(moved, keep & (step != 0.0))
        assert np.allclose(got, expected, rtol=0, atol=1e-15)


def test_a_larger_level_0_is_shared_by_estimates_at_other_n_and_replays():
    """``n_first``: level 0 of 8000 crude samples in batches of 400 gives P(g <= b_1) = p0 N / 8000; an
    estimate at another N with the same batches reads that level from the record and evaluates none of it;
    the lowest samples regenerate; the default is level 0 of N in batches of p0 N."""
    flown: list[str] = []
    level0: dict[str, np.ndarray] = {}

    class Logged(dict):
        """A record whose level 0 is shared (as ``mops assess`` keeps it), the rest its own; logs what is written."""

        def _of(self, key):
            return level0 if key.startswith("0:") else self.own

        def __init__(self):
            super().__init__()
            self.own: dict[str, np.ndarray] = {}

        def __setitem__(self, key, value):
            flown.append(key)
            self._of(key)[key] = value

        def __contains__(self, key):
            return key in self._of(key)

        def __getitem__(self, key):
            return self._of(key)[key]

    def g(u):
        return 3.2 - u.sum(axis=1) / np.sqrt(D)

    wide = subset_simulation(g, D, seed=4, n_per_level=1000, record=Logged(), n_first=8000, first_batch=400)
    assert wide.levels[0].p == 100 / 8000 and wide.levels[0].evaluations == 8000
    assert 0.3 < wide.probability / norm.sf(3.2) < 3.0
    first_flown = list(flown)
    record = Logged()
    other = subset_simulation(g, D, seed=4, n_per_level=2000, record=record, n_first=8000, first_batch=400)
    assert other.levels[0].p == 200 / 8000
    assert not [k for k in flown[len(first_flown):] if k.startswith("0:")]  # level 0 read, not evaluated
    for (value, address), u in zip(other.lowest, other.lowest_u):
        v = regenerate(record, D, seed=4, address=address, n_per_level=2000, n_first=8000, first_batch=400)
        np.testing.assert_array_equal(v, u)
    plain = subset_simulation(g, D, seed=4, n_per_level=1000)
    explicit = subset_simulation(g, D, seed=4, n_per_level=1000, n_first=1000, first_batch=100)
    assert (plain.probability, plain.cov, plain.evaluations) == (explicit.probability, explicit.cov, explicit.evaluations)
    with pytest.raises(ValueError, match="whole batches"):
        subset_simulation(g, D, seed=4, n_per_level=1000, n_first=1050, first_batch=100)


def test_bench_rare_runs_the_estimator_with_a_larger_level_0():
    """``mops bench rare --first``: every problem's level 0 is the 2000 samples asked for (its evaluations
    count them), the estimates near their exact probabilities at 2 seeds and N = 500."""
    from criteria import bench_rare

    out = bench_rare.main(["--seeds", "2", "--no-openturns", "--n-per-level", "500", "--first", "2000"])
    assert out["first"] == 2000 and out["n_per_level"] == 500 and len(out["problems"]) == 9
    for row in out["problems"]:
        assert row["evaluations"] >= 2000
        assert 0.05 < row["p_median"] / row["p_true"] < 20
