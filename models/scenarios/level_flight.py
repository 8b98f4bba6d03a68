"""Level flight with command steps or a crosswind step: RCAM + wind + sensors + 50 Hz FCC + SCA law.

The composition (one frame, :class:`models.simulation.FrameModel`):

* **aircraft**: :func:`models.rcam.aircraft.aircraft_function`, without ground effect (at 1000 ft,
  exp(-k h / b) < 1e-20), with actuator limits and throttle backlash unless ``limits=False``;
* **environment**: a crosswind step ``wind_step_y`` [m/s, runway y] at ``wind_step_t``, plus Dryden
  turbulence (:func:`models.environment.turbulence.dryden_step`) driven by the disturbance input (none
  when it is zero and the filters start at rest);
* **sensors**: :func:`models.sensors.sample` (noise from the disturbance input, bias, quantisation)
  and :func:`models.sensors.delay` (``fcc_delay_frames``); ``ideal_sensors=True`` reads the true
  signals (no noise, bias or quantisation; the delay stays);
* **flight control computer** at ``dt`` (50 Hz): the SCA law (:mod:`models.laws.sca`, run by
  :func:`models.laws.frame.frame_step`) and a speed hold on the throttle (PI on Vcas; a stand-in for the
  autothrottle the SCA study does not tune);
* **scenario definition** (:data:`SCENARIO_PARAMETERS`): trim at ``trim_Vcas`` and height ``h_trim``,
  wings level, no sideslip; command steps at ``cmd_t`` of bank, pitch attitude and heading, with the
  coordinated-turn heading ramp g tan(phi_ref) / Vtas from ``cmd_t`` on; logged signals by name.

The trim depends on the case only (incremental engagement makes the law's tunables irrelevant to it)
and is cached per case (:meth:`LevelFlight.trim`). :meth:`LevelFlight.linear_loop` linearises the same
composition into plant and controller with named signals, the parts of a ``criteria.types.LinearLoop``
(continuous time, the transport delay and the
half-frame of the zero-order hold as Pade approximations of order ``pade_order``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property, lru_cache

import casadi as ca
import control
import numpy as np

from models import sensors
from models.environment.turbulence import N_NOISE as N_TURB_NOISE
from models.environment.turbulence import N_STATES as N_TURB
from models.environment.turbulence import TURBULENCE_PARAMETERS, dryden_step
from models.environment.units import FT
from models.environment.wind import WIND_PARAMETERS
from models.laws import sca
from models.laws.frame import frame_step
from models.linearize import linearize
from models.montecarlo import sample_generator
from models.parameters import Parameter, ParameterSet
from models.rcam import aircraft
from models.rcam.airframe import G
from models.rcam.operating_point import trim_flight
from models.simulation import FrameModel, Simulator
from models.trim import SymbolicModel, TrimPoint

__all__ = ["SCENARIO_PARAMETERS", "COMMANDS", "MEASUREMENTS", "LevelFlight", "level_flight"]

_SC = "scenario definition (thesis Table 5.1: level flight at 1000 ft; steps at t_s = 1 s)"
_ENG = "computed from the trim (engagement), not a user setting"
_AT = "assumption: stand-in speed hold (project choice; the SCA set-up does not tune it)"
SCENARIO_PARAMETERS = ParameterSet([
    Parameter("trim_Vcas", 70.0, "m/s", "known", "docs/autoland-setups.md / issue 13: 70 m/s CAS", 50.0, 120.0,
              "calibrated airspeed of the trim and of the speed hold"),
    Parameter("h_trim", 1000 * FT, "m", "known", _SC, 10.0, 3000.0, "CG height of the trim"),
    Parameter("trim_theta", 0.0, "rad", "known", _ENG, -1.0, 1.0, "pitch attitude at engagement"),
    Parameter("trim_dth", 0.0, "rad", "known", _ENG, 0.0, 0.5, "throttle command at engagement"),
    Parameter("trim_Vtas", 70.0, "m/s", "known", _ENG, 10.0, 200.0, "true airspeed at engagement"),
    Parameter("cmd_t", 1.0, "s", "known", _SC, 0.0, 100.0, "time of the command steps"),
    Parameter("cmd_phi", 0.0, "rad", "known", _SC, -1.0, 1.0, "bank command step"),
    Parameter("cmd_theta", 0.0, "rad", "known", _SC, -0.5, 0.5, "pitch attitude command step"),
    Parameter("cmd_psi", 0.0, "rad", "known", _SC, -3.2, 3.2, "heading command step"),
    Parameter("wind_step_y", 0.0, "m/s", "environment", "thesis Table 5.1 sim 3 (16 m/s)", -30.0, 30.0,
              "crosswind step, runway y"),
    Parameter("wind_step_t", 0.0, "s", "environment", "thesis Table 5.1 sim 3 (t = 0)", 0.0, 100.0,
              "time of the crosswind step"),
    Parameter("at_K_V", 0.01, "rad/(m/s)", "known", _AT, 0.0, 1.0, "throttle per Vcas error"),
    Parameter("at_K_Vi", 0.002, "rad/(m s)", "known", _AT, 0.0, 1.0, "throttle per integral of the Vcas error"),
])

_TURBULENCE_PARAMETERS = TURBULENCE_PARAMETERS + ParameterSet(
    [WIND_PARAMETERS[n] for n in ("wind_head_20ft", "wind_cross_20ft")])  # the mean wind sets the Dryden intensity
TURBULENCE_STREAM = 1  # disturbance stream of the turbulence noise (as the landing's)
COMMANDS = aircraft.INPUT_NAMES  # dA_c, dT_c, dR_c, dth1_c, dth2_c [rad]
MEASUREMENTS = (*sca.MEASUREMENTS, "Vcas")  # channels the FCC reads
FCC_STATES = (*sca.STATE_NAMES, "int_Vcas")
_TRUE_FROM_OUTPUTS = ("Vtas", "Vcas", "alpha", "ny", "h_dot", "thrust1", "thrust2")
_DROPPED = ("x", "y")  # runway position: nothing in level flight depends on it


@dataclass
class Trim:
    """The trim of one case: the aircraft's :class:`~models.trim.TrimPoint` and the case's parameter vector."""

    point: TrimPoint
    p_aircraft: np.ndarray

    @cached_property
    def readings(self) -> np.ndarray:
        """True values of :data:`MEASUREMENTS` at the trim (SI, rad)."""
        vals = _true_measurements(ca.DM(self.point.x), ca.DM(self.point.y))
        return np.array([float(vals[n]) for n in MEASUREMENTS])


def _true_measurements(xc: ca.SX, y: ca.SX) -> dict[str, ca.SX]:
    out = dict(zip(aircraft.OUTPUT_NAMES, ca.vertsplit(y)))
    true = {n: out[n] for n in _TRUE_FROM_OUTPUTS}
    true.update({n: xc[aircraft.STATE_NAMES.index(n)] for n in ("p", "q", "r", "phi", "theta", "psi")})
    true["h_baro"] = xc[aircraft.STATE_NAMES.index("h")]
    return {n: true[n] for n in MEASUREMENTS}


def references(t, p: Mapping[str, ca.SX], dt: float) -> dict[str, ca.SX]:
    """Commanded bank, pitch attitude and heading [rad] at time t [s] (steps at ``cmd_t``; the heading
    follows the coordinated-turn ramp g tan(cmd_phi) / trim_Vtas from then on)."""
    on = t >= p["cmd_t"] - 0.5 * dt  # frame instants carry rounding: the step acts at the frame of cmd_t
    since = ca.fmax(t - p["cmd_t"], 0.0)
    rate = G * ca.tan(p["cmd_phi"]) / p["trim_Vtas"]
    return {"phi_ref": ca.if_else(on, p["cmd_phi"], 0.0),
            "theta_ref": p["trim_theta"] + ca.if_else(on, p["cmd_theta"], 0.0),
            "psi_ref": ca.if_else(on, p["cmd_psi"] + rate * since, 0.0)}


def fcc_law(m: Mapping[str, ca.SX], ref: Mapping[str, ca.SX], s: ca.SX, p: Mapping[str, ca.SX]):
    """(state derivative, the 5 commands, signals) of the flight control computer (SCA + speed hold)."""
    s_dot, surfaces, signals = sca.law(m, ref, s[: len(sca.STATE_NAMES)], p)
    e_v = p["trim_Vcas"] - m["Vcas"]
    dth_c = p["trim_dth"] + p["at_K_V"] * e_v + p["at_K_Vi"] * s[len(sca.STATE_NAMES)]
    return ca.vertcat(s_dot, e_v), ca.vertcat(surfaces, dth_c, dth_c), signals


class LevelFlight:
    """The level-flight scenario (module doc); ``limits`` switches the actuator limits, ``ideal_sensors``
    bypasses noise, bias and quantisation."""

    def __init__(self, *, dt: float = 0.02, n_sub: int = 2, limits: bool = True, ideal_sensors: bool = False):
        self.dt, self.limits, self.ideal_sensors = dt, limits, ideal_sensors
        self.parameters = (aircraft.PARAMETERS + sensors.SENSOR_PARAMETERS + sca.PARAMETERS + SCENARIO_PARAMETERS
                           + _TURBULENCE_PARAMETERS)
        self.nxc = len(aircraft.STATE_NAMES)
        self.n_buf = sensors.MAX_DELAY_FRAMES * len(MEASUREMENTS)
        self._ac = aircraft.aircraft_function(ground_effect=False, backlash=limits, limits=limits)
        self._simulators: dict[tuple, Simulator] = {}
        self._trims: dict[tuple, Trim] = {}
        self._plants: dict[tuple, control.StateSpace] = {}
        self.frame_model = self._build(n_sub)

    # ---- the frame
    def _sampled(self, true: Mapping[str, ca.SX], noise: ca.SX, p: Mapping[str, ca.SX]) -> ca.SX:
        if self.ideal_sensors:
            return ca.vertcat(*[true[n] for n in MEASUREMENTS])
        return sensors.sample(true, noise, p, MEASUREMENTS)

    def _build(self, n_sub: int) -> FrameModel:
        n_fcc = len(FCC_STATES)
        xc, xd = ca.SX.sym("xc", self.nxc), ca.SX.sym("xd", N_TURB + self.n_buf + n_fcc + 1)
        d = ca.SX.sym("d", N_TURB_NOISE + len(sensors.NOISY_CHANNELS))
        p_vec, p = self.parameters.symbols()
        p_ac = ca.vertcat(*[p[n] for n in aircraft.PARAMETERS.names])
        t = xd[-1]
        h = xc[aircraft.STATE_NAMES.index("h")]
        speed = ca.norm_2(xc[0:3])  # Dryden time scales from the inertial speed (the mean air is still)
        z_next, (ug, vg, wg) = dryden_step(xd[:N_TURB], d[:N_TURB_NOISE], h, speed, p, self.dt)
        step = ca.if_else(t >= p["wind_step_t"] - 0.5 * self.dt, p["wind_step_y"], 0.0)
        wind = ca.vertcat(ug, step + vg, -wg)  # runway frame, z down
        _, y = self._ac(xc, ca.DM.zeros(5), wind, p_ac, 0.0)
        true = _true_measurements(xc, y)
        buffer = xd[N_TURB: N_TURB + self.n_buf]
        seen, buf_next = sensors.delay(self._sampled(true, d[N_TURB_NOISE:], p), buffer, p["fcc_delay_frames"])
        measured = dict(zip(MEASUREMENTS, ca.vertsplit(seen)))
        ref = references(t, p, self.dt)
        s = xd[N_TURB + self.n_buf: N_TURB + self.n_buf + n_fcc]
        s_next, cmd, law_signals = frame_step(lambda inputs, z: fcc_law(*inputs, z, p), (measured, ref), s, self.dt)
        xd_next = ca.vertcat(z_next, buf_next, s_next, t + self.dt)
        out = dict(zip(aircraft.OUTPUT_NAMES, ca.vertsplit(y)))
        signals = {"t": t, **{n: xc[i] for i, n in enumerate(aircraft.STATE_NAMES)},
                   **{n: out[n] for n in ("Vtas", "Vcas", "alpha", "beta", "ny", "nz", "h_dot")},
                   "psi_dot": (xc[4] * ca.sin(xc[6]) + xc[5] * ca.cos(xc[6])) / ca.cos(xc[7]),
                   **{f"meas_{n}": v for n, v in measured.items()}, **ref,
                   **{n: cmd[i] for i, n in enumerate(COMMANDS)}, "wind_x": wind[0], "wind_y": wind[1], "wind_z": wind[2],
                   **law_signals}
        discrete = ca.Function("level_flight_fcc", [xc, xd, d, p_vec], [xd_next, ca.vertcat(cmd, wind),
                                                                          ca.vertcat(*signals.values())])
        u = ca.SX.sym("u", 8)
        plant = ca.Function("level_flight_plant", [xc, u, p_vec], [self._ac(xc, u[0:5], u[5:8], p_ac, 0.0)[0]])
        return FrameModel(plant, discrete, tuple(signals), dt=self.dt, n_sub=n_sub)

    # ---- trim and parameters of a case
    def trim(self, case: Mapping[str, float]) -> Trim:
        """Steady level flight of the case (aircraft parameters by name; scenario ones ``trim_Vcas``,
        ``h_trim`` read too), cached per case."""
        key = tuple(sorted(case.items()))
        if key not in self._trims:
            ac = {k: v for k, v in case.items() if k in aircraft.PARAMETERS}
            scen = {q.name: case.get(q.name, q.nominal) for q in SCENARIO_PARAMETERS}
            _, point = trim_flight(scen["trim_Vcas"], 0.0, scen["h_trim"], cas=True, params=ac, ground_effect=False)
            self._trims[key] = Trim(point, aircraft.PARAMETERS.vector(ac))
        return self._trims[key]

    def forget(self, case: Mapping[str, float]) -> None:
        """Drop the cached trim and linear plants of ``case`` (studies over many cases)."""
        key = tuple(sorted(case.items()))
        self._trims.pop(key, None)
        for k in [k for k in self._plants if k[0] == key]:
            del self._plants[k]

    def parameter_vector(self, case: Mapping[str, float], tunables: Mapping[str, float],
                         scenario: Mapping[str, float] | None = None) -> np.ndarray:
        """Frame-model parameters of one case (values by name), the law's ``tunables`` and the scenario's
        command and wind settings, with the engagement values computed from the cached trim."""
        tr = self.trim(case)
        v = tr.point.values()
        engage = sca.engagement_parameters(tr.point.x, tr.p_aircraft, tunables)
        values = {**case, **tunables, **(scenario or {}), **engage, "trim_theta": v["theta"],
                  "trim_dth": v["dth1_c"], "trim_Vtas": v["Vtas"]}
        return self.parameters.vector(values)

    def initial_state(self, trim: Trim, p_vec: np.ndarray, turbulence: np.ndarray | None = None) -> np.ndarray:
        """Frame-model state at engagement: the trim, the turbulence filters (``turbulence``, 5 scaled
        states, or still air), a sensor buffer full of the trim's readings, the law at rest
        (:func:`models.laws.sca.initial_state`), time 0."""
        v = trim.point.values()
        xc = trim.point.x
        p = dict(zip(self.parameters.names, p_vec))
        readings = trim.readings
        if not self.ideal_sensors:
            readings = np.array(_sample_function()(readings, np.zeros(len(sensors.NOISY_CHANNELS)),
                                                   [p[n] for n in sensors.SENSOR_PARAMETERS.names])).ravel()
        law0 = sca.initial_state(v["alpha"], v["theta"], v["gamma"])
        z0 = np.zeros(N_TURB) if turbulence is None else np.asarray(turbulence, dtype=float)
        return np.concatenate([xc, z0, sensors.initial_buffer(readings), law0, [0.0], [0.0]])

    def disturbances(self, n_frames: int, seed: int | None) -> np.ndarray:
        """Unit normal inputs (1, n_frames, nd): turbulence noise from stream 1 of sample (seed, 0)
        (:func:`models.montecarlo.sample_generator`; None: none) and no sensor noise."""
        d = np.zeros((1, n_frames, self.frame_model.sizes["nd"]))
        if seed is not None:
            d[0, :, :N_TURB_NOISE] = sample_generator(seed, 0, TURBULENCE_STREAM).standard_normal((n_frames, N_TURB_NOISE))
        return d

    # ---- run-time forms
    def simulator(self, log: Sequence[str], n_frames: int, **kw) -> Simulator:
        """The compiled batch simulator (built once per process per logged signals and frame count)."""
        key = (tuple(log), int(n_frames), tuple(sorted(kw.items())))
        if key not in self._simulators:
            self._simulators[key] = Simulator(self.frame_model, log, n_frames, **kw)
        return self._simulators[key]

    def plant_model(self) -> SymbolicModel:
        """The aircraft with the FCC's measurements as outputs named ``sensed_<channel>`` (true values; for
        linearisation; a symbolic model's outputs may not share names with its states)."""
        x, u, d = ca.SX.sym("x", self.nxc), ca.SX.sym("u", 5), ca.SX.sym("d", 0)
        p = ca.SX.sym("p", len(aircraft.PARAMETERS))
        rhs = aircraft.aircraft_function(ground_effect=False, backlash=False, limits=False)
        xdot, y = rhs(x, u, ca.DM.zeros(3), p, 0.0)
        meas = _true_measurements(x, y)
        f = ca.Function("level_flight_sensors", [x, u, d, p], [xdot, ca.vertcat(*meas.values())])
        return SymbolicModel(f, aircraft.STATE_NAMES, COMMANDS, tuple(f"sensed_{n}" for n in MEASUREMENTS))

    def linear_loop(self, case: Mapping[str, float], tunables: Mapping[str, float], *,
                    pade_order: int = 1, hold_frames: float = 0.5) -> tuple[control.StateSpace, control.StateSpace]:
        """(plant, controller) of the closed loop linearised at the case's trim, connected by signal names
        with a positive interconnection (the convention of ``criteria.types.LinearLoop``).

        Plant: aircraft with actuators (limits, backlash off), outputs the true measurements named as the
        channels (``p``, ``q``, ``r``, ``phi``, ``theta``, ``psi``, ``Vtas``, ``Vcas``, ``alpha``, ``ny``,
        ...), inputs the commands (``dA_c``, ``dT_c``, ``dR_c``, ``dth1_c``, ``dth2_c``). Pade
        approximations of order ``pade_order``: on every command, the hold's ``hold_frames`` frames (the
        zero-order hold delays by half a frame; the law's midpoint rule adds none, see
        :mod:`models.laws.frame`); on every sensor output, the transport delay of ``fcc_delay_frames``
        frames (not on the commands: a reference would then be delayed too). Controller: the FCC law
        (continuous form) with the references as extra inputs. Noise, bias, quantisation, backlash and
        limits do not enter (their Jacobians are zero or undefined). The default first-order Pade keeps the
        loop's eigenvectors well conditioned (higher orders repeat near-identical blocks in 19 channels);
        margins and the step responses of the tests move by less than 0.15 dB and 1e-4 of the peak
        between orders 1 and 3. The plant is cached per case.
        """
        p_vec = self.parameter_vector(case, tunables)
        key = (tuple(sorted(case.items())), pade_order, hold_frames)
        if key not in self._plants:  # the plant depends on the case only
            self._plants[key] = self._linear_plant(case, p_vec, pade_order, hold_frames)
        return self._plants[key], self._controller(self.trim(case), p_vec)

    def _linear_plant(self, case: Mapping[str, float], p_vec: np.ndarray, pade_order: int,
                      hold_frames: float) -> control.StateSpace:
        tr = self.trim(case)
        model = self.plant_model()
        y0 = np.array(model.function(tr.point.x, tr.point.u, np.zeros(0), tr.p_aircraft)[1]).ravel()
        point = TrimPoint(tr.point.x, tr.point.u, np.zeros(0), tr.p_aircraft, y0, tr.point.xdot, model)
        hold = linearize(model, point, delay=hold_frames * self.dt, pade_order=pade_order, name="aircraft")
        frames = dict(zip(self.parameters.names, p_vec))["fcc_delay_frames"]
        return _delayed_outputs(_drop_states(hold, _DROPPED, outputs=MEASUREMENTS), frames * self.dt, pade_order)

    @cached_property
    def _law_jacobian(self) -> ca.Function:
        """(s, [measurements; references], p) -> (A, B, C, D) of the FCC law (built once)."""
        m, r = ca.SX.sym("m", len(MEASUREMENTS)), ca.SX.sym("ref", len(sca.REFERENCES))
        s = ca.SX.sym("s", len(FCC_STATES))
        p_sym, p = self.parameters.symbols()
        s_dot, cmd, _ = fcc_law(dict(zip(MEASUREMENTS, ca.vertsplit(m))), dict(zip(sca.REFERENCES, ca.vertsplit(r))),
                                s, p)
        w = ca.vertcat(m, r)
        return ca.Function("fcc_jacobian", [s, w, p_sym], [ca.jacobian(s_dot, s), ca.jacobian(s_dot, w),
                                                            ca.jacobian(cmd, s), ca.jacobian(cmd, w)])

    def _controller(self, trim: Trim, p_vec: np.ndarray) -> control.StateSpace:
        v = trim.point.values()
        meas0 = trim.readings
        ref0 = np.array([0.0, v["theta"], 0.0])
        s0 = np.concatenate([sca.initial_state(v["alpha"], v["theta"], v["gamma"]), [0.0]])
        A, B, C, D = (np.array(x, dtype=float) for x in self._law_jacobian(s0, np.concatenate([meas0, ref0]), p_vec))
        return control.ss(A, B, C, D, name="fcc", states=list(FCC_STATES), inputs=[*MEASUREMENTS, *sca.REFERENCES],
                          outputs=list(COMMANDS))


@lru_cache(maxsize=1)
def _sample_function() -> ca.Function:
    true = ca.SX.sym("true", len(MEASUREMENTS))
    noise = ca.SX.sym("noise", len(sensors.NOISY_CHANNELS))
    p_vec, p = sensors.SENSOR_PARAMETERS.symbols()
    return ca.Function("sample", [true, noise, p_vec],
                       [sensors.sample(dict(zip(MEASUREMENTS, ca.vertsplit(true))), noise, p, MEASUREMENTS)])


def _delayed_outputs(sys: control.StateSpace, delay: float, order: int) -> control.StateSpace:
    """``sys`` with a Pade approximation of ``order`` of the transport ``delay`` [s] on every output (same names)."""
    if delay <= 0.0:
        return sys
    one = control.tf2ss(*control.pade(delay, order))
    n_y = sys.noutputs
    blocks = [np.kron(np.eye(n_y), np.asarray(m)) for m in (one.A, one.B, one.C, one.D)]
    A, B, C, D = np.asarray(sys.A), np.asarray(sys.B), np.asarray(sys.C), np.asarray(sys.D)
    Ad, Bd, Cd, Dd = blocks
    A_s = np.block([[A, np.zeros((A.shape[0], Ad.shape[0]))], [Bd @ C, Ad]])
    B_s = np.vstack([B, Bd @ D])
    C_s = np.hstack([Dd @ C, Cd])
    states = [*sys.state_labels, *[f"{y}_pade{k + 1}" for y in sys.output_labels for k in range(one.nstates)]]
    return control.ss(A_s, B_s, C_s, Dd @ D, name=sys.name, states=states, inputs=list(sys.input_labels),
                      outputs=list(sys.output_labels))


def _drop_states(sys: control.StateSpace, names: Sequence[str], outputs: Sequence[str]) -> control.StateSpace:
    """``sys`` without the named states, which must not influence any other state or output, with its
    outputs renamed ``outputs``."""
    labels = list(sys.state_labels)
    idx = [labels.index(n) for n in names]
    keep = [i for i in range(len(labels)) if i not in idx]
    A, B, C = np.asarray(sys.A), np.asarray(sys.B), np.asarray(sys.C)
    if np.any(A[np.ix_(keep, idx)]) or np.any(C[:, idx]):
        raise ValueError(f"states {list(names)} influence the others; they cannot be dropped")
    return control.ss(A[np.ix_(keep, keep)], B[keep], C[:, keep], sys.D, name=sys.name,
                      states=[labels[i] for i in keep], inputs=list(sys.input_labels), outputs=list(outputs))


@lru_cache(maxsize=4)
def level_flight(limits: bool = True, ideal_sensors: bool = False) -> LevelFlight:
    """The scenario (built once per process per option)."""
    return LevelFlight(limits=limits, ideal_sensors=ideal_sensors)
