"""The imported 737, 787-8, A320, MD-11, 747 and Global 5000 against JSBSim itself: trims and 30 s doublet responses.

JSBSim's model has more than the import; the reference and these tests handle each difference so:

* earth rotation, curvature and WGS84 gravity: not in the import (flat, non-rotating earth); the
  reference (models/jsbsim/reference.py) flies a copied file over a non-rotating sphere of 1e9 m radius with
  inverse-square gravity, and the model's ``planet_radius`` is set to the same radius;
* the yaw dampers of the six files (JSBSim's own flight control feedback): not imported (the
  model's inputs are surface positions); the response reference is a copy of the file without the
  yaw damper in the rudder sum, and the import is driven by the surface positions JSBSim's flight
  control system produced from the doublet commands;
* fuel burn: not in the import (constant mass); frozen in the reference;
* ground reactions: contact points only; every case flies at 150 m or more, gear clear of the ground;
* N1, EGT, oil and fuel flow of the turbines: not imported (they do not enter the thrust);
* ``aero/cl-squared`` and ``aero/alphadot-rad_sec``: JSBSim reads the previous frame's lift and
  accelerations, the import this instant's (no algebraic loop, no frame lag);
* integration: JSBSim's Adams-Bashforth 3 at 480 Hz in the reference, RK4 at 120 Hz in the import.
"""

from __future__ import annotations

import numpy as np
import pytest

from models.jsbsim.definition import load
from models.jsbsim.model import JSBSimModel
from models.jsbsim.operating_point import trim_flight
from models.jsbsim.reference import REFERENCE_RADIUS, JSBSimReference, reference_root
from models.jsbsim.response import respond

# (true airspeed m/s, gamma deg, altitude m, flaps, gear): three approaches, two clean
CLEAN = [(160.0, 0.0, 3000.0, 0.0, 0.0), (130.0, 2.0, 1500.0, 0.0, 0.0)]


def _approaches(v: float) -> list[tuple[float, ...]]:
    """Flaps and gear down: at ``v`` [m/s] on -3 deg at 300 m, 5 m/s faster level at 600 m, ``v`` on -3 deg at 150 m."""
    return [(v, -3.0, 300.0, 1.0, 1.0), (v + 5.0, 0.0, 600.0, 1.0, 1.0), (v, -3.0, 150.0, 1.0, 1.0)]


CONDITIONS = {
    "737": [(72.0, -3.0, 300.0, 1.0, 1.0), (80.0, 0.0, 600.0, 1.0, 1.0), (70.0, -3.0, 150.0, 1.0, 1.0),
            (150.0, 0.0, 3000.0, 0.0, 0.0), (120.0, 2.0, 1500.0, 0.0, 0.0)],
    "787-8": _approaches(80.0) + CLEAN,
    "A320": _approaches(85.0) + CLEAN,
    "MD11": _approaches(75.0) + CLEAN,
    # half flaps on two approaches: with full flaps at 80 m/s and more JSBSim's own trim fails (the file's flap
    # lift puts alpha below -5 deg there)
    "B747": [(80.0, -3.0, 300.0, 0.5, 1.0), (90.0, 0.0, 600.0, 0.5, 1.0), (75.0, -3.0, 150.0, 1.0, 1.0), *CLEAN],
    "global5000": _approaches(70.0) + CLEAN,
}
DT = 1.0 / 120.0  # s, the import's frame; the reference runs 4 JSBSim frames of 1/480 s in each
SUB = 4


@pytest.fixture(scope="module")
def models():
    return {name: JSBSimModel(load(name)) for name in CONDITIONS}


@pytest.fixture(scope="module")
def symbolic(models):
    return {name: m.symbolic_model() for name, m in models.items()}


@pytest.fixture(scope="module")
def roots(tmp_path_factory):
    base = tmp_path_factory.mktemp("jsbsim")
    return {(name, damper): reference_root(name, base / f"{name}-{damper}", yaw_damper=damper)
            for name in CONDITIONS for damper in (True, False)}


def _params(model, flaps, gear):
    return {"flaps": flaps, "gear": gear, "planet_radius": REFERENCE_RADIUS}


@pytest.mark.parametrize("name, condition", [(n, c) for n, cs in CONDITIONS.items() for c in cs])
def test_trim_matches_jsbsim(name, condition, models, symbolic, roots):
    V, gamma, h, flaps, gear = condition
    ref = JSBSimReference(name, roots[name, True]).trim(V, np.radians(gamma), h, flaps, gear)
    _, point = trim_flight(models[name], V, np.radians(gamma), h, params=_params(models[name], flaps, gear),
                           symbolic=symbolic[name])
    v = point.values()
    assert abs(np.degrees(v["alpha"] - ref.alpha)) < 0.05
    assert abs(np.degrees(v["elevator"] - ref.elevator)) < 0.1
    assert abs(v["throttle1"] - ref.throttle) < 0.01
    engines = range(2, models[name].engine_count + 1)
    assert all(v[f"throttle{i}"] == pytest.approx(v["throttle1"], abs=1e-12) for i in engines)


def test_where_jsbsim_finds_no_trim_for_want_of_elevator_the_import_refuses_too(models, symbolic, roots):
    """The A320 at 75 m/s on a -3 deg approach would need more nose-up elevator than its scale's range
    times its gain (-0.45 rad): JSBSim's trim fails, the import names the elevator."""
    import jsbsim

    from models.trim import TrimError

    with pytest.raises(jsbsim.TrimFailureError):
        JSBSimReference("A320", roots["A320", True]).trim(75.0, np.radians(-3.0), 300.0, 1.0, 1.0)
    with pytest.raises(TrimError, match="elevator"):
        trim_flight(models["A320"], 75.0, np.radians(-3.0), 300.0, params=_params(models["A320"], 1.0, 1.0),
                    symbolic=symbolic["A320"])


def _doublet(n: int, start: float, width: float, amplitude: float) -> np.ndarray:
    t = np.arange(n) * DT
    return amplitude * (((t >= start) & (t < start + width)).astype(float)
                        - ((t >= start + width) & (t < start + 2 * width)).astype(float))


def _fly(name, model, root, commands, condition, seconds):
    V, gamma, h, flaps, gear = condition
    ref = JSBSimReference(name, root, DT / SUB)
    trimmed = ref.trim(V, np.radians(gamma), h, flaps, gear)
    n = round(seconds / DT)
    states, positions = ref.run({k: f(n) for k, f in commands.items()}, every=SUB)
    x0 = np.array([trimmed.states[s] for s in model.STATE_NAMES])
    x0[model.STATE_NAMES.index("x")] = x0[model.STATE_NAMES.index("y")] = 0.0
    throttle = positions["throttle"]
    inputs = np.column_stack([positions["elevator"], positions["aileron"], positions["rudder"],
                              *[throttle] * model.engine_count])
    mine = respond(model, x0, inputs, model.PARAMETERS.vector(_params(model, flaps, gear)), DT)
    return x0, states, mine


def _relative_rms(model, x0, states, mine, floor: float = 1e-6) -> dict[str, float]:
    """RMS error over the response range per state; a state the run does not excite (range below
    ``floor`` in SI) is held to an absolute RMS of ``floor`` instead (its value then is error / floor)."""
    out = {}
    for i, s in enumerate(model.STATE_NAMES):
        span = np.ptp(np.concatenate([[x0[i]], states[s]]))
        rms = float(np.sqrt(np.mean((mine[s] - states[s]) ** 2)))
        out[s] = rms / span if span > floor else rms / floor * 0.02
    return out


@pytest.mark.parametrize("name", list(CONDITIONS))
@pytest.mark.parametrize("surface", ["elevator", "aileron", "rudder"])
def test_doublet_response_matches_jsbsim(name, surface, models, roots):
    """30 s from an approach trim (flaps and gear down), a 2 s + 2 s doublet of 0.1 in the normalised
    command starting at 1 s: every state within 2 % of its response range in RMS."""
    model = models[name]
    x0, states, mine = _fly(name, model, roots[name, False], {surface: lambda n: _doublet(n, 1.0, 2.0, 0.1)},
                            CONDITIONS[name][0], 30.0)
    errors = _relative_rms(model, x0, states, mine)
    worst = max(errors, key=errors.get)
    assert errors[worst] < 0.02, f"{worst}: {100 * errors[worst]:.2f} % of its range"


@pytest.mark.parametrize("name", list(CONDITIONS))
def test_spool_follows_jsbsim_after_a_throttle_step(name, models, roots):
    """The N2 spool (FGTurbine's Seek at FGSpoolUp's rates) and the thrust it gives: a +0.2 throttle
    step at 0.5 s, 8 s, from the first approach trim."""
    model = models[name]
    step = lambda n: np.where(np.arange(n) * DT >= 0.5, 0.2, 0.0)
    x0, states, mine = _fly(name, model, roots[name, False], {"throttle": step}, CONDITIONS[name][0], 8.0)
    assert np.ptp(states["n2_1"]) > 5.0  # the step moves the spool
    assert _relative_rms(model, x0, states, mine)["n2_1"] < 0.01
    assert np.max(np.abs(mine["n2_1"] - states["n2_1"])) < 0.5, "N2 [%] off by more than half a percent"
