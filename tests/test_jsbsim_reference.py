"""The tests that JSBSim as the reference (models/jsbsim/reference.py: its trim and its simulation, in SI
units) is what it says. tests/test_jsbsim_validation.py compares the import with it."""

from __future__ import annotations

import numpy as np
import pytest

from models.jsbsim.definition import aircraft_file
from models.jsbsim.reference import (
    yaw_damper_inputs,
    JSBSimReference,
    reference_root,
)


RATE, BETA, FINAL = (f"<input>fcs/yaw-damper-{s}</input>" for s in ("rate", "beta", "final"))


@pytest.mark.parametrize("name, dampers", [("737", (FINAL,)), ("A320", (RATE, BETA)), ("787-8", (FINAL,)),
                                           ("MD11", (FINAL,)), ("B747", (FINAL,)), ("global5000", (RATE,))])
def test_the_reference_copy_changes_only_the_planet_and_the_yaw_damper(tmp_path, name, dampers):
    """The yaw damper enters the file's Rudder Sum as its last stage (737, 787-8, MD-11, 747), as a yaw-rate and
    a sideslip gain (A320) or as a yaw-rate gain alone (Global 5000): the copy leaves out those inputs of the
    rudder sum and nothing else."""
    original = aircraft_file(name).read_text()
    copy = (reference_root(name, tmp_path, yaw_damper=False) / "aircraft" / name / f"{name}.xml").read_text()
    start, end = copy.index("<planet"), copy.index("</planet>") + len("</planet>\n")
    assert '<rotation_rate unit="RAD/SEC">0</rotation_rate>' in copy[start:end]
    assert yaw_damper_inputs(name, original) == dampers
    rudder_sum = original[original.index('<summer name="Rudder Sum">'):]
    rudder_sum = rudder_sum[:rudder_sum.index("</summer>")]
    kept = original
    for d in dampers:
        assert original.count(d) == rudder_sum.count(d) == 1
        kept = kept.replace(d, "")
    assert copy[:start] + copy[end:] == kept


@pytest.mark.parametrize("damper", [True, False])
@pytest.mark.parametrize("name, trim, rad_per_command", [("737", (72.0, -3.0, 300.0), 0.35),
                                                         ("A320", (85.0, -3.0, 300.0), 25 * 0.01745)])
def test_without_the_yaw_damper_the_rudder_is_the_scaled_command(tmp_path, damper, name, trim, rad_per_command):
    """The rudder per unit command of the FCS files (the 737's 0.35 rad; the A320's range of 25 times a
    gain of 0.01745 rad); the yaw damper adds r (and on the A320 beta) feedback."""
    ref = JSBSimReference(name, reference_root(name, tmp_path, yaw_damper=damper))
    V, gamma, h = trim
    ref.trim(V, np.radians(gamma), h, 1.0, 1.0)
    _, positions = ref.run({"rudder": np.full(480, 0.1)})
    states = ref.states()
    assert abs(states["r"]) > 1e-3  # the aircraft yaws
    feedback = np.max(np.abs(positions["rudder"] - rad_per_command * 0.1))
    assert (feedback > 1e-3) if damper else (feedback < 1e-12)


def test_the_reference_planet_neither_turns_nor_curves(tmp_path):
    """Trimmed level flight for 20 s keeps its pitch attitude and heading to 1e-5 rad (on the
    rotating WGS84 earth the local vertical and north turn under the aircraft)."""
    ref = JSBSimReference("737", reference_root("737", tmp_path))
    trimmed = ref.trim(150.0, 0.0, 3000.0)
    states, _ = ref.run({"elevator": np.zeros(2400)}, every=4)
    assert np.max(np.abs(states["theta"] - trimmed.states["theta"])) < 1e-5
    assert np.max(np.abs(states["psi"])) < 1e-5
