"""Trim of an imported JSBSim aircraft: steady straight flight at a speed, path angle and height.

The condition is the RCAM's (:mod:`models.rcam.operating_point`): true airspeed ``Vtas``, flight path
angle ``gamma`` over ground, CG height ``h`` above the threshold, wings level (``phi`` = 0), zero
sideslip, track ``chi`` = 0, runway position x = y = 0, equal throttles; released: psi and the
derivatives of psi, x, y and h. Every spool state sits at its target (its derivative is zero). A
trim that needs an input beyond :meth:`~models.jsbsim.model.JSBSimModel.input_limits` is refused.
"""

from __future__ import annotations

from collections.abc import Mapping

from models.jsbsim.model import JSBSimModel
from models.trim import SymbolicModel, TrimError, TrimPoint, trim

__all__ = ["trim_flight"]


def trim_flight(model: JSBSimModel, airspeed: float, gamma: float = 0.0, altitude: float = 300.0, *,
                params: Mapping[str, float] | None = None,
                symbolic: SymbolicModel | None = None) -> tuple[SymbolicModel, TrimPoint]:
    """Trim ``model`` at true ``airspeed`` [m/s], ``gamma`` [rad] and CG height ``altitude`` [m above
    the threshold, runway at ``airport_elevation``]; ``params`` override its parameters by name
    (settings such as ``flaps`` and ``gear`` among them). Raises :class:`~models.trim.TrimError`
    when no steady flight balances, or only with an input beyond its limits."""
    symbolic = symbolic or model.symbolic_model()
    p = model.PARAMETERS.vector(params)
    fixed = {"Vtas": airspeed, "gamma": gamma, "h": altitude, "phi": 0.0, "beta": 0.0, "chi": 0.0,
             "x": 0.0, "y": 0.0}
    throttles = [n for n in model.INPUT_NAMES if n.startswith("throttle")]
    guess = {"u": airspeed, "theta": gamma + 0.05, "elevator": -0.05, **{t: 0.5 for t in throttles},
             **{s: 80.0 for s in model.STATE_NAMES if s.startswith("n2_")}}
    point = trim(symbolic, p, fixed, released=("psi", "x", "y", "h"),
                 equal=[(throttles[0], t) for t in throttles[1:]], guess=guess)
    values = point.values()
    beyond = [f"{n} = {values[n]:.4g} outside [{lo:.4g}, {hi:.4g}]"
              for n, (lo, hi) in model.input_limits().items() if not lo - 1e-12 <= values[n] <= hi + 1e-12]
    if beyond:
        raise TrimError(f"trim at {airspeed:g} m/s needs an input beyond its limits: " + "; ".join(beyond))
    return symbolic, point
