"""The search for a design's worst lateral damping over the tolerance box (setups/sca_lateral.py:
worst_corners ranked by damping, refine_worst), on tiny boxes checked against brute force computed here
from the linear analysis and criteria.linear.min_damping directly."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest

from criteria.linear import min_damping
from models.rcam import aircraft
from mops.core.cases import Case
from mops.record.reader import result_tunables
from setups.sca_lateral import LATERAL_STATES, refine_worst, worst_corners

RESULT = Path(__file__).resolve().parents[1] / "setups" / "results" / "sca_lateral.result.json"
BASE = {"mass": 120000.0}
# CY_beta, the side force of sideslip, damps the Dutch roll; Cl_r and Cn_p, the cross-coupling
# derivatives, hardly touch it at this flight condition
DECOY = ("tol_Cl_r", "tol_Cn_p")


@pytest.fixture(scope="module")
def controller1() -> dict[str, float]:
    return result_tunables(RESULT, "controller1")


def damping(tunables: dict[str, float], params: dict[str, float]) -> float:
    """Lateral damping [-] at model parameters ``params``, without the module's helpers."""
    from setups.sca_lateral import linear  # noqa: PLC0415 - the analysis under study, not its helpers

    return float(min_damping(linear(tunables, Case("brute", params)), states=list(LATERAL_STATES)))


def test_corner_search_ranks_the_dutch_roll_term_first_and_finds_the_brute_force_minimum(controller1):
    tolerances = (DECOY[0], "tol_CY_beta", DECOY[1])
    found = worst_corners(controller1, n_influential=2, n_cases=1, base=BASE, criteria=("damp",),
                          tolerances=tolerances)
    assert found["chosen"][0] == "tol_CY_beta"
    assert found["n_corners"] == 4
    bounds = {n: (aircraft.PARAMETERS[n].lower, aircraft.PARAMETERS[n].upper) for n in found["chosen"]}
    brute = {vals: damping(controller1, {**BASE, **dict(zip(bounds, vals, strict=True))})
             for vals in itertools.product(*bounds.values())}
    worst = min(brute, key=brute.get)
    scaled, name, value, corner = found["worst"][0]
    assert name == "damp"
    assert value == pytest.approx(brute[worst], abs=1e-9)
    assert tuple(corner[n] for n in bounds) == worst
    assert brute[worst] < damping(controller1, BASE) - 0.05  # the grid finds a corner clearly worse than nominal


def test_refinement_reaches_the_minimum_of_a_fine_grid_in_one_dimension(controller1):
    q = aircraft.PARAMETERS["tol_Cl_p"]
    grid = np.linspace(q.lower, q.upper, 13)
    brute = min(damping(controller1, {**BASE, "tol_Cl_p": float(v)}) for v in grid)
    refined = refine_worst(controller1, {**BASE, "tol_Cl_p": 1.0}, ("damp",), tolerances=("tol_Cl_p",), budget=30)
    assert q.lower <= refined["params"]["tol_Cl_p"] <= q.upper
    assert refined["value"] == pytest.approx(damping(controller1, refined["params"]), abs=1e-9)
    assert refined["value"] <= brute + 1e-6
    assert refined["evaluations"] <= 30
