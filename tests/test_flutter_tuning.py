"""A short tuning run of the flutter set-up through the engine: from flutter to Gamma damping."""

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

import setups.flutter_figures as figures
from mops.commands.runner import run
from setups.flutter import GAINS, case_grid, gamma_worst

RUN_FILE = Path(__file__).resolve().parents[1] / "setups" / "flutter_damping.yaml"


def test_short_tuning_run_reaches_damping_and_draws(tmp_path):
    spec = yaml.safe_load(RUN_FILE.read_text())
    spec["steps"] = spec["steps"][:1]  # nominal mass, 10 airspeeds, SQP from zero gains
    # one start of the run file's four (they agree: tests/test_flutter_multistart.py, mops bench flutter)
    spec["steps"][0]["solver"]["options"]["starts"] = 1
    spec["report"] = {"figures": []}
    path = tmp_path / "short.yaml"
    path.write_text(yaml.safe_dump(spec))
    start = {g: spec["tunables"][g]["start"] for g in GAINS}
    assert not any(start.values())
    speeds = np.linspace(200.0, 330.0, 10)
    assert gamma_worst(start, case_grid(speeds))["DAMP"] < 0.0  # the bare wing flutters in range

    result = run(path, tmp_path / "run", report=False, progress=None)
    step = result["steps"][0]
    damp = [c["value"] for c in step["criteria"] if c["name"] == "DAMP"]
    assert len(damp) == 10 and min(damp) >= 0.10
    dense = gamma_worst(step["tunables"], case_grid(np.linspace(200.0, 330.0, 100)))
    assert dense["DAMP"] >= 0.10 and dense["SIGMA"] <= -1.13

    out = tmp_path / "report"
    out.mkdir()
    for draw in (figures.draw_root_locus, figures.draw_poles, figures.draw_step, figures.draw_gain_plane):
        for f in draw(tmp_path / "run", out):
            assert f.stat().st_size > (10_000 if f.suffix == ".png" else 200)

    # a re-run into the same folder (other gains, another damping bound) is read afresh, not cached;
    # the scalings are the drawn step's, its overrides applied, from the set-up holding DAMP/SIGMA/OMEGA
    first = figures._run(tmp_path / "run")
    key = [h.get_label() for h in figures._gain_plane_key(first)]  # the figure's legend
    assert "worst DAMP = 0.1" in key and "worst SIGMA = -1.13 rad/s" in key
    recorded = yaml.safe_load((tmp_path / "run" / "run.yaml").read_text())
    recorded["setups"]["flutter"]["criteria"]["DAMP"]["bad_low"] = 0.12
    recorded["setups"] = {"aux": {"tunables": ["k_h"], "criteria": {  # listed first, no Gamma criteria
        "DAMP2": {**recorded["setups"]["flutter"]["criteria"]["DAMP"], "bad_low": 0.01}}},
        **recorded["setups"]}
    recorded["steps"][0]["setups"] = ["aux", "flutter"]
    recorded["steps"][0]["scalings"] = {"flutter.SIGMA": {"good_high": -1.6, "bad_high": -1.2}}
    (tmp_path / "run" / "run.yaml").write_text(yaml.safe_dump(recorded))
    result["steps"][-1]["tunables"] = {**step["tunables"], "k_h": 0.25}
    (tmp_path / "run" / "result.json").write_text(json.dumps(result))
    again = figures._run(tmp_path / "run")
    assert again.tunables["k_h"] == 0.25 and again.scalings["DAMP"].bad_low == 0.12
    assert again.scalings["SIGMA"].good_high == -1.6 and again.scalings["SIGMA"].bad_high == -1.2
    assert again.scalings["SIGMA"](-1.2) == pytest.approx(1.0, abs=1e-3)
    key = [h.get_label() for h in figures._gain_plane_key(again)]
    assert "worst DAMP = 0.12" in key and "worst SIGMA = -1.2 rad/s" in key
    assert figures._plane(again)[1]["best"]["k_h"] == 0.25  # the gridding holds the new gains
