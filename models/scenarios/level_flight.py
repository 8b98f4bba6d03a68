"""Level flight with command steps or a crosswind step: an aircraft + wind + sensors + 50 Hz FCC + SCA law.

A composition (:mod:`models.scenarios.composition`; one frame, :class:`models.simulation.FrameModel`):

* **aircraft**: an argument (the interface of :mod:`models.aircraft`, the RCAM by default), its
  ``aircraft_function`` without ground effect (for the RCAM at 1000 ft, exp(-k h / b) < 1e-20), with
  actuator limits and throttle backlash unless ``limits=False``; trimmed by its ``trim_flight``;
* **environment**: a crosswind step ``wind_step_y`` [m/s, runway y] at ``wind_step_t`` (the mean
  wind), plus Dryden turbulence (:func:`models.environment.turbulence.dryden_step`) driven by the
  disturbance input (none when it is zero and the filters start at rest);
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

from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property, lru_cache

import casadi as ca
import control
import numpy as np

from models import sensors
from models.aircraft import Aircraft, find_aircraft, input_vector
from models.environment.turbulence import N_NOISE as N_TURB_NOISE
from models.environment.turbulence import N_STATES as N_TURB
from models.environment.turbulence import TURBULENCE_PARAMETERS
from models.environment.units import FT
from models.environment.wind import WIND_PARAMETERS
from models.laws import sca
from models.laws.frame import frame_step
from models.montecarlo import sample_generator
from models.parameters import Parameter, ParameterSet
from models.scenarios.composition import Composition, Frame, true_measurements
from models.trim import TrimPoint

__all__ = ["SCENARIO_PARAMETERS", "SPEED_HOLD_PARAMETERS", "MEASUREMENTS", "SpeedHoldSCA",
           "LevelFlight", "level_flight"]

_SC = "scenario definition (thesis Table 5.1: level flight at 1000 ft; steps at t_s = 1 s)"
_ENG = "computed from the trim (engagement), not a user setting"
_AT = "assumption: stand-in speed hold (project choice; the SCA set-up does not tune it)"
SCENARIO_PARAMETERS = ParameterSet([
    Parameter("trim_Vcas", 70.0, "m/s", "known", "docs/autoland-setups.md: 70 m/s CAS", 50.0, 120.0,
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
])
SPEED_HOLD_PARAMETERS = ParameterSet([
    Parameter("at_K_V", 0.01, "rad/(m/s)", "known", _AT, 0.0, 1.0, "throttle per Vcas error"),
    Parameter("at_K_Vi", 0.002, "rad/(m s)", "known", _AT, 0.0, 1.0, "throttle per integral of the Vcas error"),
])

_TURBULENCE_PARAMETERS = TURBULENCE_PARAMETERS + ParameterSet(
    [WIND_PARAMETERS[n] for n in ("wind_head_20ft", "wind_cross_20ft")])  # the mean wind sets the Dryden intensity
TURBULENCE_STREAM = 1  # disturbance stream of the turbulence noise (as the landing's)
MEASUREMENTS = (*sca.MEASUREMENTS, "Vcas")  # channels the FCC reads
FCC_STATES = (*sca.STATE_NAMES, "int_Vcas")
_DROPPED = ("x", "y")  # runway position: nothing in level flight depends on it


@dataclass
class Trim:
    """The trim of one case: the aircraft's :class:`~models.trim.TrimPoint` and the case's parameter vector."""

    point: TrimPoint
    p_aircraft: np.ndarray

    @cached_property
    def readings(self) -> np.ndarray:
        """True values of :data:`MEASUREMENTS` at the trim (SI, rad)."""
        model = self.point.model
        states = dict(zip(model.states, self.point.x))
        vals = true_measurements(states, dict(zip(model.outputs, self.point.y)), {}, MEASUREMENTS)
        return np.array([float(vals[n]) for n in MEASUREMENTS])


def __getattr__(name: str):
    if name == "COMMANDS":  # the default aircraft's inputs (RCAM: dA_c, dT_c, dR_c, dth1_c, dth2_c [rad])
        return tuple(find_aircraft().INPUT_NAMES)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def references(t, p: Mapping[str, ca.SX], dt: float, G: float) -> dict[str, ca.SX]:
    """Commanded bank, pitch attitude and heading [rad] at time t [s] (steps at ``cmd_t``; the heading
    follows the coordinated-turn ramp G tan(cmd_phi) / trim_Vtas from then on, G [m/s^2] the
    aircraft's gravity)."""
    on = t >= p["cmd_t"] - 0.5 * dt  # frame instants carry rounding: the step acts at the frame of cmd_t
    since = ca.fmax(t - p["cmd_t"], 0.0)
    rate = G * ca.tan(p["cmd_phi"]) / p["trim_Vtas"]
    return {"phi_ref": ca.if_else(on, p["cmd_phi"], 0.0),
            "theta_ref": p["trim_theta"] + ca.if_else(on, p["cmd_theta"], 0.0),
            "psi_ref": ca.if_else(on, p["cmd_psi"] + rate * since, 0.0)}


def fcc_law(m: Mapping[str, ca.SX], ref: Mapping[str, ca.SX], s: ca.SX, p: Mapping[str, ca.SX], aircraft: Aircraft):
    """(state derivative, the aircraft's commands, signals) of the flight control computer (SCA + speed hold)."""
    s_dot, surfaces, signals = sca.law(m, ref, s[: len(sca.STATE_NAMES)], p, aircraft)
    e_v = p["trim_Vcas"] - m["Vcas"]
    dth_c = p["trim_dth"] + p["at_K_V"] * e_v + p["at_K_Vi"] * s[len(sca.STATE_NAMES)]
    return ca.vertcat(s_dot, e_v), input_vector(aircraft, surfaces, dth_c), signals


class SpeedHoldSCA:
    """The FCC's law of this scenario for ``aircraft`` as a composition's law: the SCA and the speed hold,
    inputs the channels and the references by name, run by :func:`models.laws.frame.frame_step`."""

    STATE_NAMES = FCC_STATES
    MEASUREMENTS = MEASUREMENTS

    def __init__(self, aircraft: Aircraft):
        self.aircraft = aircraft
        self.PARAMETERS = sca.parameters(aircraft) + SPEED_HOLD_PARAMETERS

    def step(self, inputs: Mapping[str, ca.SX], s: ca.SX, p: Mapping[str, ca.SX], dt: float):
        """(commands, next states, signals) of one frame."""
        s_next, cmd, signals = frame_step(lambda i, z: fcc_law(i, i, z, p, self.aircraft), inputs, s, dt)
        return cmd, s_next, signals

    def law(self, inputs: Mapping[str, ca.SX], s: ca.SX, p: Mapping[str, ca.SX]) -> tuple[ca.SX, ca.SX]:
        """(state derivative, commands) of the continuous law."""
        return fcc_law(inputs, inputs, s, p, self.aircraft)[:2]


class LevelFlight(Composition):
    """The level-flight scenario (module doc), a composition with this class as the scenario definition;
    ``aircraft`` an aircraft of :mod:`models.aircraft` or a plug-in name (None: the default),
    ``limits`` switches the actuator limits, ``ideal_sensors`` bypasses noise, bias and quantisation."""

    PARAMETERS = SCENARIO_PARAMETERS
    LATCH_NAMES = ()
    FROZEN_LATCH = None
    TRUE_CHANNELS = ()

    def __init__(self, *, aircraft: Aircraft | str | None = None, dt: float = 0.02, n_sub: int = 2,
                 limits: bool = True, ideal_sensors: bool = False):
        self._trims: dict[tuple, Trim] = {}
        self._plants: dict[tuple, control.StateSpace] = {}
        ac = find_aircraft(aircraft)
        super().__init__(ac, _TURBULENCE_PARAMETERS, self, SpeedHoldSCA(ac), dt=dt, n_sub=n_sub,
                         ground_effect=False, limits=limits, ideal_sensors=ideal_sensors)

    # ---- the scenario definition
    def ground_height(self, xc: Mapping[str, ca.SX], p: Mapping[str, ca.SX]) -> float:
        """Far from any ground (the ground effect is off): 0."""
        return 0.0

    def mean_wind(self, h_agl: ca.SX, p: Mapping[str, ca.SX], t: ca.SX | float) -> tuple:
        """The crosswind step ``wind_step_y`` at ``wind_step_t`` [m/s, runway y]."""
        return 0.0, ca.if_else(t >= p["wind_step_t"] - 0.5 * self.dt, p["wind_step_y"], 0.0)

    def commands(self, t: ca.SX | float, p: Mapping[str, ca.SX], dt: float) -> dict[str, ca.SX]:
        """The references (:func:`references`)."""
        return references(t, p, dt, self.aircraft.GRAVITY)

    def latches(self, xc, latch, out, t, p, dt) -> tuple[ca.SX, dict[str, ca.SX]]:
        """None."""
        return ca.SX(0, 1), {}

    def signals(self, f: Frame) -> dict[str, ca.SX]:
        """Aircraft states, air data, the heading rate, measurements, references, commands, wind, the law's signals."""
        x = f.xc
        return {"t": f.t, **x, **{n: f.out[n] for n in ("Vtas", "Vcas", "alpha", "beta", "ny", "nz", "h_dot")},
                "psi_dot": (x["q"] * ca.sin(x["phi"]) + x["r"] * ca.cos(x["phi"])) / ca.cos(x["theta"]),
                **{f"meas_{n}": v for n, v in f.measured.items()}, **f.commands, **f.cmd,
                "wind_x": f.wind[0], "wind_y": f.wind[1], "wind_z": f.wind[2], **f.law_signals}

    # ---- trim and parameters of a case
    def trim(self, case: Mapping[str, float]) -> Trim:
        """Steady level flight of the case (aircraft parameters by name; scenario ones ``trim_Vcas``,
        ``h_trim`` read too), cached per case."""
        key = tuple(sorted(case.items()))
        if key not in self._trims:
            aircraft = self.aircraft
            ac = {k: v for k, v in case.items() if k in aircraft.PARAMETERS}
            scen = {q.name: case.get(q.name, q.nominal) for q in SCENARIO_PARAMETERS}
            _, point = aircraft.trim_flight(scen["trim_Vcas"], 0.0, scen["h_trim"], cas=True, params=ac,
                                            ground_effect=False)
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
        engage = sca.engagement_parameters(tr.point.x, tr.p_aircraft, tunables, self.aircraft)
        values = {**case, **tunables, **(scenario or {}), **engage, "trim_theta": v["theta"],
                  "trim_dth": v[self.aircraft.ENGINE_COMMANDS[0]], "trim_Vtas": v["Vtas"]}
        return self.parameters.vector(values)

    def initial_state(self, trim: Trim, p_vec: np.ndarray, turbulence: np.ndarray | None = None) -> np.ndarray:
        """Frame-model state at engagement: the trim, the turbulence filters (``turbulence``, 5 scaled
        states, or still air), a sensor buffer full of the trim's readings, the law at rest
        (:func:`models.laws.sca.initial_state`), time 0."""
        v = trim.point.values()
        p = dict(zip(self.parameters.names, p_vec))
        readings = trim.readings
        if not self.ideal_sensors:
            readings = np.array(_sample_function()(readings, np.zeros(len(sensors.NOISY_CHANNELS)),
                                                   [p[n] for n in sensors.SENSOR_PARAMETERS.names])).ravel()
        law0 = np.concatenate([sca.initial_state(v["alpha"], v["theta"], v["gamma"]), [0.0]])
        z0 = np.zeros(N_TURB) if turbulence is None else np.asarray(turbulence, dtype=float)
        return np.concatenate([trim.point.x, self.initial_discrete(z0, readings, law0, np.zeros(0))])

    def disturbances(self, n_frames: int, seed: int | None) -> np.ndarray:
        """Unit normal inputs (1, n_frames, nd): turbulence noise from stream 1 of sample (seed, 0)
        (:func:`models.montecarlo.sample_generator`; None: none) and no sensor noise."""
        d = np.zeros((1, n_frames, self.frame_model.sizes["nd"]))
        if seed is not None:
            d[0, :, :N_TURB_NOISE] = sample_generator(seed, 0, TURBULENCE_STREAM).standard_normal((n_frames, N_TURB_NOISE))
        return d

    # ---- linearisation
    def linear_loop(self, case: Mapping[str, float], tunables: Mapping[str, float], *,
                    pade_order: int = 1, hold_frames: float = 0.5) -> tuple[control.StateSpace, control.StateSpace]:
        """(plant, controller) of the closed loop linearised at the case's trim, connected by signal names
        with a positive interconnection (the convention of ``criteria.types.LinearLoop``).

        Plant (:meth:`~models.scenarios.composition.Composition.linear_plant`): aircraft with actuators
        (limits, backlash off), outputs the true measurements named as the channels (``p``, ``q``,
        ``r``, ``phi``, ``theta``, ``psi``, ``Vtas``, ``Vcas``, ``alpha``, ``ny``, ...), inputs the
        commands (``dA_c``, ``dT_c``, ``dR_c``, ``dth1_c``, ``dth2_c``). Pade approximations of order
        ``pade_order``: on every command, the hold's ``hold_frames`` frames (the zero-order hold delays
        by half a frame; the law's midpoint rule adds none, see :mod:`models.laws.frame`); on every
        sensor output, the transport delay of ``fcc_delay_frames`` frames (not on the commands: a
        reference would then be delayed too). Controller: the FCC law (continuous form) with the
        references as extra inputs. Noise, bias, quantisation, backlash and limits do not enter (their
        Jacobians are zero or undefined). The default first-order Pade keeps the loop's eigenvectors
        well conditioned (higher orders repeat near-identical blocks in 19 channels); margins and the
        step responses of the tests move by less than 0.15 dB and 1e-4 of the peak between orders 1
        and 3. The plant is cached per case.
        """
        p_vec = self.parameter_vector(case, tunables)
        tr = self.trim(case)
        key = (tuple(sorted(case.items())), pade_order, hold_frames)
        if key not in self._plants:  # the plant depends on the case only
            self._plants[key] = self.linear_plant(tr.point.x, tr.point.u, p_vec, dropped=_DROPPED,
                                                  pade_order=pade_order, hold_frames=hold_frames)
        v = tr.point.values()
        s0 = np.concatenate([sca.initial_state(v["alpha"], v["theta"], v["gamma"]), [0.0]])
        return self._plants[key], self.linear_controller(self.law.law, FCC_STATES, tr.readings, s0, p_vec)


@lru_cache(maxsize=1)
def _sample_function() -> ca.Function:
    true = ca.SX.sym("true", len(MEASUREMENTS))
    noise = ca.SX.sym("noise", len(sensors.NOISY_CHANNELS))
    p_vec, p = sensors.SENSOR_PARAMETERS.symbols()
    return ca.Function("sample", [true, noise, p_vec],
                       [sensors.sample(dict(zip(MEASUREMENTS, ca.vertsplit(true))), noise, p, MEASUREMENTS)])


@lru_cache(maxsize=4)
def level_flight(limits: bool = True, ideal_sensors: bool = False, aircraft: str | None = None) -> LevelFlight:
    """The scenario of ``aircraft`` (a plug-in name, None: the default), built once per process per option."""
    return LevelFlight(aircraft=aircraft, limits=limits, ideal_sensors=ideal_sensors)
