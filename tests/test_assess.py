"""``mops assess``: the certification assessment of a run's final design (mops/commands/assess/, docs/assess.md).

Engine tests on a toy Monte Carlo analysis defined here (normal draws per (seed, index), failures on
request), and the flare set-up's landings: indices and ``first`` reproduce the full batch bit for bit,
and the command's JSON line carries the quantity names of setups/flare.yaml.
"""

from __future__ import annotations

import contextlib
import io
import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy import stats

from criteria.types import SampleSet
from mops.commands.assess.figure import exceedance_figure
from mops.commands.assess.files import write
from mops.commands.assess.folder import AssessError
from mops.commands.assess.normal import assess
from mops.core.analysis import analysis
from mops.cli import main
from mops.runfile import ConfigError, load_run

REPO = Path(__file__).resolve().parents[1]
LIMIT_HIGH, LIMIT_LOW = 6.0, -6.0  # toy limits, in units of the toy's sd 1


@analysis(batched=True)
def toy_landings(points, cases, *, n=400, seed=1, first=0, indices=None, log=(), fail=()):
    """Toy analysis: value v of landing i = m + s N(0, 1) drawn from (seed, i); landings in ``fail`` fail."""
    idx = np.arange(first, first + n) if indices is None else np.asarray(indices, dtype=int)
    z = np.array([np.random.default_rng([seed, int(i)]).standard_normal() for i in idx])
    out = []
    for p in points:
        failed = np.isin(idx, list(fail))
        out.append(SampleSet({"v": np.where(failed, np.nan, p["m"] + p["s"] * z)}, failed))
    return out


def _toy_run(seed: int = 5, fail: list[int] | None = None) -> str:
    args = f"\n  args: {{fail: {fail}}}" if fail else ""
    return f"""\
run: toy_assess
modules: [setups.views]
tunables:
  m: {{start: 0.0, lower: -5.0, upper: 5.0, unit: "-"}}
  s: {{start: 1.0, lower: 0.1, upper: 5.0, unit: "-"}}
analyses:
  mc: {{function: "test_assess:toy_landings", batched: true, args: {{n: 30, seed: 1}}}}
setups:
  toy:
    tunables: [m, s]
    criteria:
      meanV: {{analysis: mc, function: "criteria.montecarlo:mean", args: {{name: v}}, unit: "-"}}
steps:
  - {{name: tune, setups: [toy], analyses: {{mc: {{args: {{seed: 3}}}}}}}}
assessment:
  analysis: mc
  seed: {seed}
  landings: 200{args}
  statistics: {{limit: "criteria.montecarlo:limit_value", tail: "criteria.montecarlo:tail_limit_gpd",
               tail_interval: "criteria.montecarlo:tail_limit_gpd_interval",
               exceedance: "criteria.montecarlo:exceedance_probability", stdev: "criteria.montecarlo:stdev",
               failed: "criteria.montecarlo:failed_fraction", curve: "criteria.montecarlo:exceedance_curve",
               args: {{tail_interval: {{n_boot: 6}}}}}}
  quantities:
    v_high: {{sample: v, limit: {LIMIT_HIGH}, unit: "-"}}
    v_low:  {{sample: v, limit: {LIMIT_LOW}, side: lower, unit: "-"}}
  probabilities:
    v_gt_1: {{sample: v, value: 1.0, unit: "-"}}
  closest: 3
"""


def _folder(path: Path, text: str, design: dict[str, float]) -> Path:
    path.mkdir(parents=True)
    (path / "run.yaml").write_text(text)
    step = {"name": "tune", "solver": "sqp", "tunables": design, "criteria": [], "feasible": True}
    (path / "result.json").write_text(json.dumps({"run": "toy_assess", "steps": [step]}))
    return path


@pytest.fixture(scope="module")
def toy(tmp_path_factory):
    folder = _folder(tmp_path_factory.mktemp("assess") / "run", _toy_run(), {"m": 0.5, "s": 1.0})
    a = assess(folder, stream=None)
    return folder, a, write(a, folder)


def test_the_normal_limits_decide_and_are_mean_plus_k_sd_of_the_drawn_landings(toy):
    _, a, _ = toy
    v = np.asarray(a.result["v"])
    z = np.array([np.random.default_rng([5, i]).standard_normal() for i in range(200)])
    np.testing.assert_array_equal(v, 0.5 + z)  # the block's seed 5, landings 0 .. 199, at the step's design
    k = stats.norm.isf(1e-6)
    assert a.summary["lim_v_high"] == pytest.approx(v.mean() + k * v.std(ddof=1), rel=1e-12)
    assert a.summary["lim_v_low"] == pytest.approx(v.mean() - k * v.std(ddof=1), rel=1e-12)
    assert a.summary["p_v_gt_1"] == pytest.approx(stats.norm.sf((1.0 - v.mean()) / v.std(ddof=1)), rel=1e-9)
    met = {r["quantity"]: r["met"] for r in a.rows}
    assert met == {"v_high": a.summary["lim_v_high"] <= LIMIT_HIGH, "v_low": a.summary["lim_v_low"] >= LIMIT_LOW}
    assert a.summary["pass"] == all(met.values()) and a.summary["failed"] == 0
    beyond = {r["quantity"]: r["beyond"] for r in a.rows}
    assert beyond == {"v_high": int(np.sum(v > LIMIT_HIGH)), "v_low": int(np.sum(v < LIMIT_LOW))}
    assert set(a.summary) == {"landings", "seed", "failed", "lim_v_high", "lim_v_low", "p_v_gt_1", "pass"}
    gpd = {r["quantity"]: (r["gpd"], r["gpd_interval"]) for r in a.rows}
    assert all(g is not None and iv is not None and iv[0] <= iv[1] for g, iv in gpd.values())


def test_the_closest_landings_are_the_smallest_margins_and_re_simulate_alike(toy):
    _, a, _ = toy
    v = np.asarray(a.result["v"])
    sd = v.std(ddof=1)
    for name, margin in (("v_high", (LIMIT_HIGH - v) / sd), ("v_low", (v - LIMIT_LOW) / sd)):
        picked = a.closest[name]
        assert [p["index"] for p in picked] == list(np.argsort(margin, kind="stable")[:3])
        assert [p["margin_sd"] for p in picked] == pytest.approx(np.sort(margin)[:3], rel=1e-12)
        assert all(p["seed"] == 5 and p["reproduced"] for p in picked)
        np.testing.assert_array_equal(a.histories[name]["v"], v[[p["index"] for p in picked]])


def test_the_exceedance_figure_draws_the_limits_and_the_probability_line(toy):
    _, a, files = toy
    fig = exceedance_figure(a)
    by_title = {ax.get_title().split(":")[0]: ax for ax in fig.axes if ax.get_visible()}
    for row in a.rows:
        ax = by_title[row["quantity"]]
        lines = {ln.get_gid(): ln for ln in ax.get_lines()}
        assert list(lines["limit"].get_xdata()) == [row["limit"]] * 2
        assert list(lines["probability"].get_ydata()) == [1e-6] * 2
        assert list(lines["normal_limit"].get_xdata()) == [row["normal"]] * 2
        assert ax.get_yscale() == "log"
        x_emp, p_emp = lines["empirical"].get_data()
        assert len(x_emp) == 200 and np.all((p_emp > 0) & (p_emp < 1))
        # P(X > x) falls for an upper limit, P(X < x) rises for a lower one
        rising = np.diff(p_emp[np.argsort(x_emp)])
        assert np.all(rising <= 0) if row["side"] == "upper" else np.all(rising >= 0)
        forbidden = [p for p in ax.patches if p.get_gid() == "forbidden"][0].get_x()
        assert forbidden == pytest.approx(row["limit"]) if row["side"] == "upper" else forbidden < row["limit"]
    names = {f.name for f in files}
    assert {"limits.md", "limits.json", "failed.json", "closest.md", "exceedance.png", "touchdowns.png",
            "closest_v_high.png", "closest_v_low.png"} <= names
    written = json.loads((files[0].parent / "limits.json").read_text())
    assert written["summary"] == a.summary


def test_the_tuning_seed_is_refused_unless_allowed(tmp_path, capsys):
    folder = _folder(tmp_path / "run", _toy_run(), {"m": 0.0, "s": 1.0})
    with pytest.raises(AssessError, match=r"seed 3 is a seed the run tuned 'mc' with \(\[3\]\)"):
        assess(folder, seed=3, stream=None)
    assert main(["assess", str(folder), "--seed", "3", "--json"]) == 2
    assert "--allow-tuning-seed" in capsys.readouterr().err
    allowed = assess(folder, seed=3, landings=30, allow_tuning_seed=True, histories=False, stream=None)
    assert allowed.seed == 3 and allowed.landings == 30
    bad = tmp_path / "bad.yaml"
    bad.write_text(_toy_run(seed=3))
    with pytest.raises(ConfigError, match=r"bad.yaml:\d+: assessment.seed: seed 3 is one the run tunes 'mc' with"):
        load_run(bad)


def test_the_command_prints_one_json_line_and_exits_by_the_verdict(tmp_path):
    text = _toy_run().replace("closest: 3", "closest: 0")  # no re-simulated landings: fewer figures to draw
    folder = _folder(tmp_path / "run", text, {"m": 0.0, "s": 1.0})
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = main(["assess", str(folder), "--landings", "40", "--json"])
    line = json.loads(out.getvalue())
    assert set(line) == {"landings", "seed", "failed", "lim_v_high", "lim_v_low", "p_v_gt_1", "pass"}
    assert (line["landings"], line["seed"], line["failed"], line["pass"], code) == (40, 5, 0, True, 0)



def test_a_failed_landing_fails_the_assessment(tmp_path):
    text = _toy_run(fail=[3, 150]).replace("closest: 3", "closest: 0")
    folder = _folder(tmp_path / "run", text, {"m": 0.0, "s": 0.5})
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = main(["assess", str(folder), "--json"])
    line = json.loads(out.getvalue())
    assert (line["failed"], line["pass"], code) == (2, False, 1)
    failed = json.loads((folder / "assess/failed.json").read_text())
    assert failed == [{"seed": 5, "index": 3}, {"seed": 5, "index": 150}]
    rows = json.loads((folder / "assess/limits.json").read_text())["quantities"]
    assert all(r["met"] for r in rows)  # every limit met: the failed landings alone fail it


def test_a_bad_assessment_block_is_named_with_file_line_and_key(tmp_path):
    bad = tmp_path / "bad.yaml"
    text = _toy_run().replace("  analysis: mc\n", "  analysis: landings\n")
    bad.write_text(text)
    line = text.splitlines().index("  analysis: landings") + 1
    with pytest.raises(ConfigError, match=rf"bad.yaml:{line}: assessment.analysis: unknown analysis 'landings'"):
        load_run(bad)
    bad.write_text(_toy_run().replace('limit: "criteria.montecarlo:limit_value"', 'limit: "criteria.montecarlo:nope"'))
    with pytest.raises(ConfigError, match=r"assessment.statistics.limit: module 'criteria.montecarlo' has no function"):
        load_run(bad)
    bad.write_text(_toy_run().replace("v_high: {sample: v,", "v_high: {sample: v, side: up,"))
    with pytest.raises(ConfigError, match=r"assessment.quantities.v_high.side"):
        load_run(bad)


# ----------------------------------------------------------------------------------------------
# the flare set-up's landings


@pytest.fixture(scope="module")
def flare_design():
    result = json.loads((REPO / "setups/regress/flare.result.json").read_text())
    return result["steps"][-1]["tunables"]


def test_indices_and_first_fly_the_same_landings_as_the_full_batch(flare_design):
    from mops.core.cases import Case
    from setups.autoland_landing import monte_carlo

    nominal = Case("nominal", {})
    full = monte_carlo([flare_design], [nominal], n=12, seed=4)[0]
    picked = monte_carlo([flare_design], [nominal], seed=4, indices=[9, 2, 3], log=["x", "theta"])[0]
    tail = monte_carlo([flare_design], [nominal], n=5, first=7, seed=4)[0]
    assert not full.failed.any()
    for q, values in full.samples.items():
        np.testing.assert_array_equal(picked[q], values[[9, 2, 3]], err_msg=q)
        np.testing.assert_array_equal(tail[q], values[7:], err_msg=q)
    assert list(picked.indices) == [9, 2, 3] and picked.histories["x"].shape == (3, picked.t.size)
    # the logged track ends where the landing touched down: x passes x_td
    assert np.all(picked.histories["x"].max(axis=1) > picked["x_td"])
    import setups.landing_views  # noqa: F401 - registers the views
    from mops.commands.explore import view_for

    fig = view_for(picked)(picked)  # the view registered for the re-simulated landings (setups/landing_views.py)
    pitch = [ax for ax in fig.axes if ax.get_ylabel().startswith("pitch")][0]
    assert [ln.get_label() for ln in pitch.get_lines()] == ["(4, 9)", "(4, 2)", "(4, 3)"]
    np.testing.assert_array_equal(pitch.get_lines()[1].get_ydata(), picked.histories["theta"][1])


def test_the_flare_assessment_names_its_keys_after_the_quantities_of_setups_flare_yaml(tmp_path, flare_design):
    block = yaml.safe_load((REPO / "setups/flare.yaml").read_text())["assessment"]
    folder = tmp_path / "flare"
    folder.mkdir()
    text = (REPO / "setups/flare.yaml").read_text().replace("{n_boot: 50}", "{n_boot: 2}")
    (folder / "run.yaml").write_text(text.replace("{from: results/", f"{{from: {REPO / 'setups/results'}/"))
    shutil.copy(REPO / "setups/regress/flare.result.json", folder / "result.json")
    a = assess(folder, landings=30, histories=False, stream=None)
    line = a.summary
    assert set(line) == {"landings", "seed", "failed", "pass", *(f"lim_{q}" for q in block["quantities"]),
                         *(f"p_{p}" for p in block["probabilities"])}
    assert {"lim_xtd_low_m", "lim_xtd_high_m", "lim_vztd_ms", "lim_htp60_m", "p_vztd_gt_2"} <= set(line)
    assert line["landings"] == 30 and line["seed"] == block["seed"] != 1 and a.design == flare_design
    assert line["lim_xtd_low_m"] < line["lim_xtd_high_m"] and 0.0 < line["p_vztd_gt_2"] < 1.0
    y = np.abs(np.asarray(a.result["y_td"])) + 4.8  # the outer main gear: half track 4.8 m (HALF_TRACK)
    np.testing.assert_array_equal(a.result["y_gear_td"], y)


MAIN_INCLUDING = """\
run: toy_including
include: [{includes}]
steps:
  - {{name: tune, setups: [toy], analyses: {{ANALYSIS: {{args: {{seed: 3}}}}}}}}
"""


def _including(tmp_path: Path, includes: str, analysis: str = "mc", own: str = "") -> Path:
    (tmp_path / "toy.yaml").write_text(_toy_run())
    (tmp_path / "other.yaml").write_text(_toy_run(seed=6))
    main_file = tmp_path / "main.yaml"
    main_file.write_text(MAIN_INCLUDING.format(includes=includes).replace("ANALYSIS", analysis) + own)
    return main_file


def test_an_included_assessment_block_is_taken_with_its_analysis_renamed(tmp_path):
    cfg = load_run(_including(tmp_path, "{file: toy.yaml, rename: {mc: landings}}", "landings")).config
    assert cfg.assessment.analysis == "landings" and cfg.assessment.seed == 5
    assert set(cfg.assessment.quantities) == {"v_high", "v_low"}
    # the including file's own block wins over the included one
    own = "assessment:\n" + _toy_run(seed=7).split("assessment:\n", 1)[1]
    assert load_run(_including(tmp_path, "toy.yaml", own=own)).config.assessment.seed == 7
    # the same block included twice is one
    assert load_run(_including(tmp_path, "toy.yaml, toy.yaml")).config.assessment.seed == 5


def test_two_different_included_assessment_blocks_are_refused_at_the_second_include(tmp_path):
    with pytest.raises(ConfigError) as err:
        load_run(_including(tmp_path, "toy.yaml, other.yaml"))
    assert "main.yaml:2: include[1]: other.yaml declares another assessment: block than toy.yaml" in str(err.value)


def test_an_error_in_an_included_assessment_names_the_included_file_and_line(tmp_path):
    main_file = _including(tmp_path, "toy.yaml")
    text = (tmp_path / "toy.yaml").read_text().replace('stdev: "criteria.montecarlo:stdev"',
                                                        'stdev: "criteria.montecarlo:no_such_statistic"')
    (tmp_path / "toy.yaml").write_text(text)
    with pytest.raises(ConfigError) as err:
        load_run(main_file)
    line = next(i + 1 for i, row in enumerate(text.splitlines()) if "no_such_statistic" in row)
    assert f"toy.yaml:{line}: assessment.statistics.stdev" in str(err.value)


def test_quantities_of_a_subset_assessment_must_be_the_blocks(tmp_path, capsys):
    folder = _folder(tmp_path / "run", _toy_run(), {"m": 0.0, "s": 1.0})
    assert main(["assess", str(folder), "--method", "subset", "--quantities", "nope"]) == 2
    assert "no quantities ['nope'] in the assessment block" in capsys.readouterr().err
    with pytest.raises(SystemExit) as stop:
        main(["assess", str(folder), "--quantities", "nope"])
    assert stop.value.code == 2 and "--quantities apply to --method subset" in capsys.readouterr().err


def test_workers_are_refused_for_the_normal_model_and_a_scheduler_without_dask(tmp_path, capsys):
    folder = _folder(tmp_path / "run", _toy_run(), {"m": 0.0, "s": 1.0})
    for extra in (["--jobs", "2"], ["--backend", "dask"], ["--method", "subset", "--scheduler", "tcp://x:8786"]):
        with pytest.raises(SystemExit) as stop:
            main(["assess", str(folder), *extra])
        assert stop.value.code == 2
    err = capsys.readouterr().err
    assert "apply to --method subset" in err and "--scheduler needs --backend dask" in err
