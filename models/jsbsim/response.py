"""Open-loop responses of an imported aircraft to given surface and throttle positions.

The aircraft becomes a :class:`models.simulation.FrameModel` whose discrete part only hands each
frame's column of inputs (the positions, in the order of ``INPUT_NAMES``) to the plant and logs the
states: the positions are held over the frame, the plant integrated by RK4 (calm air, flat ground at
the threshold). :func:`respond` runs its frame (``FrameModel.frame``) over the time series as one
``mapaccum`` in CasADi's virtual machine (no compilation: a single response of a few thousand
frames takes a tenth of a second).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from models.jsbsim.model import JSBSimModel
from models.simulation import FrameModel

__all__ = ["frame_model", "respond"]


def frame_model(model: JSBSimModel, dt: float = 1.0 / 120.0, n_sub: int = 1) -> FrameModel:
    """The aircraft driven by position inputs, frame ``dt`` [s], ``n_sub`` RK4 steps per frame."""
    f = model.aircraft_function()
    nx, nu, n_p = len(model.STATE_NAMES), len(model.INPUT_NAMES), len(model.PARAMETERS)
    x, u, p = ca.SX.sym("x", nx), ca.SX.sym("u", nu), ca.SX.sym("p", n_p)
    plant = ca.Function("plant", [x, u, p], [f(x, u, ca.DM.zeros(3), p, 0.0)[0]])
    xd = ca.SX.sym("xd", 0)
    discrete = ca.Function("positions", [x, xd, u, p], [xd, u, x])
    return FrameModel(plant, discrete, tuple(model.STATE_NAMES), dt=dt, n_sub=n_sub)


def respond(model: JSBSimModel, x0: np.ndarray, inputs: np.ndarray, params: np.ndarray,
            dt: float = 1.0 / 120.0) -> dict[str, np.ndarray]:
    """States by name after each of the frames of ``inputs`` (shape (n_frames, len(INPUT_NAMES)),
    SI), starting from ``x0`` (SI, ``STATE_NAMES`` order) with the parameter vector ``params``."""
    inputs = np.asarray(inputs, dtype=float)
    n = inputs.shape[0]
    run = frame_model(model, dt).frame(model.STATE_NAMES).mapaccum(n)
    states, _ = run(x0, inputs.T, np.tile(np.asarray(params, dtype=float)[:, None], (1, n)))
    states = np.array(states)
    return {name: states[i] for i, name in enumerate(model.STATE_NAMES)}
