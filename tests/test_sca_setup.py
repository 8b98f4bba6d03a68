"""The lateral SCA set-up (thesis Table 5.1): run file, analyses, benchmark."""

from __future__ import annotations

import functools
import json

import numpy as np
import pytest

from criteria import time as tc
from mops import registry
from mops.core.cases import Case
from mops.cli import main
from mops.runfile import load_run
from setups import sca_lateral

TABLE_5_1 = ("gmada", "pmada", "gmadr", "pmadr", "gmasp", "pmasp", "gmasr", "pmasr", "damp", "phrt", "phos",
             "phst", "psdd", "phds", "dda", "psrt", "psos", "psst", "pher", "ddr", "phwe", "drpeak")
RUN_FILE = sca_lateral.Path(sca_lateral.__file__).with_name("sca_lateral.yaml")
RESULT = RUN_FILE.with_name("results") / "sca_lateral.result.json"


def test_run_file_has_the_thesis_study():
    run = load_run(RUN_FILE)
    cfg = run.config
    assert tuple(cfg.setups["sca"].criteria) == TABLE_5_1
    # the thesis's 14 (6 gains, 8 p*_u) and the bank command model's frequency
    assert len(cfg.tunables) == 15 and len(run.cases) == 4
    assert "sca_w_phi" in cfg.setups["sca"].tunables
    assert [s.name for s in cfg.steps] == ["controller1", "controller2", "controller3"]
    assert cfg.steps[0].cases == ["nominal"] and cfg.steps[0].setups == ["sca"]
    assert cfg.steps[1].setups == ["sca"] and cfg.steps[2].setups == ["sca", "sca_inverse"]
    damp = cfg.setups["sca"].criteria["damp"].scaling()
    assert damp(0.25) == pytest.approx(2.5, abs=1e-3)  # the thesis's scaled 2.5 at a damping of 0.25


def test_roll_simulation_turns_coordinated():
    r = sca_lateral.simulation({}, Case("nominal", {}), "roll")
    assert r.meta["command_phi"] == pytest.approx(np.radians(10.0))
    assert tc.max_error_after(r, "phi", after=15.0, target="phi_ref") < np.radians(0.5)
    assert tc.max_error_after(r, "psi_dot", after=15.0, target="psi_dot_ref") < np.radians(0.1)
    assert np.max(np.abs(r["beta"])) < np.radians(2.0)


def test_crosswind_simulation_sees_the_step():
    r = sca_lateral.simulation({}, Case("nominal", {}), "crosswind")
    assert abs(r["beta"][1]) > np.radians(4.0)  # 6 m/s across 71 m/s
    assert tc.peak_abs(r, "dR", before=5.0) > np.radians(1.0)


def test_benchmark_reports_the_issue_keys(capsys):
    # `mops bench sca` reaches setups.sca_lateral:bench through pyproject's entry point once the package is
    # reinstalled; here the same function is registered in-process and run through the command line
    if "sca" not in registry.names("benchmarks"):
        registry.register_benchmark("sca", sca_lateral.bench)
    assert main(["bench", "sca", "--json", "--repeat", "1"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 1
    out = json.loads(lines[0])
    assert {"eval_s", "grad_s", "linear_s", "sim_s"} <= set(out)
    assert all(out[k] > 0 for k in ("eval_s", "grad_s", "linear_s", "sim_s"))
    assert out["designs_per_gradient"] == 15 and out["cases"] == 4


def test_report_figures_from_a_run_folder(tmp_path, monkeypatch):
    from setups import sca_figures

    # the damping search on 2 tolerances' corners and 10 NOMAD evaluations (the report's 9 and 300 take
    # about 25 s; tests/test_sca_damping_search.py checks the search against brute force)
    monkeypatch.setattr(sca_figures, "worst_damping",
                        functools.partial(sca_lateral.worst_damping, n_influential=2, budget=10))

    # the committed record of a real run (setups/results/README.md), its last step only (fast)
    result = json.loads(RESULT.read_text())
    result["steps"] = result["steps"][-1:]
    run = tmp_path / "run"
    (run / "report").mkdir(parents=True)
    (run / "run.yaml").write_text(RUN_FILE.read_text())
    (run / "result.json").write_text(json.dumps(result))
    files = [*sca_figures.draw_parallel(run, run / "report"), *sca_figures.draw_simulations(run, run / "report"),
             *sca_figures.draw_loops(run, run / "report"), *sca_figures.draw_poles(run, run / "report"),
             *sca_figures.draw_fresh_damping(run, run / "report")]
    assert len(files) == 8 and all(f.stat().st_size > 0 for f in files)
    fresh, corner, refined, at_first = map(float, files[-1].read_text().splitlines()[-1].split("|")[2:6])
    assert 0.0 < fresh < 1.0
    assert refined <= corner and refined == at_first  # refined from the corner; one step: its own point
    # the parallel coordinates re-evaluate the step on every case: its own cases give the values of the
    # design's committed re-evaluation (the regress baseline; the run's record holds the values under the
    # criterion definitions of its day, e.g. dda before it became the rate over 0.1 s)
    names, cases, table = sca_figures.case_criteria(sca_figures.RunFolder(run))
    baseline = json.loads((RESULT.parents[1] / "regress" / "sca_lateral.baseline.json").read_text())
    assert baseline["designs"]["tuned"]["tunables"] == result["steps"][0]["tunables"]
    recorded = {(c["key"].split(".")[-1], c["case"]): c["scaled"] for c in baseline["designs"]["tuned"]["criteria"]}
    values = table[result["steps"][0]["name"]]
    assert cases == ["nominal", "worst1", "worst2", "worst3"] and len(names) == len(TABLE_5_1)
    assert all(values[i, j] == pytest.approx(recorded[(n.split(".")[-1], k)], rel=1e-6, abs=1e-9)
               for i, n in enumerate(names) for j, k in enumerate(cases))


def test_bank_command_model_is_outside_the_loop():
    # the command model (models/laws/sca.py item 2) shapes the reference only: the margins at every break
    # stay as without it, while the bank response's speed follows the model's frequency
    from criteria.linear import phase_margin_deg

    case = Case("nominal", {"mass": 120000.0})
    without, slow, fast = ({"sca_w_phi": w} for w in (0.0, 0.6, 1.2))
    for brk in ("dA_c", "dR_c", "p", "r"):
        assert phase_margin_deg(sca_lateral.linear(slow, case), break_at=brk) == pytest.approx(
            phase_margin_deg(sca_lateral.linear(without, case), break_at=brk), abs=1e-9)
    rise = {w: tc.rise_time(sca_lateral.simulation(t, case, "roll"), "phi") for w, t in ((0.6, slow), (1.2, fast))}
    assert rise[0.6] > 1.5 * rise[1.2]
