"""Touchdown outputs of the landing model on constructed trajectories with known touchdown values.

The aircraft is moved along a prescribed straight line (constant ground velocity, constant attitude,
no rates) and the landing model's frame function (``frame_model.discrete``) is evaluated frame by
frame on it, as the simulator does; the latched values are read with ``LandingModel.result``. On such
a trajectory the main gear's clearance above a sloped runway is linear in time, so the touchdown
point, time, sink rate, lateral position, bank, ground speed and HTP60 follow in closed form from
the geometry below (rcam.md sec. 6: gear 2.5 m aft of and 5.0 m below the nominal CG, body axes).
"""

from dataclasses import dataclass

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from models.scenarios.landing import TOUCHDOWN_NAMES, landing_model
from models.rcam import aircraft
from models.simulation import SimulationResult

GEAR_BODY = np.array([-2.5, 0.0, 5.0])  # m, body axes (x forward, z down) from the nominal CG
DT = 0.02  # s, frame


@dataclass(frozen=True)
class Approach:
    """A straight gear path: touchdown at ``x_td`` [m] with ground velocity (vx, vy) [m/s], descent
    rate ``vz`` [m/s, down], attitude (phi, theta, psi) [rad] over a runway of gradient ``slope``."""

    x_td: float
    vx: float
    vy: float
    vz: float
    phi: float
    theta: float
    psi: float
    slope: float
    y_td: float = 3.0
    roll_rate: float = 0.0  # [rad/s]: the bank changes linearly in time, phi at touchdown

    def phi_at(self, t: float) -> float:
        """Bank [rad] at time t [s] after touchdown."""
        return self.phi + self.roll_rate * t

    def dcm(self, t: float = 0.0) -> np.ndarray:
        """Body to runway frame (x along the runway, y right, z down) at time t [s]: yaw, pitch, roll (3-2-1)."""
        return Rotation.from_euler("ZYX", [self.psi, self.theta, self.phi_at(t)]).as_matrix()

    @property
    def clearance_rate(self) -> float:
        """d/dt of the gear height above the runway surface [m/s]: -vz - slope vx."""
        return -self.vz - self.slope * self.vx

    def gear_at(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Gear x, y and height above the surface at time t [s] after touchdown (t < 0 before)."""
        return self.x_td + self.vx * t, self.y_td + self.vy * t, self.clearance_rate * t

    def aircraft_state(self, t: float) -> np.ndarray:
        """The 19 aircraft states at time t [s] after touchdown (surfaces and engines at zero)."""
        xg, yg, c = self.gear_at(t)
        dcm = self.dcm(t)
        gear_r = dcm @ GEAR_BODY  # runway frame, z down
        cg = np.array([xg, yg, -(c + self.slope * xg)]) - gear_r
        v_body = dcm.T @ np.array([self.vx, self.vy, self.vz])  # the gear path is prescribed: body rates 0
        s = dict.fromkeys(aircraft.STATE_NAMES, 0.0)
        s.update(u=v_body[0], v=v_body[1], w=v_body[2], phi=self.phi_at(t), theta=self.theta, psi=self.psi,
                 x=cg[0], y=cg[1], h=-cg[2])
        return np.array([s[n] for n in aircraft.STATE_NAMES])


@pytest.fixture(scope="module")
def model():
    return landing_model()


def fly(model, a: Approach, t_first: float, n_frames: int) -> dict[str, float]:
    """Evaluate the frame function on the path from t_first [s] (frame 0 at model time 0) for n_frames,
    and return the latched touchdown values (``LandingModel.result``)."""
    p = model.parameters.vector({"runway_slope": a.slope})
    s = model.xd_slices
    xd = np.zeros(model.frame_model.discrete.size1_in(1))
    xg, _, c = a.gear_at(t_first - DT)  # the previous frame's gear, as the simulator's start would hold
    td = s["touchdown"]
    xd[td.start + TOUCHDOWN_NAMES.index("gear_clearance_prev")] = c
    xd[td.start + TOUCHDOWN_NAMES.index("x_gear_prev")] = xg
    xd[td.start + TOUCHDOWN_NAMES.index("y_gear_prev")] = a.gear_at(t_first - DT)[1]
    xd[td.start + TOUCHDOWN_NAMES.index("phi_prev")] = a.phi_at(t_first - DT)
    noise = np.zeros(model.frame_model.discrete.size1_in(2))
    for k in range(n_frames):
        xc = a.aircraft_state(t_first + k * DT)
        xd = np.array(model.frame_model.discrete(xc, xd, noise, p)[0]).ravel()
    res = model.result(SimulationResult({}, np.concatenate([xc, xd])[:, None]), np.zeros(1, dtype=bool))
    assert not res.failed[0]
    return {n: float(v[0]) for n, v in res.touchdown.items()}


def expected(a: Approach, t_first: float) -> dict[str, float]:
    """Closed-form touchdown values; time counted from frame 0 (t_first after touchdown is model time 0)."""
    x60 = 60.0
    htp60 = a.clearance_rate * (x60 - a.x_td) / a.vx  # along the straight gear path, either side of 60 m
    return {"x_td": a.x_td, "y_td": a.y_td, "vz_td": -a.clearance_rate, "t_td": -t_first, "phi_td": a.phi,
            "vgnd_td": np.hypot(a.vx, a.vy), "htp60": htp60}


CASES = {
    # up-sloped runway: the sink rate relative to the surface is larger than the vertical speed
    "upslope": Approach(x_td=420.0, vx=66.0, vy=0.9, vz=1.1, phi=np.radians(2.5), theta=np.radians(4.0),
                        psi=np.radians(-1.5), slope=0.008),
    # down-sloped runway, banked left, drifting left
    "downslope": Approach(x_td=610.0, vx=71.0, vy=-1.4, vz=1.9, phi=np.radians(-3.0), theta=np.radians(2.0),
                          psi=np.radians(2.0), slope=-0.008, y_td=-4.5),
    # short: the gear meets the runway at 37.5 m, before 60 m (HTP60 extrapolated, negative)
    "short": Approach(x_td=37.5, vx=68.0, vy=0.0, vz=2.4, phi=0.0, theta=np.radians(3.0), psi=0.0,
                      slope=0.005, y_td=0.0),
    # rolling right at 5 deg/s while drifting right: bank and lateral position change within the frame of
    # the touchdown, and are interpolated to the touchdown point like its distance and time
    "rolling": Approach(x_td=510.0, vx=69.0, vy=1.6, vz=1.4, phi=np.radians(1.5), theta=np.radians(3.5),
                        psi=np.radians(1.0), slope=0.0, y_td=2.2, roll_rate=np.radians(5.0)),
}


@pytest.mark.parametrize("name", CASES)
def test_touchdown_values_on_a_straight_path(model, name):
    a = CASES[name]
    # start far enough back that the gear passes 60 m in flight (except "short"), but over the runway
    t_first = -min(0.5, (a.x_td - 5.0) / a.vx) if name == "short" else -(a.x_td - 30.0) / a.vx
    t_first = DT * np.floor(t_first / DT) + 0.37 * DT  # touchdown between two frames, not on one
    n_frames = int(-t_first / DT) + 12  # and on past it: the latches must hold
    got, exp = fly(model, a, t_first, n_frames), expected(a, t_first)
    for key in ("x_td", "y_td", "t_td", "vz_td", "phi_td", "vgnd_td", "htp60"):
        assert got[key] == pytest.approx(exp[key], rel=1e-9, abs=1e-9), key
    if name == "short":
        assert got["htp60"] < 0.0 and got["x_td"] < 60.0
    else:
        assert got["htp60"] > 0.0


def test_sink_rate_includes_the_runway_slope(model):
    """The same path over a level and an up-sloped runway: VZTD grows by slope * ground speed along x."""
    level = Approach(x_td=300.0, vx=65.0, vy=0.0, vz=1.0, phi=0.0, theta=np.radians(3.0), psi=0.0, slope=0.0)
    sloped = Approach(**{**level.__dict__, "slope": 0.01})
    t0 = -4.0 - 0.37 * DT  # the gear passes 60 m at about -3.7 s
    v_level, v_sloped = (fly(model, a, t0, 210)["vz_td"] for a in (level, sloped))
    assert v_level == pytest.approx(1.0, rel=1e-9)
    assert v_sloped == pytest.approx(1.0 + 0.01 * 65.0, rel=1e-9)


def test_gear_exactly_on_the_surface_is_a_touchdown(model):
    """Clearance exactly 0 at a frame (level runway, zero attitude: the gear 5.0 m below the CG) latches
    the touchdown at that frame, with the whole frame interpolated (fraction 1)."""
    a = Approach(x_td=200.0, vx=64.0, vy=0.0, vz=1.5, phi=0.0, theta=0.0, psi=0.0, slope=0.0, y_td=0.0)
    assert np.allclose(a.dcm(), np.eye(3)) and a.aircraft_state(0.0)[aircraft.STATE_NAMES.index("h")] == 5.0
    got = fly(model, a, -4.0, 201)  # frame 200 is at t = 0, gear on the surface
    assert got["t_td"] == pytest.approx(4.0, abs=1e-9) and got["x_td"] == pytest.approx(200.0, abs=1e-9)
    assert got["vz_td"] == pytest.approx(1.5, rel=1e-12)


def test_result_keeps_the_logs_and_their_times(model):
    """``LandingResult`` passes the logs through and times them at k dt; an unfinished landing is failed."""
    xd = np.zeros(model.frame_model.discrete.size1_in(1))
    x_final = np.concatenate([CASES["short"].aircraft_state(-1.0), xd])[:, None]
    logs = {"h": np.arange(7.0)[None, :]}
    res = model.result(SimulationResult(logs, x_final), np.zeros(1, dtype=bool))
    assert res.logs is logs and res.t.tolist() == [k * DT for k in range(7)]
    assert res.failed.tolist() == [True] and all(np.isnan(v[0]) for v in res.touchdown.values())
    assert model.result(SimulationResult({}, x_final), np.zeros(1, dtype=bool)).t.size == 0


@pytest.mark.parametrize("phi_td, vz_td, failed", [(0.05, 1.2, False), (-44.36, 3032.0, True), (-0.46, -12851.0, True),
                                                   (np.radians(91.0), 1.0, True)])
def test_a_diverged_but_finite_touchdown_is_a_failed_landing(model, phi_td, vz_td, failed):
    """Touchdown latches banked beyond 90 deg or with the gear moving away from the surface are a diverged
    landing (values from an autoland run whose three such landings were not flagged and wrecked the
    statistics): failed, its values NaN; a sane one is kept."""
    xd = np.zeros(model.frame_model.discrete.size1_in(1))
    td = model.xd_slices["touchdown"]
    for name, value in {"touched": 1.0, "htp60_set": 1.0, "x_td": 300.0, "phi_td": phi_td, "vz_td": vz_td}.items():
        xd[td.start + TOUCHDOWN_NAMES.index(name)] = value
    x_final = np.concatenate([CASES["short"].aircraft_state(0.0), xd])[:, None]
    res = model.result(SimulationResult({}, x_final), np.zeros(1, dtype=bool))
    assert res.failed.tolist() == [failed]
    assert np.isnan(res.touchdown["x_td"][0]) == failed
