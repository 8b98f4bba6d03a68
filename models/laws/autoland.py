"""The autoland controller: SCA inner loops, TECS, glide slope, flare, retard and localiser track.

Architecture of thesis Fig. 6.3: guidance (:mod:`models.laws.glideslope`, :mod:`models.laws.flare`,
:mod:`models.laws.localiser`) -> speed and path tracking (:mod:`models.laws.tecs`) -> stability and
command augmentation (:mod:`models.laws.sca`) -> surfaces; thrust through TECS's inverse thrust map
and backlash compensation. The continuous-time parts run through :func:`models.laws.frame.frame_step`
at the computer's frame; the discrete parts are:

* **mode logic**, latched per landing with ``if_else`` (one compiled step runs the whole landing):
  glide slope track from the start (the landings start on the beam), flare below ``fl_H_flare``
  radio height (the runway-relative sink-rate filter is reset then), retard below ``fl_H_retard``;
  in the flare TECS's pitch integrator and the mean approach pitch hold, TECS's thrust channel follows
  the flare's sink-rate error (as a path error) and the speed, until the retard commands idle;
* **engagement**: at the first frame the commands are the trim's surfaces and throttle, and the NDI's
  offsets (the SCA's ``ndi_offset_*``, here controller states) take the difference to the law's
  output, so the law engages incrementally on the trim (thesis Sec. 5.3);
* **pitch-rate ramp** of the flare (``fl_theta_ramp``) on the pitch reference;
* **command steps** of the TECS set-up (:data:`STEP_PARAMETERS`, off by default): with the glide slope
  mode off TECS holds the nominal glide path angle (gamma_e = -theta_GS + step - h' / Vgnd), and the path
  and speed commands step at ``ap_step_t`` after engagement; so does the glide slope set-up's offset of
  the glide-path reference (``gs_ref_offset``, :mod:`models.laws.glideslope`).

It is a controller for :class:`models.scenarios.landing.LandingModel` (``PARAMETERS``, ``STATE_NAMES``,
``MEASUREMENTS``, ``step``, ``initial_state``) for any aircraft of the interface (:mod:`models.aircraft`):
the functions take it as ``aircraft`` (None: :data:`models.aircraft.DEFAULT_AIRCRAFT`), and
:func:`for_aircraft` binds them to one (:class:`Autoland`, what a composition runs; the module's own
``PARAMETERS`` are the default aircraft's).
:func:`models.scenarios.landing.autoland_landing_model` builds the landing with it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np

from models.aircraft import Aircraft, find_aircraft, input_vector, surface_commands
from models.laws import flare, glideslope, localiser, sca, tecs
from models.laws.frame import frame_step
from models.parameters import Parameter, ParameterSet

__all__ = ["STATE_NAMES", "CONTINUOUS_STATES", "DISCRETE_STATES", "MEASUREMENTS", "NO_STEP_T", "law",
           "step", "initial_state", "parameters", "Autoland", "for_aircraft"]

_OFFSETS = ("ndi_offset_dA", "ndi_offset_dT", "ndi_offset_dR")
NO_STEP_T = 1.0e6
"""``ap_step_t`` [s] of an approach without command steps (the parameter's default and upper bound)."""
_SC = "scenario definition of the TECS set-up (docs/autoland-setups.md, Table 6.3: path and speed steps)"
STEP_PARAMETERS = ParameterSet([
    Parameter("ap_gs_engaged", 1.0, "1", "known", _SC, 0.0, 1.0,
              "glide slope mode (1) or flight-path angle hold on the nominal glide path angle (0)"),
    Parameter("ap_step_t", NO_STEP_T, "s", "known", _SC, 0.0, NO_STEP_T,
              "time of the path, speed and glide-path offset command steps"),
    Parameter("ap_step_gamma", 0.0, "rad", "known", _SC, -0.1, 0.1, "flight-path angle command step (hold mode)"),
    Parameter("ap_step_V", 0.0, "m/s", "known", _SC, -20.0, 20.0, "calibrated airspeed command step"),
])
"""Command steps of the TECS set-up (off by default: the landing flies the glide slope at V_app)."""
CONTINUOUS_STATES = (*sca.STATE_NAMES, *tecs.STATE_NAMES, *glideslope.STATE_NAMES, *flare.STATE_NAMES)
DISCRETE_STATES = ("flare", "retard", "engaged", *_OFFSETS, "trim_dA", "trim_dT", "trim_dR", "trim_thr", "V_ref",
                   "trim_theta", "theta_ref_prev", "clock")
STATE_NAMES = (*CONTINUOUS_STATES, *DISCRETE_STATES)
"""Continuous law states, then modes [0/1], NDI offsets [rad], trim surfaces and throttle [rad], approach
speed [m/s, calibrated], trim pitch [rad], the last pitch reference [rad] and the time since engagement [s]."""
MEASUREMENTS = tuple(dict.fromkeys((*sca.MEASUREMENTS, "Vcas", "Vgnd", "nx", "nz", "gamma", "chi", "gs_dev",
                                    "loc_dev", "h_radio")))
"""Sensor channels the controller reads (:data:`models.sensors.CHANNEL_NAMES`)."""
_N_SCA, _N_TECS, _N_GS = len(sca.STATE_NAMES), len(tecs.STATE_NAMES), len(glideslope.STATE_NAMES)
_N_LAW = len(tecs.LAW_STATES)


@lru_cache(maxsize=8)
def parameters(aircraft: Aircraft | str | None = None) -> ParameterSet:
    """The controller's parameters for ``aircraft``: the SCA's without its engagement offsets (controller
    states here), TECS, glide slope, flare, localiser and the command steps."""
    own = ParameterSet([q for q in sca.parameters(aircraft) if q.name not in _OFFSETS])
    return own + tecs.PARAMETERS + glideslope.PARAMETERS + flare.PARAMETERS + localiser.PARAMETERS + STEP_PARAMETERS


def __getattr__(name: str):
    if name == "PARAMETERS":  # the default aircraft's table, found when first asked for
        return parameters()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def law(m: Mapping[str, ca.SX], s: ca.SX, d: Mapping[str, ca.SX], p: Mapping[str, ca.SX], dt: float,
        aircraft: Aircraft | str | None = None):
    """(continuous state derivative, commands (the aircraft's inputs), signals) with the discrete states
    ``d`` held."""
    ac = find_aircraft(aircraft)
    idle, full = ac.THROTTLE_LIMITS
    s_sca, s_tecs = s[:_N_SCA], s[_N_SCA:_N_SCA + _N_TECS]
    s_gs, s_fl = s[_N_SCA + _N_TECS:_N_SCA + _N_TECS + _N_GS], s[_N_SCA + _N_TECS + _N_GS:]
    in_flare = d["flare"]
    alpha_hat = s_sca[3] + m["theta"] - ca.asin(m["h_dot"] / m["Vtas"])  # the SCA's alpha filter (eq. 5.31)
    v_gnd = ca.fmax(m["Vgnd"], 10.0)
    # thrust limits as increments on the trim's thrust per weight
    tw_trim = tecs.thrust_per_weight(d["trim_thr"], p["mass"], ac)
    limits = (tecs.thrust_per_weight(p[idle], p["mass"], ac) - tw_trim,
              tecs.thrust_per_weight(p[full], p["mass"], ac) - tw_trim)
    # the flare's sink-rate error enters TECS as a path error; its pitch command replaces TECS's
    h_dot_cmd, h_dot_rwy = flare.runway_sink_rates(m, s_fl, p)
    stepped = ca.if_else(d["clock"] >= p["ap_step_t"] - 0.5 * dt, 1.0, 0.0)
    gs_dot, gamma_e_gs, gs_signals = glideslope.law(m, s_gs, p, stepped * p["gs_ref_offset"])
    gamma_hold = -p["glide_path_angle"] + stepped * p["ap_step_gamma"] - m["h_dot"] / v_gnd
    gamma_e_path = ca.if_else(p["ap_gs_engaged"] > 0.5, gamma_e_gs, gamma_hold)
    gamma_e = ca.if_else(in_flare > 0.5, (h_dot_cmd - h_dot_rwy) / v_gnd, gamma_e_path)
    V_c = d["V_ref"] + stepped * p["ap_step_V"]
    tecs_dot, d_tw, d_theta, tecs_signals = tecs.law(gamma_e, V_c, m, alpha_hat, s_tecs[:_N_LAW], p, limits, ac)
    theta_c_approach = d["trim_theta"] + d_theta
    fl_dot, theta_c_flare, _, fl_signals = flare.law(m, s_fl, theta_c_approach, in_flare, p)
    step_max = p["fl_theta_ramp"] * dt
    ramped = d["theta_ref_prev"] + ca.fmin(ca.fmax(theta_c_flare - d["theta_ref_prev"], -step_max), step_max)
    theta_ref = ca.if_else(in_flare > 0.5, ramped, theta_c_approach)
    tecs_dot[1] = (1.0 - in_flare) * tecs_dot[1]  # pitch integrator holds in the flare
    lateral = localiser.references(m, p, ac)
    ref = {"phi_ref": lateral["phi_ref"], "theta_ref": theta_ref, "psi_ref": lateral["psi_ref"]}
    sca_dot, surfaces, sca_signals = sca.law(m, ref, s_sca, {**p, **{n: d[n] for n in _OFFSETS}}, ac)
    thr_c, ref_dot, thr_signals = tecs.throttle_command(tw_trim + d_tw, s_tecs[_N_LAW], p, ac)
    tecs_dot = ca.vertcat(tecs_dot, ref_dot)
    thr_c = ca.if_else(d["retard"] > 0.5, p[idle], thr_c)
    signals = {**tecs_signals, **gs_signals, **fl_signals, **sca_signals, "gamma_e": gamma_e, "theta_ref": theta_ref,
               "theta_c_approach": theta_c_approach, **thr_signals, "loc_y": lateral["loc_y"],
               "phi_ref": lateral["phi_ref"]}
    return ca.vertcat(sca_dot, tecs_dot, gs_dot, fl_dot), input_vector(ac, surfaces, thr_c), signals


def step(m: Mapping[str, ca.SX], xa: ca.SX, p: Mapping[str, ca.SX], dt: float,
         aircraft: Aircraft | str | None = None) -> tuple[ca.SX, ca.SX, dict[str, ca.SX]]:
    """Commands (the aircraft's inputs; RCAM: ``dA_c, dT_c, dR_c, dth1_c, dth2_c`` [rad]), next states and
    signals of one frame.

    ``m``: measurements by channel name; ``xa``: states :data:`STATE_NAMES`; ``p``: parameters by name
    (these tunables, the ILS data, the known aircraft parameters); ``dt`` [s]."""
    ac = find_aircraft(aircraft)
    n_c = len(CONTINUOUS_STATES)
    s, d = xa[:n_c], dict(zip(DISCRETE_STATES, ca.vertsplit(xa[n_c:])))
    flare_now = ca.fmax(d["flare"], ca.if_else(m["h_radio"] < p["fl_H_flare"], 1.0, 0.0))
    retard_now = ca.fmax(d["retard"], ca.if_else(m["h_radio"] < p["fl_H_retard"], 1.0, 0.0))
    init = flare_now - d["flare"]  # 1 at the frame of flare initiation: reset the runway-relative filter
    i_fl = _N_SCA + _N_TECS + _N_GS
    s[i_fl] = ca.if_else(init > 0.5, m["h_radio"], s[i_fl])
    s[i_fl + 1] = ca.if_else(init > 0.5, 0.0, s[i_fl + 1])
    d = {**d, "flare": flare_now, "retard": retard_now}
    s_next, cmd, signals = frame_step(lambda _, x: law(m, x, d, p, dt, ac), None, s, dt)
    trim_surfaces = ca.vertcat(d["trim_dA"], d["trim_dT"], d["trim_dR"])
    trim = input_vector(ac, trim_surfaces, d["trim_thr"])
    engaged = d["engaged"] > 0.5
    offsets = ca.vertcat(*[d[n] for n in _OFFSETS])
    offsets_next = ca.if_else(engaged, offsets, offsets + trim_surfaces - surface_commands(ac, cmd))
    cmd = ca.if_else(engaged, cmd, trim)
    d_next = ca.vertcat(flare_now, retard_now, 1.0, offsets_next, *[d[n] for n in DISCRETE_STATES[6:-2]],
                        signals["theta_ref"], d["clock"] + dt)
    return cmd, ca.vertcat(s_next, d_next), {"flare": flare_now, "retard": retard_now, **signals}


def initial_state(trim: Mapping[str, np.ndarray], measured: Mapping[str, np.ndarray],
                  aircraft: Aircraft | str | None = None) -> np.ndarray:
    """States (n, N) at engagement from the trim values by name (aircraft states, ``V_ref`` [m/s]) and the
    readings then (:data:`MEASUREMENTS` by name): law states zero except the filtered speed (V_ref), the
    backlash compensation's play (trim throttle), the mean pitch (trim pitch) and the SCA's alpha filter
    (on the measured alpha, :func:`models.laws.sca.alpha_filter_start`); modes off, not engaged."""
    ac = find_aircraft(aircraft)
    roll, pitch, yaw = (trim[s] for s in ac.SURFACES)
    throttle = trim[ac.TRIM_POSITIONS[ac.ENGINE_COMMANDS[0]]]
    v_ref = np.asarray(trim["V_ref"], dtype=float)
    z = np.zeros_like(v_ref)
    theta = np.asarray(trim["theta"], dtype=float)
    cont = {n: z for n in CONTINUOUS_STATES} | {"tecs_V_hat": v_ref, "tecs_bl_ref": throttle, "fl_theta0": theta,
                                               "alpha_filter": sca.alpha_filter_start(measured)}
    disc = {n: z for n in DISCRETE_STATES} | {"trim_dA": roll, "trim_dT": pitch, "trim_dR": yaw,
                                         "trim_thr": throttle, "V_ref": v_ref, "trim_theta": theta,
                                         "theta_ref_prev": theta}
    return np.vstack([np.broadcast_to(np.asarray(v, dtype=float), z.shape) for v in
                      [*(cont[n] for n in CONTINUOUS_STATES), *(disc[n] for n in DISCRETE_STATES)]])


@dataclass(frozen=True)
class Autoland:
    """The controller bound to one ``aircraft`` (the functions of this module with it)."""

    aircraft: Aircraft
    STATE_NAMES = STATE_NAMES
    MEASUREMENTS = MEASUREMENTS

    @property
    def PARAMETERS(self) -> ParameterSet:  # noqa: N802 - the controller protocol's name
        """:func:`parameters` of the aircraft."""
        return parameters(self.aircraft)

    def law(self, m, s, d, p, dt: float):
        """:func:`law` of the aircraft."""
        return law(m, s, d, p, dt, self.aircraft)

    def step(self, m, xa, p, dt: float):
        """:func:`step` of the aircraft."""
        return step(m, xa, p, dt, self.aircraft)

    def initial_state(self, trim, measured) -> np.ndarray:
        """:func:`initial_state` of the aircraft."""
        return initial_state(trim, measured, self.aircraft)


def for_aircraft(aircraft: Aircraft | str | None) -> Autoland:
    """The controller bound to ``aircraft`` (an aircraft, a plug-in name, None for the default)."""
    return Autoland(find_aircraft(aircraft))
