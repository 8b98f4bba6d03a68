"""A scenario as a composition: aircraft, environment, sensors, flight control computer, law, definition.

One frame of :class:`models.simulation.FrameModel` (50 Hz by default), from the plant state at the
frame start:

* **environment**: the ground height below the CG and the mean wind at the CG height above ground
  (both from the scenario definition), plus Dryden gusts
  (:func:`models.environment.turbulence.dryden_step`, exactly discretised filters, advanced one frame,
  time scales from the airspeed in the mean wind);
* **aircraft** (any object of the aircraft interface, :mod:`models.aircraft`; a scenario takes it as
  an argument, docs/models/aircraft-interface.md): its outputs at the frame start; the wind, the
  ground height and the commands are then held while RK4 integrates its states over the frame's
  sub-steps;
* **sensors**: the true value of every channel the law reads (:func:`true_measurements`), sampled by
  :func:`models.sensors.sample` (noise from the disturbance input, bias, quantisation; bypassed with
  ``ideal_sensors``) and delayed by ``fcc_delay_frames`` whole frames (:func:`models.sensors.delay`);
* **flight control computer and law**: ``law.step(inputs, states, p, dt) -> (commands, next states,
  signals)``, ``inputs`` the delayed measurements by channel and the scenario's commands by name; a
  law with ``for_aircraft(aircraft)`` is first bound to the composition's aircraft;
* **scenario definition** (a :class:`Scenario`): parameters (trim condition, command and wind
  profiles), ground height, mean wind, commands, latched states (e.g. the touchdown) with a plant
  freeze, the logged signals by name. Trim and duration belong to the scenario's own class.

Discrete state: turbulence filters, sensor buffer, law states, time [s], the scenario's latches.
:meth:`Composition.linear_plant` and :meth:`Composition.linear_controller` linearise the same
composition into plant and controller with named signals, the parts of a ``criteria.types.LinearLoop``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Protocol

import casadi as ca
import control
import numpy as np

from models import sensors
from models.aircraft import Aircraft, check_aircraft, check_controls
from models.environment.ils import glide_slope_deviation, localiser_deviation
from models.environment.radio_altimeter import radio_height
from models.environment.turbulence import N_NOISE as N_TURB_NOISE
from models.environment.turbulence import N_STATES as N_TURB
from models.environment.turbulence import dryden_step
from models.linearize import linearize
from models.parameters import ParameterSet
from models.rigid_body import dcm_body_to_runway
from models.simulation import FrameModel, Simulator
from models.trim import SymbolicModel, TrimPoint

__all__ = ["Composition", "Frame", "Scenario", "true_measurements"]

_FROM_OUTPUTS = ("Vcas", "Vtas", "Vgnd", "nx", "ny", "nz", "gamma", "chi", "alpha", "h_dot", "thrust1", "thrust2")
_FROM_STATES = ("p", "q", "r", "phi", "theta", "psi")


def true_measurements(xc: Mapping[str, ca.SX], out: Mapping[str, ca.SX], p: Mapping[str, ca.SX],
                      channels: Sequence[str]) -> dict[str, ca.SX]:
    """True values of the sensor ``channels`` (:data:`models.sensors.CHANNEL_NAMES`, in that order) from
    the aircraft's states and outputs by name: air and inertial data, ILS deviations at the ILS
    antenna, radio height at its antenna, barometric height as the CG height above the threshold."""
    special = {"gs_dev": lambda: glide_slope_deviation(out["x_ils"], out["y_ils"], out["h_ils"], p),
               "loc_dev": lambda: localiser_deviation(out["x_ils"], out["y_ils"], p),
               "h_radio": lambda: radio_height(out["x_ra"], out["h_ra"], p), "h_baro": lambda: xc["h"]}
    true = {}
    for n in channels:
        true[n] = out[n] if n in _FROM_OUTPUTS else xc[n] if n in _FROM_STATES else special[n]()
    return true


@dataclass(frozen=True)
class Frame:
    """The symbols of one frame a scenario's signals are built from: time ``t`` [s], aircraft states
    ``xc`` and outputs ``out`` by name, the true channels ``true``, the delayed measurements
    ``measured``, the scenario's ``commands``, the law's commands ``cmd`` (by the aircraft's input
    names), the ``wind`` (3, runway frame, z down) [m/s], the law's ``law_signals`` and the next
    latches ``latches`` with the scenario's ``extra`` signals."""

    t: ca.SX
    xc: dict[str, ca.SX]
    out: dict[str, ca.SX]
    true: dict[str, ca.SX]
    measured: dict[str, ca.SX]
    commands: dict[str, ca.SX]
    cmd: dict[str, ca.SX]
    wind: ca.SX
    law_signals: dict[str, ca.SX]
    latches: ca.SX
    extra: dict[str, ca.SX]


class Scenario(Protocol):
    """A scenario definition (see the module doc)."""

    PARAMETERS: ParameterSet
    LATCH_NAMES: tuple[str, ...]  # latched discrete states, after the time
    FROZEN_LATCH: str | None  # the latch that, once set, freezes the plant (None: never)
    TRUE_CHANNELS: tuple[str, ...]  # true channels computed every frame (those the law reads among them)

    def ground_height(self, xc: Mapping[str, ca.SX], p: Mapping[str, ca.SX]) -> ca.SX | float:
        """Height of the surface below the CG above the threshold [m]."""

    def mean_wind(self, h_agl: ca.SX, p: Mapping[str, ca.SX], t: ca.SX | float) -> tuple:
        """Mean air-mass velocity (w_x, w_y) [m/s], runway frame, at height h_agl [m] above ground and time t [s]."""

    def commands(self, t: ca.SX | float, p: Mapping[str, ca.SX], dt: float) -> dict[str, ca.SX]:
        """The scenario's commands to the law (references) by name at time t [s]."""

    def latches(self, xc: Mapping[str, ca.SX], latch: Mapping[str, ca.SX], out: Mapping[str, ca.SX], t: ca.SX,
                p: Mapping[str, ca.SX], dt: float) -> tuple[ca.SX, dict[str, ca.SX]]:
        """(next latches, extra signals) at this frame."""

    def signals(self, f: Frame) -> dict[str, ca.SX]:
        """The signals that may be logged, by name."""


class Composition:
    """Aircraft + environment + sensors + FCC + ``law`` + ``scenario`` as one frame model (module doc).

    ``aircraft``: an aircraft (:mod:`models.aircraft`, both parts of the interface checked); ``law``: a
    module or object with ``PARAMETERS``, ``STATE_NAMES``, ``MEASUREMENTS`` (the channels it reads; only
    these are sampled and buffered) and ``step`` (module doc; its continuous form is given to
    :meth:`linear_controller`), bound to the aircraft first where it has ``for_aircraft``;
    ``environment``: the environment's parameters; ``ground_effect``, ``limits`` (actuator limits and
    throttle backlash) select the aircraft's options; ``ideal_sensors`` bypasses noise, bias and
    quantisation (the delay stays)."""

    def __init__(self, aircraft: Aircraft, environment: ParameterSet, scenario: Scenario, law, *,
                 dt: float = 0.02, n_sub: int = 2, ground_effect: bool = True, limits: bool = True,
                 ideal_sensors: bool = False):
        check_aircraft(aircraft)
        check_controls(aircraft)
        if hasattr(law, "for_aircraft"):
            law = law.for_aircraft(aircraft)
        self.aircraft, self.scenario, self.law, self.dt = aircraft, scenario, law, dt
        self.parameters = (aircraft.PARAMETERS + environment + sensors.SENSOR_PARAMETERS + scenario.PARAMETERS
                           + law.PARAMETERS)
        self.measurements = tuple(law.MEASUREMENTS)
        self.nxc, self.n_law = len(aircraft.STATE_NAMES), len(law.STATE_NAMES)
        self.n_buf = sensors.MAX_DELAY_FRAMES * len(self.measurements)
        self.n_noise = N_TURB_NOISE + len(sensors.NOISY_CHANNELS)
        self.ground_effect, self.limits, self.ideal_sensors = ground_effect, limits, ideal_sensors
        self._ac = aircraft.aircraft_function(ground_effect=ground_effect, backlash=limits, limits=limits)
        self._simulators: dict[tuple, Simulator] = {}
        self._linear_forms: dict[object, object] = {}  # built once: the law's Jacobians, the sensed model
        self.frame_model = self._build(n_sub)

    # ---- layout of the discrete state
    @property
    def xd_slices(self) -> dict[str, slice]:
        """Where each block sits in the discrete state: turbulence, buffer, law (``controller``), time, latches."""
        a = N_TURB
        b = a + self.n_buf
        c = b + self.n_law
        return {"turbulence": slice(0, a), "buffer": slice(a, b), "controller": slice(b, c),
                "time": slice(c, c + 1), "latches": slice(c + 1, c + 1 + len(self.scenario.LATCH_NAMES))}

    def aircraft_p(self, p: Mapping[str, ca.SX]) -> ca.SX:
        """The aircraft's parameter vector (its ``PARAMETERS`` order) from symbols by name."""
        return ca.vertcat(*[p[n] for n in self.aircraft.PARAMETERS.names])

    def states(self, xc: ca.SX) -> dict[str, ca.SX]:
        """The aircraft's states by name."""
        return dict(zip(self.aircraft.STATE_NAMES, ca.vertsplit(xc)))

    def environment(self, xc: ca.SX, z_turb: ca.SX, noise: ca.SX, p: Mapping[str, ca.SX], t: ca.SX | float):
        """Wind (3, runway frame, z down) at the frame start (time t [s]), next turbulence state, ground
        height, aircraft outputs by name."""
        s = self.states(xc)
        h_ground = self.scenario.ground_height(s, p)
        h_agl = s["h"] - h_ground
        wx, wy = self.scenario.mean_wind(h_agl, p, t)
        C_rb = dcm_body_to_runway(s["phi"], s["theta"], s["psi"])
        v_r = C_rb @ xc[0:3]
        v_air = ca.norm_2(v_r - ca.vertcat(wx, wy, 0.0))  # airspeed in the mean wind (Dryden scale)
        z_next, (ug, vg, wg) = dryden_step(z_turb, noise, h_agl, v_air, p, self.dt)
        wind = ca.vertcat(wx + ug, wy + vg, -wg)
        _, y = self._ac(xc, ca.DM.zeros(len(self.aircraft.INPUT_NAMES)), wind, self.aircraft_p(p), h_ground)
        return wind, z_next, h_ground, dict(zip(self.aircraft.OUTPUT_NAMES, ca.vertsplit(y)))

    def sampled(self, true: Mapping[str, ca.SX], noise: ca.SX, p: Mapping[str, ca.SX]) -> ca.SX:
        """The law's channels as sampled (true values with ``ideal_sensors``)."""
        if self.ideal_sensors:
            return ca.vertcat(*[true[n] for n in self.measurements])
        return sensors.sample(true, noise, p, self.measurements)

    def _true(self, xc: ca.SX, out: Mapping[str, ca.SX], p: Mapping[str, ca.SX]) -> dict[str, ca.SX]:
        channels = (*self.scenario.TRUE_CHANNELS, *(n for n in self.measurements if n not in self.scenario.TRUE_CHANNELS))
        return true_measurements(self.states(xc), out, p, channels)

    def _build(self, n_sub: int) -> FrameModel:
        ac, sc = self.aircraft, self.scenario
        nxd = N_TURB + self.n_buf + self.n_law + 1 + len(sc.LATCH_NAMES)
        xc, xd = ca.SX.sym("xc", self.nxc), ca.SX.sym("xd", nxd)
        d = ca.SX.sym("d", self.n_noise)
        p_vec, p = self.parameters.symbols()
        s = self.xd_slices

        t = xd[s["time"]][0]
        wind, z_next, h_ground, out = self.environment(xc, xd[s["turbulence"]], d[:N_TURB_NOISE], p, t)
        true = self._true(xc, out, p)
        seen, buf_next = sensors.delay(self.sampled(true, d[N_TURB_NOISE:], p), xd[s["buffer"]], p["fcc_delay_frames"])
        measured = dict(zip(self.measurements, ca.vertsplit(seen)))
        commands = sc.commands(t, p, self.dt)
        cmd, law_next, law_signals = self.law.step({**measured, **commands}, xd[s["controller"]], p, self.dt)
        latch = dict(zip(sc.LATCH_NAMES, ca.vertsplit(xd[s["latches"]])))
        latch_next, extra = sc.latches(self.states(xc), latch, out, t, p, self.dt)
        frozen = sc.LATCH_NAMES.index(sc.FROZEN_LATCH) if sc.FROZEN_LATCH else None
        freeze = 1.0 if frozen is None else 1.0 - latch_next[frozen]

        xd_next = ca.vertcat(z_next, buf_next, law_next, t + self.dt, latch_next)
        u_plant = ca.vertcat(cmd, wind, h_ground, freeze)
        frame = Frame(t, self.states(xc), out, true, measured, commands, dict(zip(ac.INPUT_NAMES, ca.vertsplit(cmd))),
                      wind, law_signals, latch_next, extra)
        signals = sc.signals(frame)
        discrete = ca.Function("fcc", [xc, xd, d, p_vec], [xd_next, u_plant, ca.vertcat(*signals.values())])

        n_u = len(ac.INPUT_NAMES)
        u = ca.SX.sym("u", n_u + 5)
        xdot, _ = self._ac(xc, u[0:n_u], u[n_u:n_u + 3], self.aircraft_p(p), u[n_u + 3])
        plant = ca.Function("plant", [xc, u, p_vec], [u[n_u + 4] * xdot])
        return FrameModel(plant, discrete, tuple(signals), dt=self.dt, n_sub=n_sub,
                          frozen_state=None if frozen is None else s["latches"].start + frozen)

    def simulator(self, log: Sequence[str], n_frames: int, cache_dir=None, **kw) -> Simulator:
        """The compiled batch simulator (built once per process per logged signals, frames, cache and options)."""
        key = (tuple(log), int(n_frames), str(cache_dir), tuple(sorted(kw.items())))
        if key not in self._simulators:
            self._simulators[key] = Simulator(self.frame_model, log, n_frames, cache_dir=cache_dir, **kw)
        return self._simulators[key]

    def initial_discrete(self, turbulence: np.ndarray, readings: np.ndarray, law: np.ndarray,
                         latches: np.ndarray) -> np.ndarray:
        """The discrete state (nxd, N) at engagement: turbulence filters, a sensor buffer full of the
        sampled ``readings``, the law's states, time 0, the latches."""
        law = np.asarray(law, dtype=float)
        return np.concatenate([turbulence, sensors.initial_buffer(readings), law, np.zeros((1, *law.shape[1:])),
                               latches], axis=0)

    # ---- linearisation
    def sensed_model(self) -> SymbolicModel:
        """The aircraft in the scenario's mean wind over its ground (time 0; p: all parameters), actuator
        limits and backlash off, with the true values of the law's channels as outputs named
        ``sensed_<channel>`` (a symbolic model's outputs may not share names with its states; built once)."""
        if "sensed" in self._linear_forms:
            return self._linear_forms["sensed"]
        ac = self.aircraft
        x, u, d = ca.SX.sym("x", self.nxc), ca.SX.sym("u", len(ac.INPUT_NAMES)), ca.SX.sym("d", 0)
        p_vec, p = self.parameters.symbols()
        s = self.states(x)
        h_ground = self.scenario.ground_height(s, p)
        wx, wy = self.scenario.mean_wind(s["h"] - h_ground, p, 0.0)
        rhs = ac.aircraft_function(ground_effect=self.ground_effect, backlash=False, limits=False)
        xdot, y = rhs(x, u, ca.vertcat(wx, wy, 0.0), self.aircraft_p(p), h_ground)
        true = true_measurements(s, dict(zip(ac.OUTPUT_NAMES, ca.vertsplit(y))), p, self.measurements)
        f = ca.Function("sensed", [x, u, d, p_vec], [xdot, ca.vertcat(*true.values())])
        model = SymbolicModel(f, ac.STATE_NAMES, ac.INPUT_NAMES, tuple(f"sensed_{n}" for n in self.measurements))
        self._linear_forms["sensed"] = model
        return model

    def linear_plant(self, xc: np.ndarray, u: np.ndarray, p_vec: np.ndarray, *, dropped: Sequence[str] = (),
                     pade_order: int = 1, hold_frames: float = 0.5) -> control.StateSpace:
        """The aircraft with actuators and sensors linearised at states ``xc`` and commands ``u`` (limits,
        backlash, noise, bias and quantisation off): inputs the commands, outputs the true channels
        named as the channels; Pade approximations of order ``pade_order`` of the hold's
        ``hold_frames`` frames on every command and of the transport delay of ``fcc_delay_frames``
        frames on every output; the ``dropped`` states must influence nothing else."""
        model = self.sensed_model()
        xdot, y0 = (np.array(v, dtype=float).ravel() for v in model.function(xc, u, np.zeros(0), p_vec))
        point = TrimPoint(np.asarray(xc, dtype=float), np.asarray(u, dtype=float), np.zeros(0), p_vec, y0, xdot, model)
        hold = linearize(model, point, delay=hold_frames * self.dt, pade_order=pade_order, name="aircraft")
        frames = dict(zip(self.parameters.names, p_vec))["fcc_delay_frames"]
        return _delayed_outputs(_drop_states(hold, dropped, outputs=self.measurements), frames * self.dt, pade_order)

    def linear_controller(self, law: Callable, states: Sequence[str], readings: np.ndarray, xa: np.ndarray,
                          p_vec: np.ndarray) -> control.StateSpace:
        """The continuous-time law ``law(inputs, xa, p) -> (xa_dot, commands)`` linearised at the law's
        states ``xa`` (``law.STATE_NAMES``; the first ``len(states)``, named ``states``, are its
        continuous states and ``xa_dot`` their derivative, the others are held) with the channels at
        ``readings`` (true values, :attr:`measurements` order) and the scenario's commands at time 0,
        which are its extra inputs. The Jacobians are built once per law and states."""
        key = (law, tuple(states))
        if key not in self._linear_forms:
            p_sym, p = self.parameters.symbols()
            at_start = self.scenario.commands(0.0, p, self.dt)
            m, r = ca.SX.sym("m", len(self.measurements)), ca.SX.sym("ref", len(at_start))
            x, n = ca.SX.sym("xa", self.n_law), len(states)
            s_dot, cmd = law({**dict(zip(self.measurements, ca.vertsplit(m))), **dict(zip(at_start, ca.vertsplit(r)))},
                             x, p)
            w, s = ca.vertcat(m, r), x[:n]
            jac = ca.Function("law_jacobian", [x, w, p_sym], [ca.jacobian(s_dot, s), ca.jacobian(s_dot, w),
                                                              ca.jacobian(cmd, s), ca.jacobian(cmd, w)])
            refs = ca.Function("commands", [p_sym], [ca.vertcat(*at_start.values(), 0.0)])
            self._linear_forms[key] = jac, refs, tuple(at_start)
        jac, refs, names = self._linear_forms[key]
        w0 = np.concatenate([readings, np.array(refs(p_vec), dtype=float).ravel()[:len(names)]])
        A, B, C, D = (np.array(v, dtype=float) for v in jac(xa, w0, p_vec))
        return control.ss(A, B, C, D, name="fcc", states=list(states), inputs=[*self.measurements, *names],
                          outputs=list(self.aircraft.INPUT_NAMES))

    def readings(self, xc: np.ndarray, p_vec: np.ndarray) -> np.ndarray:
        """True values of the law's channels at aircraft states ``xc`` (time 0, no gusts)."""
        model = self.sensed_model()
        return np.array(model.function(xc, np.zeros(len(self.aircraft.INPUT_NAMES)), np.zeros(0), p_vec)[1]).ravel()


def _delayed_outputs(sys: control.StateSpace, delay: float, order: int) -> control.StateSpace:
    """``sys`` with a Pade approximation of ``order`` of the transport ``delay`` [s] on every output (same names)."""
    if delay <= 0.0:
        return sys
    one = control.tf2ss(*control.pade(delay, order))
    n_y = sys.noutputs
    Ad, Bd, Cd, Dd = (np.kron(np.eye(n_y), np.asarray(m)) for m in (one.A, one.B, one.C, one.D))
    A, B, C, D = np.asarray(sys.A), np.asarray(sys.B), np.asarray(sys.C), np.asarray(sys.D)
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
