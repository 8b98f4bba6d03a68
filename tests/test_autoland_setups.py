"""The autoland set-ups: Monte Carlo reductions, FAILmc makes failed landings infeasible, runs end to end."""

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from criteria.landing import maximum
from models.scenarios.landing import AUTOLAND_MONTE_CARLO
from mops.core.analysis import declaration_of
from mops.core.cases import Case
from mops.runfile import load_run
from mops.engine.evaluation import Evaluator
from mops.engine.problem import build_step, tunable_objects
from mops.record.reader import result_tunables
from setups.autoland_landing import MC_QUANTITIES, WINDOW_NAMES, approach, monte_carlo, nominal, tailplane_activity

ROOT = Path(__file__).parents[1]
SHORT = {"duration": 30.0, "x_start": -1200.0}  # a 1.2 km final: touchdown after about 21 s


def small(name: str, tmp_path: Path, n: int = 8, evals: int = 4) -> Path:
    """``setups/<name>.yaml`` with n landings on the short final and ``evals`` evaluations per step (a step's
    own landing count becomes n / 2, its own 90 s duration the short final's 30 s)."""
    text = (ROOT / "setups" / f"{name}.yaml").read_text()
    for old, new in (("n: 400, seed: 1, duration: 80.0, x_start: -3500.0",
                      f"n: {n}, seed: 1, duration: 30.0, x_start: -1200.0"),
                     ("duration: 80.0, x_start: -3500.0", "duration: 30.0, x_start: -1200.0"),
                     ("duration: 90.0", "duration: 30.0")):
        text = text.replace(old, new)
    text = re.sub(r"args: \{n: \d+(?!\d|, seed)", f"args: {{n: {max(n // 2, 2)}", text)  # steps' own counts
    text = re.sub(r"max_evals: \d+", f"max_evals: {evals}", text)
    text = text.replace("{from: results/", f"{{from: {ROOT / 'setups' / 'results'}/")  # held results, from here
    path = tmp_path / (name + "-small.yaml")
    path.write_text(text)
    return path


def test_monte_carlo_returns_per_landing_scalars_reproducibly_and_batched_equals_single():
    designs = [{}, {"fl_H_flare": 15.0}]
    cases = [Case("nominal"), Case("nominal")]
    batch = monte_carlo(designs, cases, n=4, seed=2, **SHORT)
    single = monte_carlo([designs[1]], [cases[1]], n=4, seed=2, **SHORT)[0]
    assert set(batch[0].samples) == set(MC_QUANTITIES) and len(batch[0]) == 4
    for q in MC_QUANTITIES:
        np.testing.assert_array_equal(batch[1][q], single[q])  # bit for bit
        assert all(np.ndim(v) == 1 for v in batch[0].samples.values())  # scalars per landing, no histories
    assert not np.array_equal(batch[0]["x_td"], batch[1]["x_td"])
    # the window statistics are physical: deviations of metres, the pitch within a few degrees of its mean
    s = batch[0]
    assert np.all((s["maxGLDdev"] >= s["meanGLDdev"]) & (s["meanGLDdev"] > 0.0) & (s["maxGLDdev"] < 20.0))
    assert np.all(s["maxGLDdev50"] <= s["maxGLDdev"]) and np.all(s["maxTHEdev"] < 0.1)
    assert maximum(s, "maxGLDdev") == pytest.approx(np.max(s["maxGLDdev"]))
    assert {"maxGLDdev", "THcmd"} <= set(WINDOW_NAMES)


def test_nominal_landing_is_deterministic_with_its_flare_scalars():
    a, b = nominal([{}, {}], [Case("nominal"), Case("heavy", {"mass": 140_000.0})], **SHORT)
    assert a.meta["failed"] == 0.0 and 150.0 < a.meta["XTDnom"] < 600.0 and 0.0 < a.meta["VZTDnom"] < 3.05
    assert a.meta["XTDnom"] != b.meta["XTDnom"]
    again = nominal([{}], [Case("nominal")], **SHORT)[0]
    assert again.meta == a.meta
    assert {"THgrad", "dHgrad", "DEdot"} <= set(a.meta) and a.meta["DEdot"] > 0.0


def test_tailplane_activity_is_the_rate_while_the_actuator_follows_and_the_demand_beyond_its_rate_limit():
    tau, limit, dt, sub = 0.15, np.radians(15.0), 0.02, 400

    def fly(step: float) -> tuple[np.ndarray, np.ndarray]:
        """A rate-limited first-order actuator after a command step at 0, finely integrated, at the frames."""
        x, frames = 0.0, []
        for _ in range(20):
            frames.append(x)
            for _ in range(sub):
                x += dt / sub * np.clip((step - x) / tau, -limit, limit)
        return np.array(frames), np.full(20, step)

    small = 0.01  # rad: demand 0.067 rad/s, below the limit: the first frame's mean rate of the exponential lag
    assert tailplane_activity(*fly(small), dt, tau, limit) == pytest.approx(small * (1 - np.exp(-dt / tau)) / dt,
                                                                             rel=1e-3)
    # beyond the limit the surface moves at the limit for the whole first frame; the value is the demand
    big = [tailplane_activity(*fly(step), dt, tau, limit) for step in (0.1, 0.2)]
    assert big == pytest.approx([0.1 / tau, 0.2 / tau], rel=1e-6) and big[0] > limit


def test_the_flare_run_holds_the_committed_sca_gains_and_the_landing_flies_them(tmp_path):
    files = [ROOT / "setups/results/sca_lateral.result.json", ROOT / "setups/results/sca_longitudinal.result.json"]
    problem = build_step(load_run(small("flare", tmp_path)), 0, {})
    expected = {k: v for f in files for k, v in result_tunables(f).items()}
    assert dict(problem.held.values) == pytest.approx(expected) and expected["sca_K_theta"] != 1.0
    # the held gains reach the landing (the engine passes them beneath the point's); a design's own wins
    spec = problem.analyses["nom"]
    held, own = (nominal([spec.inputs(p, problem.held.values)], [Case("nominal")], **SHORT)[0]
                 for p in ({}, {"sca_K_theta": 1.0}))
    start = nominal([{}], [Case("nominal")], **SHORT)[0]
    assert held.meta["XTDnom"] != start.meta["XTDnom"] and own.meta["XTDnom"] != held.meta["XTDnom"]


def test_glide_path_offset_step_moves_the_aircraft_onto_the_offset_path():
    moved = approach([{}], [Case("nominal")], sim="gs_offset", duration=25.0)[0]
    assert moved.meta["command_gs_height"] == 10.0 and moved.meta["t_cmd"] == 5.0
    h = moved["gs_height"]
    assert abs(h[int(4.9 / 0.02)]) < 1.0 and 8.0 < h[-1] < 11.5  # on the beam before, near 10 m above after


def test_failed_landings_make_the_design_infeasible(tmp_path):
    run = load_run(small("flare", tmp_path))
    start = {name: t.start for name, t in tunable_objects(run).items()}
    problem = build_step(run, 1, start)
    evaluator = Evaluator(problem)
    # H_bias -8 m: the exponential flare aims to level off 8 m above the runway (radio antenna); of the 8
    # landings one floats beyond the 30 s simulated (no touchdown: failed), the others still touch down
    good, floating = evaluator.evaluate_many([start, {**start, "fl_H_bias": -8.0}])
    names = [c.name for c in problem.criteria]
    fail = names.index("FAILmc")
    assert good.values[fail] == 0.0 and good.maxcv == 0.0
    assert floating.values[fail] > 0.0 and floating.maxcv > 0.0  # infeasible


def _mops(*args):
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    return subprocess.run([sys.executable, "-m", "mops.cli", *args], env=env, capture_output=True, text=True,
                          cwd=ROOT, timeout=900)


@pytest.mark.slow
def test_flare_runs_end_to_end_with_its_criteria_names(tmp_path):
    out = tmp_path / "flare"
    # 80 landings (40 in step 1): enough for the passive GPD tail fits (10 valid samples, 3 excesses), whose
    # failure on every case at a step's start would stop the run (failure rule)
    done = _mops("run", str(small("flare", tmp_path, n=80)), "--out", str(out), "--json")
    assert done.returncode == 0, done.stderr
    result = json.loads((out / "result.json").read_text())
    names = {c["name"] for c in result["steps"][-1]["criteria"]}
    assert {"limXTDlow", "limXTDhigh", "limVZTD", "limHTP60", "FAILmc", "XTDnom", "THgrad"} <= names
    assert (out / "report" / "criteria.md").exists()


@pytest.mark.slow
@pytest.mark.parametrize("name", ["tecs", "glideslope"])
def test_tecs_and_glideslope_run_end_to_end(tmp_path, name):
    path = small(name, tmp_path, evals=3)
    text = path.read_text().replace("duration: 35.0", "duration: 12.0").replace("max_evals: 60,", "max_evals: 3,")
    path.write_text(text)
    out = tmp_path / name
    done = _mops("run", str(path), "--out", str(out), "--json")
    assert done.returncode == 0, done.stderr
    result = json.loads((out / "result.json").read_text())
    crit = {c["name"]: c for c in result["steps"][-1]["criteria"]}
    expected = {"tecs": {"GArt", "GAos", "GAst", "VArt", "VAos", "VAst", "GAVA", "VAGA", "dTHR", "THRturb", "THCturb",
                         "gmSV", "pmSV", "gmAD", "pmAD", "DAMP"},
                "glideslope": {"GSrt", "GSos", "GSst", "maxGLDdev", "maxGLDdev50", "meanGLDdev", "maxTHEdev", "maxVCdev",
                               "THcmd", "FAILmc"}}
    assert set(crit) == expected[name]
    assert all(np.isfinite(c["value"]) for c in crit.values())


def test_landing_views_draw_the_nominal_landing_and_the_touchdowns():
    import setups.landing_views as views
    from mops.commands import explore

    nom = nominal([{}], [Case("nominal")], **SHORT)[0]
    mc = monte_carlo([{}], [Case("nominal")], n=4, seed=2, **SHORT)[0]
    assert explore.view_for(nom, "setups.autoland_landing:nominal") is views.nominal_landing_view
    assert explore.view_for(mc, "setups.autoland_landing:monte_carlo") is views.touchdown_view
    for fig in (views.nominal_landing_view(nom), views.touchdown_view(mc)):
        for ax in fig.axes:
            assert ax.get_xlabel() and ax.get_ylabel() and ax.get_legend() is not None
    labels = [t.get_text() for ax in views.touchdown_view(mc).axes for t in ax.get_legend().get_texts()]
    assert "beyond 900 m" in labels and "below 60 m" in labels and "beyond 3.05 m/s" in labels


def small_autoland(tmp_path: Path, n: int = 8) -> Path:
    """``setups/autoland.yaml`` with its five included run files beside it, on the short final with ``n``
    landings (the flare's passive GPD tail fits left out: they need about 80) and one or two
    evaluations per step (pattern search one design at a time)."""
    for name in ("sca_lateral", "sca_longitudinal", "tecs", "glideslope", "flare"):
        small(name, tmp_path, n=n).rename(tmp_path / f"{name}.yaml")
    tecs, flare = tmp_path / "tecs.yaml", tmp_path / "flare.yaml"
    tecs.write_text(tecs.read_text().replace("duration: 35.0", "duration: 12.0"))
    flare.write_text(re.sub(r"\n      gpd\w+:.*\n {12,}.*", "", flare.read_text()))  # two-line entries
    text = (ROOT / "setups" / "autoland.yaml").read_text().replace("duration: 90.0", "duration: 30.0")
    text = re.sub(r"args: \{n: \d+", f"args: {{n: {n}", text)
    text = re.sub(r"method: sqp, max_evals: \d+", "method: sqp, max_evals: 1", text)
    text = re.sub(r"method: pattern, max_evals: \d+(, options: \{[^}]*\})?",
                  "method: pattern, max_evals: 2, options: {block_size: 1}", text)
    path = tmp_path / "autoland.yaml"
    path.write_text(text)
    return path


@pytest.mark.slow
def test_autoland_runs_end_to_end_with_machine_and_timings(tmp_path):
    out = tmp_path / "autoland"
    done = _mops("run", str(small_autoland(tmp_path)), "--out", str(out), "--json", "--no-live-report")
    assert done.returncode in (0, 1), done.stderr  # 1: a step infeasible after so few evaluations ("not met")
    result = json.loads((out / "result.json").read_text())
    assert "gpdVZTD" not in (tmp_path / "flare.yaml").read_text()
    assert set(result["machine"]) == {"cores", "load_avg_start", "load_avg_end"} and result["machine"]["cores"] >= 1
    steps = result["steps"]
    assert [s["name"] for s in steps] == [s.name for s in load_run(ROOT / "setups" / "autoland.yaml").config.steps]
    for s in steps:
        t = s["timings"]
        assert t["nfev"] >= 1 and t["wall_s"] > 0.0
        ran = {a for a, v in t["analyses"].items() if v["pairs"]}
        # recorded to the millisecond: a cheap analysis (a linearisation of a compiled model) can read 0.0
        assert all(t["analyses"][a]["seconds"] >= 0.0 for a in ran) and sum(t["analyses"][a]["seconds"] for a in ran) > 0
    # the include: every set-up's criteria are in the last step, and one tunable moves both the SCA's
    # level flight and the landings (the SCA's gains are the landing model's inner-loop parameters)
    last = {f"{c['setup']}.{c['name']}" for c in steps[-1]["criteria"]}
    assert {"sca.damp", "pitch.THrt", "tecs.GArt", "glideslope.maxGLDdev", "flare.limVZTD", "flare.XTDnom"} <= last
    assert set(steps[-1]["free"]) == set(result["steps"][-1]["tunables"])  # every tunable free
    assert {"mc", "nom", "lin", "gamma"} <= {a for a, v in steps[-1]["timings"]["analyses"].items() if v["pairs"]}
    assert (out / "report" / "autoland_parallel.png").exists() and (out / "report" / "autoland_parallel.html").exists()
    assert "| sca_tecs_gs | pattern |" in (out / "report" / "criteria.md").read_text()


@pytest.mark.parametrize("name", ["autoland", "flare", "glideslope"])
def test_the_monte_carlo_landings_fly_on_cases_that_pin_no_drawn_parameter(name):
    """A case's parameter overrides that parameter in every Monte Carlo landing (a mass there flew all
    400 landings at one mass): the cases of every criterion on Monte Carlo landings leave the 16 drawn
    parameters to the draw (the autoland's loading corners serve its SCA steps only)."""
    run = load_run(ROOT / "setups" / f"{name}.yaml")
    start = {n: t.start for n, t in tunable_objects(run).items()}
    flown = set()
    for index in range(len(run.config.steps)):
        flown |= {c.case for c in build_step(run, index, start).criteria if c.analysis == "mc"}
    assert flown and all(not set(run.cases[n].params) & set(AUTOLAND_MONTE_CARLO) for n in flown), flown


def test_the_sca_gains_move_the_landing_and_the_level_flight():
    from setups.sca_lateral import simulation

    case = Case("nominal", {"mass": 120000.0})
    soft = {"sca_K_phi": 0.6, "sca_K_theta": 0.7}
    a, b = nominal([{}, soft], [case, case], **SHORT)
    assert a.meta["XTDnom"] != b.meta["XTDnom"]
    roll = [simulation(t, case, "roll").signals["phi"] for t in ({}, soft)]
    pitch = [simulation(t, case, "pitch").signals["theta"] for t in ({}, soft)]
    assert not np.array_equal(*roll) and not np.array_equal(*pitch)
    # the other functions' tunables of a whole-autoland run do not reach the level flight (its declared tunables)
    assert not {"tecs_K_TP", "fl_tau_h"} & {t.name for t in declaration_of(simulation).tunables}
