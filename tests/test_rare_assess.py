"""``mops assess --method subset`` (mops.commands.assess.subset.assess_subset) on a run folder of the autoland with
short landings: every quantity answered, the record resumes without flying, the lowest-margin landings
regenerate from the chains' seed and the record and replay bit for bit, the exceedance panel shows the
subset estimate."""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import yaml

from mops.commands.assess import budget, figure, landings, memory, subset
from mops.commands.assess.budget import (
    COV2_N_PER_LEVEL,
    COV2_N_PER_LEVEL_MAX,
    next_estimates,
    subset_n_per_level,
)
from mops.commands.assess.files import write_subset
from mops.commands.assess.subset import assess_subset
from mops.record.reader import RunFolder
from mops.runfile import load_run

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory) -> Path:
    """The committed autoland design's run folder, its assessment flying 20 s landings from 700 m out."""
    folder = tmp_path_factory.mktemp("autoland")
    run = yaml.safe_load(load_run(ROOT / "setups/autoland.yaml").resolved)
    run["assessment"]["args"] = {"duration": 20.0, "x_start": -700.0}
    (folder / "run.yaml").write_text(yaml.safe_dump(run, sort_keys=False))
    shutil.copy(ROOT / "setups/results/autoland.result.json", folder / "result.json")
    return folder


MAX_LANDINGS = 1200  # 200 per quantity: level 0 of 100 and one level of chains (90)


def _assess(run_dir: Path, **kw):
    with pytest.MonkeyPatch.context() as m:
        m.setattr(subset, "SUBSET_PROBE_N", 100)
        return assess_subset(run_dir, target_cov=0.9, max_landings=MAX_LANDINGS, landings=100, stream=None, **kw)


@pytest.fixture(scope="module")
def assessed(run_dir):
    return _assess(run_dir)


def test_the_spread_in_decades_of_a_log_normal_estimate():
    """sd of log10 P from the CoV: one decade where ln(1 + CoV^2) = (ln 10)^2; small CoVs: CoV / ln 10."""
    assert subset.sd_log10(np.sqrt(np.expm1(np.log(10.0) ** 2))) == pytest.approx(1.0, rel=1e-12)
    assert subset.sd_log10(1e-4) == pytest.approx(1e-4 / np.log(10.0), rel=1e-7)
    assert subset.sd_log10(None) is None


def test_a_verdict_is_undecided_while_the_bounds_hold_the_allowed_probability():
    assert subset.verdict(6e-7, 1.4e-7, 1e-6) == "met"
    assert subset.verdict(4.9e-5, 1.0e-5, 1e-6) == "not met"
    assert subset.verdict(2.4e-6, 1.0e-7, 1e-6) == "undecided"
    assert subset.verdict(1.5e-8, None, 1e-6) == "met"  # only bounded: below the bound at 95 %
    assert subset.verdict(2e-6, None, 1e-6) == "undecided"  # a bound above the allowance decides nothing


def test_n_per_level_from_the_target_cov():
    assert subset_n_per_level(1e-6, 0.3) == 2340  # 35 x 6 levels / 0.09, up to a multiple of 10
    assert subset_n_per_level(1e-4, 0.3) < subset_n_per_level(1e-7, 0.3)


def test_second_estimates_sized_by_their_own_cov_the_cheapest_first():
    first = {"a": SimpleNamespace(probability=1e-7, cov=0.8, n_per_level=500),  # 7 levels: 500 0.64 / 7 = 45.7
             "b": SimpleNamespace(probability=1e-5, cov=0.6, n_per_level=1000),  # 5 levels: 72
             "c": SimpleNamespace(probability=1e-4, cov=0.2, n_per_level=500),  # 2: below the benchmark's 35
             "d": SimpleNamespace(probability=1e-9, cov=1e20, n_per_level=500)}  # degenerate: capped
    plan = next_estimates(first, 0.3)
    assert [name for name, _, _ in plan] == ["c", "b", "a", "d"]
    sizes = {name: n for name, n, _ in plan}
    assert sizes["b"] == subset_n_per_level(1e-5, 0.3, cov2_n_per_level=72.0) == 4000
    assert sizes["a"] == subset_n_per_level(1e-7, 0.3, cov2_n_per_level=0.64 * 500 / 7)
    assert sizes["c"] == subset_n_per_level(1e-4, 0.3, cov2_n_per_level=COV2_N_PER_LEVEL)
    assert sizes["d"] == subset_n_per_level(1e-9, 0.3, cov2_n_per_level=COV2_N_PER_LEVEL_MAX)
    costs = [cost for _, _, cost in plan]
    assert costs == sorted(costs)


def test_the_landings_an_estimate_at_the_target_would_take():
    """As its second estimate would be planned; a lower figure where the measured CoV^2 N / levels passes the
    cap of the planner; nothing asked of an estimate at the target or only bounded."""
    sink = SimpleNamespace(probability=2.4e-5, cov=0.52, n_per_level=2220, bounded=False)  # 5 levels: 120
    (_, n, cost), = next_estimates({"q": sink}, 0.3)
    assert budget.landings_for_target(sink, 0.3) == (cost, False)
    assert n == subset_n_per_level(2.4e-5, 0.3, cov2_n_per_level=0.52**2 * 2220 / 5)
    bank = SimpleNamespace(probability=8.9e-14, cov=1e15, n_per_level=500, bounded=False)
    assert budget.landings_for_target(bank, 0.3)[1] is True
    assert budget.landings_for_target(SimpleNamespace(probability=1e-4, cov=0.25, n_per_level=500, bounded=False),
                                      0.3) is None
    assert budget.landings_for_target(SimpleNamespace(probability=1e-10, cov=None, n_per_level=500, bounded=True),
                                      0.3) is None


def test_a_second_estimate_is_budgeted_one_level_more_than_its_first():
    """P = 1.4e-3 takes 3 levels: the budget holds level 0 and three more (N (1 + 3 x 0.9)), past a fifth
    more of three levels, which stopped such an estimate one level short."""
    assert budget._subset_cost(1.4e-3, 1970) >= 1970 * (1 + 3 * 0.9)
    assert budget._subset_cost(1e-7, 1000) == int(1000 * 1.2 * (1 + 6 * 0.9))  # deep: the fifth more decides


def test_a_second_estimate_gets_the_n_the_budget_left_affords(run_dir, monkeypatch):
    """A second estimate the budget left cannot pay for at its N runs at the N it affords, when at least twice
    the first's; else the first stays (a started estimate stopped by the budget ends bounded)."""
    first = SimpleNamespace(probability=9.4e-7, cov=1.19, n_per_level=500, bounded=False, evaluations=3200,
                            upper95=4.4e-6, lower95=1.8e-7)
    (_, n, cost), = next_estimates({"q": first}, 0.3)
    started = []

    def fake_subset(limit_state, dimension, *, n_per_level, max_evaluations, **kw):
        started.append((n_per_level, max_evaluations))
        return first if n_per_level == 500 else SimpleNamespace(**{**vars(first), "n_per_level": n_per_level, "cov": 0.3})

    rare = SimpleNamespace(dimension=lambda **a: 3, subset=fake_subset)
    monkeypatch.setattr(subset, "_rare_path", lambda loaded, block: (rare, {}))
    monkeypatch.setattr(subset, "_subset_row", lambda name, *a: {"quantity": name})
    monkeypatch.setattr(subset, "SUBSET_PROBE_N", 500)
    runs = {}
    for left in (cost, cost // 2, budget._subset_cost(9.4e-7, 1000) - 1):
        started.clear()
        assess_subset(run_dir, seed=7, max_landings=3200 + left, normal=False, stream=None, quantities=["xtd_high_m"])
        runs[left] = list(started)
    assert runs[cost] == [(500, 3200 + cost), (n, cost)]  # the first: the whole share of its one quantity
    (n1, budget1), = runs[cost // 2][1:]
    assert 2 * 500 <= n1 < n and n1 % 10 == 0 and budget._subset_cost(9.4e-7, n1) == budget1 <= cost // 2
    assert budget._subset_cost(9.4e-7, n1 + 10) > cost // 2
    assert len(runs[budget._subset_cost(9.4e-7, 1000) - 1]) == 1  # N = 1000 would not fit: the first stays


def test_what_a_wave_of_second_estimates_leaves_goes_to_those_it_left_out(run_dir, monkeypatch):
    """Second estimates run in waves planned at the landings each is given: the long touchdown's second
    estimate spends half its budget, and the short touchdown, which the first wave could not afford at twice
    its first's N, gets the N the rest affords in a second wave."""
    firsts = {"xtd_high_m": SimpleNamespace(probability=1e-5, cov=0.6, n_per_level=500, bounded=False, evaluations=2300,
                                            upper95=3e-5, lower95=3.9e-6),
              "xtd_low_m": SimpleNamespace(probability=1e-7, cov=0.9, n_per_level=500, bounded=False, evaluations=3200,
                                           upper95=4e-7, lower95=2.6e-8)}
    plan = {name: (n, cost) for name, n, cost in next_estimates({"xtd_high_m": firsts["xtd_high_m"]}, 0.3)}
    n_high, cost_high = plan["xtd_high_m"]
    spent_high = n_high + (cost_high - n_high) // 2
    left = cost_high + budget._subset_cost(1e-7, 900)  # the first wave affords the short touchdown N = 900 only
    started = []

    def fake_subset(limit_state, dimension, *, n_per_level, max_evaluations, record, **kw):
        name = record.folder.name.rsplit("_n", 1)[0]
        started.append((name, n_per_level, max_evaluations))
        if n_per_level == 500:
            return firsts[name]
        used = spent_high if name == "xtd_high_m" else max_evaluations
        return SimpleNamespace(probability=firsts[name].probability, cov=0.3, n_per_level=n_per_level, bounded=False,
                               evaluations=used, upper95=2 * firsts[name].probability)

    rare = SimpleNamespace(dimension=lambda **a: 3, subset=fake_subset)
    monkeypatch.setattr(subset, "_rare_path", lambda loaded, block: (rare, {}))
    monkeypatch.setattr(subset, "_subset_row", lambda name, *a: {"quantity": name})
    monkeypatch.setattr(subset, "SUBSET_PROBE_N", 500)
    stage1 = (2300 - 500) + (3200 - 500) + 500  # level 0 of N = 500 once
    out = assess_subset(run_dir, seed=7, max_landings=stage1 + left, normal=False, stream=None,
                        quantities=["xtd_high_m", "xtd_low_m"])
    assert started[2] == ("xtd_high_m", n_high, cost_high)
    name, n_low, budget_low = started[3]
    n_afforded = budget._affordable_n(1e-7, left - spent_high)
    assert name == "xtd_low_m" and n_low == n_afforded >= 1000 and budget_low == budget._subset_cost(1e-7, n_low)
    assert out.landings_total == stage1 + spent_high + budget_low <= stage1 + left


def test_second_estimates_of_undecided_verdicts_come_first():
    first = {"cheap": SimpleNamespace(probability=1e-4, cov=0.5, n_per_level=500),
             "dear": SimpleNamespace(probability=1e-7, cov=0.9, n_per_level=500)}
    assert [name for name, _, _ in next_estimates(first, 0.3)] == ["cheap", "dear"]
    assert [name for name, _, _ in next_estimates(first, 0.3, undecided={"dear"})] == ["dear", "cheap"]


def test_the_budget_goes_first_to_a_quantity_its_first_estimate_left_undecided(run_dir, monkeypatch):
    """Two first estimates above the target CoV, a budget left for one second estimate: the long touchdown's
    (2.5e-7, bounds 3.1e-8 .. 2.0e-6 around its 1e-6: undecided, dearer) gets it, not the short touchdown's
    (met by its bound 7.5e-8, cheaper: the one the CoV alone would choose)."""
    firsts = {"xtd_high_m": SimpleNamespace(probability=2.5e-7, cov=1.99, n_per_level=500, bounded=False,
                                            evaluations=3200, upper95=2.0e-6, lower95=3.1e-8),
              "xtd_low_m": SimpleNamespace(probability=2e-8, cov=0.95, n_per_level=500, bounded=False,
                                           evaluations=3650, upper95=7.5e-8, lower95=6e-9)}
    started = []

    def fake_subset(limit_state, dimension, *, n_per_level, max_evaluations, record, **kw):
        name = record.folder.name.rsplit("_n", 1)[0]
        started.append((name, n_per_level))
        if n_per_level == 500:
            return firsts[name]
        return SimpleNamespace(**{**vars(firsts[name]), "n_per_level": n_per_level, "evaluations": max_evaluations})

    rare = SimpleNamespace(dimension=lambda **a: 3, subset=fake_subset)
    monkeypatch.setattr(subset, "_rare_path", lambda loaded, block: (rare, {}))
    monkeypatch.setattr(subset, "_subset_row", lambda name, *a: {"quantity": name})
    monkeypatch.setattr(subset, "SUBSET_PROBE_N", 500)
    stage1 = (3200 - 500) + (3650 - 500) + 500
    left = budget._subset_cost(2.5e-7, 2000)  # affords the long touchdown at N = 2000, then nothing more
    assess_subset(run_dir, seed=7, max_landings=stage1 + left, normal=False, stream=None,
                  quantities=["xtd_low_m", "xtd_high_m"])
    assert [name for name, n in started[2:]] == ["xtd_high_m"] and started[2][1] >= 2000


def test_an_estimate_still_above_the_target_is_planned_again_from_itself(run_dir, monkeypatch):
    """The sink rate's second estimate ends at CoV 0.5: a third, sized by the second's own CoV^2 N / levels,
    follows while the budget lasts; it ends at the target, and no fourth is flown."""
    first = SimpleNamespace(probability=2.4e-5, cov=0.63, n_per_level=500, bounded=False, evaluations=2300,
                            upper95=6e-5, lower95=9e-6)
    (_, n2, _), = next_estimates({"vztd_ms": first}, 0.3)
    second = SimpleNamespace(**{**vars(first), "cov": 0.5, "n_per_level": n2, "evaluations": 4 * n2})
    (_, n3, _), = next_estimates({"vztd_ms": second}, 0.3)
    started = []

    def fake_subset(limit_state, dimension, *, n_per_level, max_evaluations, **kw):
        started.append(n_per_level)
        if n_per_level == 500:
            return first
        if n_per_level == n2:
            return second
        return SimpleNamespace(**{**vars(second), "cov": 0.3, "n_per_level": n_per_level, "evaluations": 4 * n_per_level})

    rare = SimpleNamespace(dimension=lambda **a: 3, subset=fake_subset)
    monkeypatch.setattr(subset, "_rare_path", lambda loaded, block: (rare, {}))
    monkeypatch.setattr(subset, "_subset_row", lambda name, *a: {"quantity": name})
    monkeypatch.setattr(subset, "SUBSET_PROBE_N", 500)
    out = assess_subset(run_dir, seed=7, max_landings=10**7, normal=False, stream=None, quantities=["vztd_ms"])
    assert started == [500, n2, n3] and n3 > n2 > 500
    assert out.landings_total == 2300 + 4 * n2 + 4 * n3  # three estimates, each with its own level 0


def test_every_quantity_answered_within_the_budget_with_its_lowest_landings_replayed(assessed):
    assert 0 < assessed.landings_total <= MAX_LANDINGS
    for r in assessed.rows:
        assert r["p95"] > 0 and (r["bounded"] or r["p"] > 0)
        assert len(r["lowest"]) == 5 and all(low["reproduced"] for low in r["lowest"])
    summary = assessed.summary
    for q in (r["quantity"] for r in assessed.rows):
        keys = {f"p_{q}", f"cov_{q}", f"sd_log10_{q}", f"p95_{q}", f"p05_{q}", f"verdict_{q}", f"lim_{q}",
                f"landings_for_target_{q}"}
        assert keys <= set(summary)
    for r in assessed.rows:
        assert (r["p05"] is None) == r["bounded"] and (r["bounded"] or r["p05"] < r["p"] < r["p95"])
        assert r["verdict"] == subset.verdict(r["p95"], r["p05"], r["probability"])
        assert (r["verdict"] == "met") == r["met"]
    assert summary["landings_total"] == assessed.landings_total


def test_resume_flies_only_the_replays(run_dir, assessed, monkeypatch):
    flown = []
    real = subset._rare_path

    def counting(loaded, block):
        rare, args = real(loaded, block)

        class Counted:
            dimension, subset = rare.dimension, staticmethod(rare.subset)

            def __call__(self, design, case, z, **kw):
                flown.append(len(z))
                return rare(design, case, z, **kw)

        return Counted(), args

    monkeypatch.setattr(subset, "_rare_path", counting)
    again = _assess(run_dir, normal=False)
    assert sum(flown) == sum(len(r["lowest"]) for r in again.rows)
    assert [r["p95"] for r in again.rows] == [r["p95"] for r in assessed.rows]


def test_a_landing_found_at_a_level_regenerates_and_replays_bit_for_bit(run_dir, assessed):
    row = max(assessed.rows, key=lambda r: max(low["address"][0] for low in r["lowest"]))
    low = max(row["lowest"], key=lambda x: x["address"][0])
    assert low["address"][0] >= 1  # found by a chain, not by level 0
    loaded = load_run(run_dir / "run.yaml")
    rare, args = subset._rare_path(loaded, loaded.config.assessment)
    q = loaded.config.assessment.quantities[row["quantity"]]
    folder = run_dir / "assess" / "subset" / f"seed{assessed.seed}"
    record = landings.LandingRecord(folder / f"{row['quantity']}_n{row['n_per_level']}",
                                    folder / f"level0_n{row['n_per_level']}", q, {})
    z = rare.regenerate(record, rare.dimension(**args), seed=assessed.seed, address=tuple(low["address"]),
                        n_per_level=row["n_per_level"], p0=subset.SUBSET_P0)
    assert any(np.array_equal(z, s) for s in np.load(record.folder / "lowest.npy"))
    values, failed, _ = rare(dict(RunFolder(run_dir).step(-1).values), {}, z[None], **args)
    recorded, rec_failed = record.batch(low["batch"])
    assert bool(failed[0]) == bool(rec_failed[low["row"]])
    for name, v in values.items():
        assert np.array_equal(v[0], recorded[name][low["row"]], equal_nan=True), name


def test_written_files_and_the_panels_subset_marks(run_dir, assessed):
    files = write_subset(assessed, run_dir)
    assert (run_dir / "assess" / "subset.md") in files and (run_dir / "assess" / "exceedance.png") in files
    data = json.loads((run_dir / "assess" / "subset.json").read_text())
    assert data["summary"]["landings_total"] == assessed.landings_total
    fig = figure.exceedance_figure(assessed.normal)
    gids = {line.get_gid() for ax in fig.axes for line in ax.lines}
    assert {"subset", "subset_p95", "normal_model"} <= gids
    titles = [ax.get_title() for ax in fig.axes if ax.get_visible()]
    for r in assessed.rows:
        shown = r["verdict"] if r["met"] else r["verdict"].upper()
        assert any(f"subset simulation {shown}" in t for t in titles)


def test_limit_state_sides_and_failed_landings():
    from mops.runfile import AssessQuantityConfig

    upper = AssessQuantityConfig(sample="x", limit=900.0, unit="m")
    lower = AssessQuantityConfig(sample="x", limit=60.0, side="lower", unit="m")
    values, failed = {"x": np.array([850.0, 950.0, np.nan])}, np.array([False, False, True])
    np.testing.assert_array_equal(landings.limit_state_of(upper, values, failed), [50.0, -50.0, np.nan])
    np.testing.assert_array_equal(landings.limit_state_of(lower, values, failed, False), [790.0, 890.0, np.inf])


def test_the_landings_fly_the_held_tunables_beneath_the_design(monkeypatch, tmp_path):
    """A run that holds gains (flare.yaml holds the SCA's): the subset path flies them, the design's own
    values over them, as the engine passes them to the run's analyses."""
    from types import SimpleNamespace

    from mops.core.held import Held

    loaded = load_run(ROOT / "setups/flare.yaml")
    held = loaded.held_for(len(loaded.config.steps) - 1)
    assert held and "sca_K_phi" in held.values
    design = {n: t.start for n, t in loaded.config.tunables.items()}
    step = SimpleNamespace(index=len(loaded.config.steps) - 1, name="last", values=design, added_cases=None,
                           held=Held({**held.values, "fl_K_RW": -1.0}, held.sources))
    folder = SimpleNamespace(path=tmp_path, steps=[step], step=lambda i: step)
    monkeypatch.setattr(subset, "assessed", lambda run_dir: (folder, loaded, loaded.config.assessment))
    flown = []

    class Flown(Exception):
        pass

    def rare(design, case_params, u, **args):
        flown.append(dict(design))
        raise Flown

    rare.dimension = lambda **args: 3
    rare.subset = lambda limit_state, dimension, **kw: limit_state(np.zeros((2, dimension)))
    monkeypatch.setattr(subset, "_rare_path", lambda loaded, block: (rare, {}))
    with pytest.raises(Flown):
        assess_subset(tmp_path, target_cov=0.9, max_landings=900, landings=100, normal=False, stream=None)
    assert flown[0] == {**held.values, **design}   # every held gain, and the design's fl_K_RW over the held -1


def test_estimates_on_workers_give_the_numbers_they_give_in_turn(run_dir, tmp_path):
    """``jobs=2``: the quantities' estimates on two loky workers, level 0 flown once before them; every
    number as with one job (the budget is planned, not spent, so it cannot depend on the order)."""
    out = {}
    for jobs in (1, 2):
        folder = tmp_path / f"jobs{jobs}"
        shutil.copytree(run_dir, folder, ignore=shutil.ignore_patterns("assess"))
        with pytest.MonkeyPatch.context() as m:
            m.setattr(subset, "SUBSET_PROBE_N", 100)
            out[jobs] = assess_subset(folder, target_cov=0.9, max_landings=400, normal=False, stream=None,
                                      quantities=["xtd_high_m", "vztd_ms"], jobs=jobs)
    assert out[1].landings_total == out[2].landings_total > 0
    for one, two in zip(out[1].rows, out[2].rows, strict=True):
        assert [one[k] for k in ("p", "cov", "p95", "landings", "levels")] == \
               [two[k] for k in ("p", "cov", "p95", "landings", "levels")]
        assert [low["address"] for low in one["lowest"]] == [low["address"] for low in two["lowest"]]
        assert all(low["reproduced"] for low in two["lowest"])


def test_no_more_estimates_at_once_than_the_memory_holds():
    """The largest estimates of a wave together within the memory available, at most ``jobs``, at least one;
    an estimate's memory grows with its chains (p0 N) and the landing's normals."""
    gb = 1e9
    assert memory.at_once([3 * gb, 2 * gb, 1 * gb], 2, 10 * gb) == 2
    assert memory.at_once([3 * gb, 2 * gb, 1 * gb], 3, 5.5 * gb) == 2
    assert memory.at_once([9 * gb, 1 * gb], 2, 8 * gb) == 1
    assert memory.at_once([1 * gb], 4, 10 * gb) == 1
    big, small = memory.estimate_bytes(44_500, 66_021), memory.estimate_bytes(4450, 66_021)
    assert 7.8 * gb <= big < 9 * gb  # 10.5 GB measured at N = 44 450 on 120 s landings, 2.7 of them before
    assert big - memory.ESTIMATE_PROCESS_BYTES == pytest.approx(10 * (small - memory.ESTIMATE_PROCESS_BYTES), rel=1e-3)


def test_a_wave_too_large_for_the_memory_runs_its_estimates_in_turn(run_dir, tmp_path, monkeypatch, capsys):
    """``jobs=2`` with memory for one estimate: the estimates run in this process, one after the other (said
    on the stream, with each level's progress), with the numbers of two workers."""
    import sys

    monkeypatch.setattr(subset, "SUBSET_PROBE_N", 100)
    monkeypatch.setattr(memory, "available_bytes", lambda: 1.5 * memory.ESTIMATE_PROCESS_BYTES)
    folder = tmp_path / "tight"
    shutil.copytree(run_dir, folder, ignore=shutil.ignore_patterns("assess"))
    tight = assess_subset(folder, target_cov=0.9, max_landings=400, normal=False, stream=sys.stderr,
                          quantities=["xtd_high_m", "vztd_ms"], jobs=2)
    err = capsys.readouterr().err
    assert "1 estimate(s) at once, not 2" in err and "loky workers" not in err
    assert "xtd_high_m: level 0 at " in err and " m: P = 0.1 beyond it, " in err  # each level's progress
    assert all(row["landings"] > 0 for row in tight.rows)


def test_an_estimate_the_memory_cannot_hold_is_refused_before_anything_is_flown(run_dir, tmp_path, monkeypatch):
    """In one process (``jobs=1``) as on workers: an estimate larger than the memory available stops the
    assessment with its quantity, N and size before it flies a landing (the OOM killer would stop it later)."""
    monkeypatch.setattr(subset, "SUBSET_PROBE_N", 100)
    monkeypatch.setattr(memory, "available_bytes", lambda: 0.5 * memory.ESTIMATE_PROCESS_BYTES)
    folder = tmp_path / "small"
    shutil.copytree(run_dir, folder, ignore=shutil.ignore_patterns("assess"))
    for jobs in (1, 2):
        with pytest.raises(subset.AssessError, match=r"do not fit in the memory available on this machine "
                                                     r"\(0\.5 GB\): xtd_high_m at N = 100 about 1\.0 GB"):
            assess_subset(folder, target_cov=0.9, max_landings=400, normal=False, stream=None,
                          quantities=["xtd_high_m", "vztd_ms"], jobs=jobs)
    assert not list((folder / "assess").rglob("*.np[yz]"))


def test_the_smallest_dask_worker_limit_bounds_an_estimate():
    """The Dask workers' memory: the smallest limit of those that have one (an estimate may go to any)."""
    def client(*limits):
        workers = {f"w{k}": {"memory_limit": lim} for k, lim in enumerate(limits)}
        return SimpleNamespace(scheduler_info=lambda: {"workers": workers})

    assert memory.dask_worker_bytes(client(8e9, 0, 4e9)) == 4e9
    assert memory.dask_worker_bytes(client(0, None)) is None
    assert memory.dask_worker_bytes(client()) is None


def test_a_quantity_past_the_cap_says_why_it_is_not_estimated_further():
    """The bank angle of the committed design measured to 454 279 landings (CoV 0.44 at N = 62 230: CoV^2 N /
    levels about 1500): sized at the cap of 400, its next N is below the flown one, and the plan says so."""
    bank = SimpleNamespace(probability=1.6e-8, cov=0.44, n_per_level=62_230, bounded=False)
    wave, out = budget._next_wave({"phitd_rad": bank}, 0.3, 10_000_000)
    assert wave == []
    (said,) = out
    levels = budget._levels(1.6e-8, budget.SUBSET_P0, 62_230)
    assert f"CoV^2 N / levels {0.44**2 * 62_230 / levels:.0f} passes the cap of 400" in said
    assert said.startswith("phitd_rad: no further estimate (N = ")


def test_a_shared_level_0_is_flown_once_for_every_quantity(run_dir, tmp_path):
    """``first_landings``: one crude level 0 of 400 landings for every estimate (records in
    ``level0_f400_b100``), each estimate's chains seeded from its lowest p0 N (P(level 1) = 10 / 400 at
    N = 100), counted once in ``landings_total``; the lowest landings replay."""
    folder = tmp_path / "run"
    shutil.copytree(run_dir, folder, ignore=shutil.ignore_patterns("assess"))
    with pytest.MonkeyPatch.context() as m:
        m.setattr(subset, "SUBSET_PROBE_N", 100)
        out = assess_subset(folder, target_cov=0.9, max_landings=1000, normal=False, stream=None,
                            quantities=["xtd_high_m", "vztd_ms"], first_landings=400)
        with pytest.raises(subset.AssessError, match="multiple of 100"):
            assess_subset(folder, max_landings=1000, normal=False, stream=None, first_landings=450)
    shared = folder / "assess" / "subset" / "seed2" / "level0_f400_b100"
    assert len(list(shared.glob("0_*.npz"))) == 4
    for row in out.rows:
        assert row["levels"][0]["p_conditional"] == 10 / 400 and row["levels"][0]["landings"] == 400
        assert all(low["reproduced"] for low in row["lowest"])
    assert out.landings_total == 400 + sum(r["landings"] - 400 for r in out.rows) <= 1000
    assert out.summary["first_landings"] == 400


def test_a_shared_level_0_sizes_the_second_estimates_by_the_levels_left_to_the_chains():
    """With a level 0 of 20 000 shared, an estimate at N = 3000 starts at p0 N / 20 000 = 0.015: P = 2e-5 takes
    three levels of chains (0.015 -> 2e-5 is 2.9 decades) where its own level 0 leaves four; its cost leaves level
    0 out, and the N the target asks for is the smallest that meets it."""
    assert budget._levels(2e-5, 0.1, 3000, 20_000) == 4 and budget._levels(2e-5, 0.1) == 5
    assert budget._subset_cost(2e-5, 3000, first=20_000) == int(3000 * max(1.2 * 3 * 0.9, 4 * 0.9))
    n = subset_n_per_level(2e-5, 0.3, cov2_n_per_level=60.0, first=20_000)
    assert 60.0 * budget._levels(2e-5, 0.1, n, 20_000) / n <= 0.09
    assert 60.0 * budget._levels(2e-5, 0.1, n - 10, 20_000) / (n - 10) > 0.09
    left = 20_000
    n_afford = budget._affordable_n(2e-5, left, first=20_000)
    assert budget._subset_cost(2e-5, n_afford, first=20_000) <= left < budget._subset_cost(2e-5, n_afford + 10, first=20_000)
    # never more seeds than a small shared level 0 holds (p0 N <= its landings)
    assert budget.subset_n_per_level(1e-6, 0.3, cov2_n_per_level=200.0, first=500) == 5000
    assert budget._affordable_n(1e-6, 60_000, first=500) == 5000
