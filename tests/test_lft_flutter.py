"""The flutter section's closed loop as an LFT in airspeed and fuel mass (models.lft.flutter): exact
against the section's own closed loop at random points of the range, and its block sizes."""

import json
from pathlib import Path

import numpy as np

from criteria.mu import UncertainLoop
from models.lft.flutter import section_loop
from mops.core.cases import Case
from setups.flutter import GAINS, closed_loop

RESULT = Path(__file__).parents[1] / "setups" / "regress" / "flutter_damping.result.json"


def test_section_lft_is_the_closed_loop_over_speed_and_fuel():
    step = next(s for s in json.loads(RESULT.read_text())["steps"] if s["name"] == "fuel_mass")
    lft = section_loop([step["tunables"][g] for g in GAINS], {"eas": (200.0, 330.0), "mass_factor": (0.85, 1.15)})
    assert lft.sizes == (4, 2)  # measured: eas on 4 channels (U and U^2 terms), mass_factor on 2 (2x2 wing mass inverse)
    loop = UncertainLoop.of(lft)
    for delta in np.random.default_rng(3).uniform(-1.0, 1.0, (3, 2)):
        p = lft.parameters(delta)
        real = np.sort_complex(np.linalg.eigvals(closed_loop(step["tunables"], Case("x", p)).A))
        assert np.abs(real - np.sort_complex(np.linalg.eigvals(loop.matrix(delta)))).max() < 1e-9 * np.abs(real).max()
