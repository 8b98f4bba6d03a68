"""The worst-case loop on the lateral SCA (setups/sca_lateral_worst.yaml, docs/worst-case.md).

The run file includes the set-up of setups/sca_lateral.yaml. The loop test runs one round of :func:`mops.commands.worst.worst_case_loop` on the SCA over
the corners of two tolerances at the controller-1 start design (its "tuning" evaluates the design, so the
test stays short) and checks the case it adds against the corners evaluated one by one.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from mops.runfile import load_run
from mops.engine.evaluation import Evaluator
from mops.engine.problem import build_step
from mops.record.reader import evaluate_design
from mops.commands.worst import uncertain_box, violation, worst_case_loop

ROOT = Path(__file__).resolve().parents[1]
PAIR = ("tol_Cl_p", "tol_Cn_p")  # the two most influential lateral tolerances of the hand study


@pytest.fixture(scope="module")
def sca_worst():
    return load_run(ROOT / "setups" / "sca_lateral_worst.yaml")


def test_one_round_adds_the_worst_corner_of_two_tolerances(sca_worst):
    config = sca_worst.config
    assert set(config.steps[0].worst_case.parameters) <= set(uncertain_box(config))
    step = config.steps[0].model_copy(update={"worst_case": config.steps[0].worst_case.model_copy(
        update={"parameters": list(PAIR), "rounds": 1, "max_corners": 2})})
    run = dataclasses.replace(sca_worst, config=config.model_copy(update={"steps": [step]}))
    start = {n: t.start for n, t in config.tunables.items()}

    def evaluate_only(run_now, design):  # the step's "tuning": its evaluation at the design
        problem = build_step(run_now, 0, design)
        return Evaluator(problem).evaluate_many([dict(design)])[0], {}, problem

    _, _, problem, added, report = worst_case_loop(run, 0, start, evaluate_only)

    box = {n: uncertain_box(config)[n] for n in PAIR}
    one_by_one = {}
    for lo_hi in [(a, b) for a in box[PAIR[0]] for b in box[PAIR[1]]]:
        corner = {"mass": 120000.0, **dict(zip(PAIR, lo_hi, strict=True))}
        crit = evaluate_design(run, start, 0, ["c"], {"c": corner}).criteria
        one_by_one[lo_hi] = max(violation(c) for c in crit)
    nominal = max(violation(c) for c in evaluate_design(run, start, 0, ["nominal"]).criteria)
    worst_corner = max(one_by_one, key=one_by_one.get)
    (row,) = report["rounds"]
    assert one_by_one[worst_corner] > max(nominal, 0.0)  # a corner worse than the nominal, violating its demand
    assert row["added"] == "controller1_worst1"
    assert tuple(row["case"][n] for n in PAIR) == worst_corner
    assert row["violation_before"] == pytest.approx(one_by_one[worst_corner], rel=1e-9)
    assert added["controller1_worst1"] == {"mass": 120000.0, **row["case"]}
    assert report["check"]["evaluated"] == 4 + 2  # all 4 corners and 2 random points inside the box
