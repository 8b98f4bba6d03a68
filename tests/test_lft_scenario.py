"""The lateral SCA's closed loop as an LFT in the 14 normalised lateral tolerances (models.lft.scenario):
its poles at random points of the box are those of the level flight's own linearisation there, and its
lateral subsystem's least damping is the damp criterion's."""

import json
from pathlib import Path

import numpy as np
import pytest

from criteria.linear import min_damping
from criteria.mu import UncertainLoop, damping_of
from models.lft.arithmetic import constant, parameter
from models.lft.scenario import level_flight_loop
from models.rcam import aircraft
from mops.core.cases import Case
from setups.sca_lateral import LATERAL_STATES, LATERAL_TOLERANCES, linear

RESULT = Path(__file__).parents[1] / "setups" / "results" / "sca_lateral.result.json"


def test_reduction_keeps_a_badly_scaled_square():
    a = parameter(0, 294000.0, 30000.0) + constant(5.0)
    square = (a @ a).reduced()
    assert square.channels == (0, 0)
    assert square([0.3])[0, 0] == pytest.approx((294005.0 + 9000.0) ** 2, rel=1e-12)


def test_lateral_loop_lft_is_the_linearisation_over_the_box():
    tunables = json.loads(RESULT.read_text())["steps"][0]["tunables"]
    box = {n: (aircraft.PARAMETERS[n].lower, aircraft.PARAMETERS[n].upper) for n in LATERAL_TOLERANCES}
    lft = level_flight_loop(tunables, Case("nominal", {"mass": 120000.0}), box, corners_checked=2)
    assert lft.trim_shift < 1e-9  # the lateral tolerances do not move the wings-level trim
    # each coefficient tolerance on one channel, the inverse inertia on the ranks of its coefficient matrices
    assert dict(zip(lft.names, lft.sizes)) == {**{n: 1 for n in LATERAL_TOLERANCES}, "tol_Ixz": 2}
    loop = UncertainLoop.of(lft)
    lateral = loop.coupled_to(["v", "p", "r", "phi"])
    assert {"v", "p", "r", "phi", "psi", "dA", "dR", "int_p", "int_r"} <= set(lateral.states)
    assert not {"u", "w", "q", "theta", "h"} & set(lateral.states)
    rng = np.random.default_rng(7)
    for delta in rng.uniform(-1.0, 1.0, (2, len(box))):
        real = linear(tunables, Case("x", {"mass": 120000.0, **lft.parameters(delta)}))
        poles = np.sort_complex(np.linalg.eigvals(real.closed_loop().A))
        assert np.abs(poles - np.sort_complex(np.linalg.eigvals(loop.matrix(delta)))).max() < 1e-8 * np.abs(poles).max()
        assert damping_of(lateral.matrix(delta)) == pytest.approx(min_damping(real, states=list(LATERAL_STATES)),
                                                                   abs=1e-9)
