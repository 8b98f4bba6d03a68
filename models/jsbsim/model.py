"""A JSBSim aircraft as one symbolic CasADi model: x' = f(x, u, wind, p, h_ground), y = g(...) in SI.

Interface (the RCAM's, :mod:`models.rcam.aircraft`, where the two agree):

* states ``u, v, w`` [m/s] (body velocity over ground), ``p, q, r`` [rad/s], ``phi, theta, psi``
  [rad] (3-2-1), ``x, y`` [m] runway frame, ``h`` [m] CG height above the threshold, then one spool
  state ``n2_<i>`` [% of max N2] per engine (``FGTurbine``'s N2; N1 does not enter the thrust);
* inputs ``elevator``, ``aileron``, ``rudder`` [rad] (the surface positions the file's aerodynamics
  read, ``fcs/elevator-pos-rad``, ``fcs/left-aileron-pos-rad``, ``fcs/rudder-pos-rad``: the file's
  flight control system up to them is not imported, so a law drives positions directly) and
  ``throttle<i>`` [0..1] (``fcs/throttle-pos-norm[i]``);
* disturbances wind (3,) [m/s] in the runway frame and ``h_ground`` [m], as the RCAM's;
* parameters: :attr:`JSBSimModel.parameters` (mass, CG, inertia from the file; flap, gear, speed
  brake and spoiler settings; gravity, atmosphere; one uncertain factor per aerodynamic function).

The aerodynamic functions are evaluated in the units JSBSim's property names state (``qbar-psf``,
``Sw-sqft``, ...): the model computes each property from its SI signals with the unit in its name,
the functions give lbf and lbf ft, converted to N and N m. Flat, non-rotating earth; gravity
g0 (R / (R + h_msl))^2 (JSBSim's standard gravity model on a spherical planet of radius R); the ISA
troposphere of :mod:`models.environment.atmosphere` (the same relations as JSBSim's standard
atmosphere below 11 km).
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping
from pathlib import Path

import casadi as ca
import numpy as np

from models.aircraft import symbolic_model_of
from models.environment import atmosphere
from models.environment.units import FT
from models.jsbsim.definition import Contact, Definition, body_offset
from models.jsbsim.functions import function_body
from models.jsbsim.turbine import spool_rate, thrust
from models.jsbsim.xmldoc import LBF, Node, UnsupportedElement
from models.parameters import Parameter, ParameterSet
from models.rigid_body import dcm_body_to_runway, euler_rates
from models.trim import SymbolicModel

__all__ = ["JSBSimModel", "RIGID_STATES", "WIND_NAMES", "DISTURBANCE_NAMES", "OUTPUT_DOC", "SETTINGS"]

RIGID_STATES = ("u", "v", "w", "p", "q", "r", "phi", "theta", "psi", "x", "y", "h")
WIND_NAMES = ("wind_x", "wind_y", "wind_z")
DISTURBANCE_NAMES = (*WIND_NAMES, "h_ground")
PSF = LBF / FT**2  # Pa per lbf/ft^2
SURFACES = {"elevator": "fcs/elevator-pos-rad", "aileron": "fcs/left-aileron-pos-rad", "rudder": "fcs/rudder-pos-rad"}
# the settled positions of the file's flap, gear, speed-brake and spoiler chains take these commands
SETTINGS = {"flaps": "fcs/flap-cmd-norm", "gear": "gear/gear-cmd-norm",
            "speedbrake": "fcs/speedbrake-cmd-norm", "spoiler": "fcs/spoiler-cmd-norm"}
_SETTING_NOTE = {True: "(settled position of its flight control chain)",
                 False: "(no component of the file reads it: no effect on this aircraft)"}

OUTPUT_DOC = {
    "Vtas": "true airspeed [m/s]", "Vcas": "calibrated airspeed [m/s]", "mach": "Mach number",
    "alpha": "angle of attack [rad]", "beta": "sideslip [rad]",
    "gamma": "flight path angle over ground, positive up [rad]", "chi": "track angle over ground [rad]",
    "Vgnd": "ground speed, horizontal [m/s]", "h_dot": "vertical speed of the CG, positive up [m/s]",
    "nx": "load factor along body x", "ny": "load factor along body y",
    "nz": "load factor, body z positive up (1 in level flight)",
    "h_agl": "CG height above the surface below it [m]",
    "x_gear": "main-gear contact points' mid point, runway x [m]", "y_gear": "main-gear mid point, runway y [m]",
    "h_gear": "main-gear mid point height above the threshold [m]",
    "h_dot_gear": "vertical speed of the main-gear mid point, positive up [m/s]",
    "CL": "lift coefficient (LIFT axis over qbar S)", "CD": "drag coefficient (DRAG axis over qbar S)",
    "q_bar": "dynamic pressure [Pa]", "rho": "air density [kg/m^3]",
}


def _property_name(name: str) -> str:
    """JSBSim's default output name of an FCS component (``FGPropertyManager::mkPropertyName``)."""
    return "fcs/" + re.sub(r"\s", "-", name.lower())


class JSBSimModel:
    """The symbolic model of a :class:`~models.jsbsim.definition.Definition` (see the module docstring)."""

    def __init__(self, definition: Definition):
        self.definition = d = definition
        n = len(d.engines)
        self.engine_count = n
        self.STATE_NAMES = (*RIGID_STATES, *[f"n2_{i + 1}" for i in range(n)])
        self.INPUT_NAMES = (*SURFACES, *[f"throttle{i + 1}" for i in range(n)])
        self.DISTURBANCE_NAMES = DISTURBANCE_NAMES
        self.OUTPUT_NAMES = (*OUTPUT_DOC, *[f"thrust{i + 1}" for i in range(n)])
        self.main_gear = _main_gear(d.contacts, d.file)
        self.PARAMETERS = self._parameters()
        self.aero_functions: dict[str, Node] = {}
        for f in d.functions:
            self.aero_functions[f.attrib.get("name", "")] = f
        self.fcs_outputs: dict[str, Node] = {}
        for comp in d.fcs_components:
            out = comp.find("output")
            self.fcs_outputs[out.text if out is not None else _property_name(comp.attrib.get("name", ""))] = comp

    # -- parameters ------------------------------------------------------------------------------
    def _parameters(self) -> ParameterSet:
        d, f = self.definition, self.definition.file.name
        J = d.inertia
        read = _properties_read((*d.fcs_components, *d.functions))
        params = [
            Parameter("mass", d.mass, "kg", "known", f"{f} mass_balance: empty weight, point masses, tank contents",
                      0.5 * d.mass, 1.5 * d.mass),
            *[Parameter(f"cg_{a}", d.cg[i], "m", "known", f"{f} mass_balance (weighted locations), structural frame",
                        d.cg[i] - 5.0, d.cg[i] + 5.0, f"CG {a}, structural frame (x aft, y right, z up)")
              for i, a in enumerate("xyz")],
            *[Parameter(f"J{k}", J[i, j], "kg m^2", "known", f"{f} mass_balance: base inertia plus parallel-axis terms",
                        description=f"inertia tensor element ({i + 1},{j + 1}) about the CG, body axes")
              for k, (i, j) in {"xx": (0, 0), "yy": (1, 1), "zz": (2, 2), "xy": (0, 1), "xz": (0, 2), "yz": (1, 2)}.items()],
            Parameter("g0", atmosphere.G0, "m/s^2", "environment", "ISO 2533 standard gravity",
                      9.7, 9.9, "gravity at sea level"),
            Parameter("planet_radius", atmosphere.R_EARTH, "m", "environment",
                      "assumption: ISO 2533 earth radius, for JSBSim's inverse-square gravity model (JSBSim's own "
                      "default is the rotating WGS84 ellipsoid, left out)", 1e6, 1e10,
                      "radius of the inverse-square gravity g0 (R / (R + h_msl))^2"),
            Parameter("engine_dt", 1.0 / 120.0, "s", "known", "JSBSim's default frame time (simulation/dt)",
                      1e-4, 0.1, "frame of FGTurbine's Seek: N2 moves at most one frame's spool rate towards its target"),
            *[Parameter(k, 0.0, "1", "known", f"{f}: {prop} {_SETTING_NOTE[prop in read]}", 0.0, 1.0,
                        f"{k} command {prop}") for k, prop in SETTINGS.items()],
            *[Parameter(f"k_{self._short(fn)}", 1.0, "1", "uncertain",
                        f"assumption: multiplicative tolerance on {f} function {fn.attrib.get('name')}", 0.0, 2.0,
                        f"factor on {fn.attrib.get('name')}") for fs in d.axes.values() for fn in fs],
        ]
        return ParameterSet(params) + atmosphere.ATMOSPHERE_PARAMETERS

    @staticmethod
    def _short(function: Node) -> str:
        return re.sub(r"\W", "_", function.attrib.get("name", "").split("/")[-1])

    # -- the flight control chains ---------------------------------------------------------------
    def _fcs(self, comp: Node, resolve) -> ca.SX:
        def inp(node: Node) -> ca.SX:
            t = node.text
            return -resolve(t[1:], node) if t.startswith("-") else resolve(t, node)

        kind = comp.tag
        if kind == "kinematic":  # FGKinemat settled: the scaled command, held within the detents
            detents = [s.require("position").number() for s in comp.require("traverse").findall("setting")]
            x = inp(comp.require("input"))
            if comp.find("noscale") is None:
                x = x * detents[-1]
            out = ca.fmin(ca.fmax(x, detents[0]), detents[-1])
        elif kind in ("summer", "pure_gain", "aerosurface_scale"):
            inputs = comp.findall("input")
            if kind != "summer" and len(inputs) != 1:
                raise UnsupportedElement(comp, "needs exactly one input")
            out = sum((inp(i) for i in inputs), ca.SX(0.0))
            if kind == "summer" and comp.find("bias") is not None:
                out = out + comp.find("bias").number()
            k = _gain(comp)
            if kind == "aerosurface_scale":  # FGGain AEROSURFACE_SCALE
                dom, rng = comp.find("domain"), comp.require("range")
                in_min, in_max = (dom.require("min").number(), dom.require("max").number()) if dom else (-1.0, 1.0)
                out_min, out_max = rng.require("min").number(), rng.require("max").number()
                zc = comp.find("zero_centered")
                if zc is None or zc.text not in ("0", "false"):
                    out = ca.if_else(out > 0, out / in_max * out_max, ca.if_else(out < 0, out / in_min * out_min, 0.0))
                else:
                    out = out_min + (out - in_min) / (in_max - in_min) * (out_max - out_min)
            out = out * k
        else:
            raise UnsupportedElement(comp, "is a flight control component the importer does not import "
                                           "(kinematic, summer, pure_gain, aerosurface_scale)")
        if (clip := _clip(comp)) is not None:
            out = ca.fmin(ca.fmax(out, clip[0]), clip[1])
        return out

    def input_limits(self) -> dict[str, tuple[float, float]]:
        """Position limits of the inputs [rad, 1]: a surface's from the ``<range>`` of the file's
        ``aerosurface_scale`` that outputs its position, times its ``<gain>`` as FGGain applies it (e.g.
        the A320's elevator: -25 to 35 times 0.018, -0.45 to 0.63 rad; none if another component outputs
        the position), within the component's own ``<clipto>`` (applied after the gain); the throttles 0 to 1
        (above 1 JSBSim's turbine augments, which is not imported)."""
        limits = {f"throttle{i + 1}": (0.0, 1.0) for i in range(self.engine_count)}
        for name, prop in SURFACES.items():
            comp = self.fcs_outputs.get(prop)
            if comp is not None and comp.tag == "aerosurface_scale" and comp.find("range") is not None:
                rng, k = comp.find("range"), _gain(comp)
                low, high = sorted((k * rng.require("min").number(), k * rng.require("max").number()))
                if (clip := _clip(comp)) is not None:
                    low, high = max(low, clip[0]), min(high, clip[1])
                limits[name] = (low, high)
        return limits

    # -- the model -------------------------------------------------------------------------------
    def rhs(self, x: ca.SX, u: ca.SX, wind: ca.SX, p: Mapping[str, ca.SX],
            h_ground: ca.SX | float = 0.0, limits: bool = True) -> tuple[ca.SX, dict[str, ca.SX]]:
        """State derivative (SI, rad) and named outputs (see the module docstring); ``limits=False`` leaves
        out the spool-rate clip (for trims: :func:`models.jsbsim.turbine.spool_rate`)."""
        d, n = self.definition, self.engine_count
        V_b, omega = x[0:3], x[3:6]
        phi, theta, psi, h = x[6], x[7], x[8], x[11]
        n2 = [x[12 + i] for i in range(n)]
        C_rb = dcm_body_to_runway(phi, theta, psi)
        cg = (p["cg_x"], p["cg_y"], p["cg_z"])
        J = ca.vertcat(ca.horzcat(p["Jxx"], p["Jxy"], p["Jxz"]), ca.horzcat(p["Jxy"], p["Jyy"], p["Jyz"]),
                       ca.horzcat(p["Jxz"], p["Jyz"], p["Jzz"]))

        V_a = V_b - C_rb.T @ wind
        uw2 = V_a[0] ** 2 + V_a[2] ** 2
        Vt = ca.sqrt(uw2 + V_a[1] ** 2)
        alpha, beta = ca.atan2(V_a[2], V_a[0]), ca.atan2(V_a[1], ca.sqrt(uw2))
        h_msl = p["airport_elevation"] + h
        air = atmosphere.isa(h_msl, p["isa_dT"])
        q_bar = 0.5 * air.rho * Vt**2
        mach = Vt / air.a
        h_agl = h - h_ground
        r_arp = body_offset(d.aero_rp, cg)
        arp_up = -(C_rb @ ca.vertcat(*r_arp))[2]
        g = p["g0"] * (p["planet_radius"] / (p["planet_radius"] + h_msl)) ** 2
        sigma = air.rho / atmosphere.RHO0

        signals: dict[str, ca.SX] = {
            "aero/qbar-psf": q_bar / PSF, "aero/alpha-rad": alpha, "aero/beta-rad": beta,
            "aero/alpha-deg": alpha * (180 / np.pi), "aero/beta-deg": beta * (180 / np.pi),
            "aero/mag-beta-rad": ca.fabs(beta), "aero/mag-beta-deg": ca.fabs(beta) * (180 / np.pi),
            "aero/alpha-wing-rad": alpha + d.wing_incidence,
            "aero/bi2vel": d.span / (2 * Vt), "aero/ci2vel": d.chord / (2 * Vt),
            "aero/h_b-mac-ft": (h_agl + arp_up) / d.span, "aero/h_b-cg-ft": h_agl / d.span,
            "velocities/p-aero-rad_sec": omega[0], "velocities/q-aero-rad_sec": omega[1],
            "velocities/r-aero-rad_sec": omega[2], "velocities/mach": mach, "velocities/vt-fps": Vt / FT,
            "metrics/Sw-sqft": d.wing_area / FT**2, "metrics/bw-ft": d.span / FT, "metrics/cbarw-ft": d.chord / FT,
            "atmosphere/density-altitude": self._density_altitude(air.rho) / FT,
            "atmosphere/rho-slugs_ft3": air.rho / (LBF / FT**4),
        }
        for name, prop in SURFACES.items():
            k = self.INPUT_NAMES.index(name)
            signals[prop] = u[k]
            signals[prop.replace("-rad", "-deg")] = u[k] * (180 / np.pi)
        signals["fcs/mag-elevator-pos-rad"] = ca.fabs(u[0])
        for i in range(n):
            signals[f"fcs/throttle-pos-norm[{i}]"] = u[3 + i]
        for k, prop in SETTINGS.items():
            signals[prop] = p[k]
        later = {"aero/cl-squared": "the LIFT axis", "aero/alphadot-rad_sec": "the forces",
                 "aero/betadot-rad_sec": "the forces"}
        busy: set[str] = set()

        def resolve(name: str, node: Node) -> ca.SX:
            name = name.strip()
            if name in signals:
                return signals[name]
            if name in later:
                raise UnsupportedElement(node, f"{name} is read where it depends on {later[name]} (an algebraic loop)")
            if name in busy:
                raise UnsupportedElement(node, f"{name} depends on itself (an algebraic loop)")
            busy.add(name)
            if name in self.aero_functions:
                value = function_body(self.aero_functions[name], resolve)
            elif name in self.fcs_outputs:
                value = self._fcs(self.fcs_outputs[name], resolve)
            else:
                raise UnsupportedElement(node, f"reads property {name!r}, which the importer does not provide")
            busy.discard(name)
            signals[name] = value
            return value

        def axis(name: str) -> ca.SX:
            total = ca.SX(0.0)
            for fn in d.axes.get(name, ()):
                total = total + p[f"k_{self._short(fn)}"] * resolve(fn.attrib.get("name", ""), fn)
            return total

        lift = axis("LIFT")
        CL = lift / (q_bar / PSF * d.wing_area / FT**2)
        later.pop("aero/cl-squared")
        signals["aero/cl-squared"] = CL**2
        drag, side = axis("DRAG"), axis("SIDE")
        ca_, sa_, cb, sb = ca.cos(alpha), ca.sin(alpha), ca.cos(beta), ca.sin(beta)
        T_wb = ca.vertcat(ca.horzcat(ca_ * cb, -ca_ * sb, -sa_), ca.horzcat(sb, cb, 0.0),
                          ca.horzcat(sa_ * cb, -sa_ * sb, ca_))  # wind to body (FGAuxiliary::UpdateWindMatrices)
        F_aero = T_wb @ ca.vertcat(-drag, side, -lift) * LBF

        thrusts = []
        F_eng, M_eng, n2_dot = ca.SX.zeros(3), ca.SX.zeros(3), []
        for i, eng in enumerate(d.engines):
            T, target, up, down = thrust(eng.turbine, n2[i], u[3 + i], sigma, resolve)
            thrusts.append(T)
            n2_dot.append(spool_rate(n2[i], target, up, down, p["engine_dt"], limited=limits))
            f_e = ca.vertcat(T, 0.0, 0.0)
            F_eng += f_e
            M_eng += ca.cross(ca.vertcat(*body_offset(eng.location, cg)), f_e)
        F = F_aero + F_eng
        V_dot = F / p["mass"] + g * C_rb[2, :].T - ca.cross(omega, V_b)

        # alpha and beta rates from this instant's accelerations (FGAuxiliary; air-mass at rest or steady)
        later.pop("aero/alphadot-rad_sec"), later.pop("aero/betadot-rad_sec")
        Vt_dot = (V_a.T @ V_dot) / Vt
        signals["aero/alphadot-rad_sec"] = (V_a[0] * V_dot[2] - V_a[2] * V_dot[0]) / uw2
        signals["aero/betadot-rad_sec"] = (V_dot[1] * Vt - V_a[1] * Vt_dot) / (Vt * ca.sqrt(uw2))
        M_aero = ca.vertcat(axis("ROLL"), axis("PITCH"), axis("YAW")) * (LBF * FT)
        M = M_aero + ca.cross(ca.vertcat(*r_arp), F_aero) + M_eng
        omega_dot = ca.solve(J, M - ca.cross(omega, J @ omega))

        V_r = C_rb @ V_b
        xdot = ca.vertcat(V_dot, omega_dot, euler_rates(omega, phi, theta), V_r[0], V_r[1], -V_r[2], *n2_dot)

        f_spec = (F_aero + F_eng) / p["mass"]
        Vgnd = ca.sqrt(V_r[0] ** 2 + V_r[1] ** 2)
        y = {"Vtas": Vt, "Vcas": atmosphere.cas_from_tas(Vt, air), "mach": mach, "alpha": alpha, "beta": beta,
             "gamma": ca.atan2(-V_r[2], Vgnd), "chi": ca.atan2(V_r[1], V_r[0]), "Vgnd": Vgnd, "h_dot": -V_r[2],
             "nx": f_spec[0] / p["g0"], "ny": f_spec[1] / p["g0"], "nz": -f_spec[2] / p["g0"], "h_agl": h_agl}
        gear = np.mean([c.location for c in self.main_gear], axis=0) if self.main_gear else np.array(d.cg)
        r_g = ca.vertcat(*body_offset(tuple(gear), cg))
        pos = ca.vertcat(x[9], x[10], -h) + C_rb @ r_g
        y.update({"x_gear": pos[0], "y_gear": pos[1], "h_gear": -pos[2],
                  "h_dot_gear": -(C_rb @ (V_b + ca.cross(omega, r_g)))[2],
                  "CL": CL, "CD": drag / (q_bar / PSF * d.wing_area / FT**2), "q_bar": q_bar, "rho": air.rho})
        y.update({f"thrust{i + 1}": t for i, t in enumerate(thrusts)})
        return xdot, {k: y[k] for k in self.OUTPUT_NAMES}

    @staticmethod
    def _density_altitude(rho: ca.SX) -> ca.SX:
        """Geometric altitude [m] of the ISA troposphere with density ``rho`` (FGStandardAtmosphere::
        CalculateDensityAltitude in its lowest layer)."""
        exponent = -1.0 / (1.0 - atmosphere.G0 / (atmosphere.R_AIR * atmosphere.LAPSE))
        H = (atmosphere.T0 / atmosphere.LAPSE) * (1.0 - (rho / atmosphere.RHO0) ** exponent)
        return atmosphere.R_EARTH * H / (atmosphere.R_EARTH - H)

    def aircraft_function(self, name: str | None = None, limits: bool = True) -> ca.Function:
        """``ca.Function(name, [x, u, wind, p, h_ground], [xdot, y])``; y ordered as ``OUTPUT_NAMES``;
        ``limits=False`` without the spool-rate clip (:meth:`rhs`)."""
        x, u = ca.SX.sym("x", len(self.STATE_NAMES)), ca.SX.sym("u", len(self.INPUT_NAMES))
        wind, h_ground = ca.SX.sym("wind", 3), ca.SX.sym("h_ground")
        p_vec, p = self.PARAMETERS.symbols()
        xdot, y = self.rhs(x, u, wind, p, h_ground, limits)
        name = name or "jsbsim_" + re.sub(r"\W", "_", self.definition.name)
        return ca.Function(name,
                           [x, u, wind, p_vec, h_ground], [xdot, ca.vertcat(*y.values())],
                           ["x", "u", "wind", "p", "h_ground"], ["xdot", "y"])

    def symbolic_model(self) -> SymbolicModel:
        """The model as a :class:`~models.trim.SymbolicModel` (d = wind_x, wind_y, wind_z, h_ground)."""
        return symbolic_model_of(self, self.aircraft_function())


def _gain(comp: Node) -> float:
    """The constant ``<gain>`` of a flight control component (1 without one)."""
    gain = comp.find("gain")
    if gain is None:
        return 1.0
    try:  # a function (elements) and a property's name (the Global 5000's fcs/yaw-damper-enable) are no number
        return float("" if gain.children else gain.text)
    except ValueError:
        raise UnsupportedElement(gain, "a gain given as a property or function is not imported") from None


def _clip(comp: Node) -> tuple[float, float] | None:
    """A flight control component's ``<clipto>`` (min, max), applied to its output after the gain; None without
    one. A cyclic clip (an angle's wrap) is refused."""
    clip = comp.find("clipto")
    if clip is None:
        return None
    if clip.attrib.get("type") == "cyclic":
        raise UnsupportedElement(clip, "a cyclic clip is no position limit: not imported")
    return clip.require("min").number(), clip.require("max").number()


def _properties_read(nodes: Iterable[Node]) -> set[str]:
    """The properties that ``nodes`` read anywhere inside them (an ``<input>``, a function's ``<property>``, a
    table's ``<independentVar>``; ``-name`` reads ``name`` negated)."""
    found, todo = set(), list(nodes)
    while todo:
        node = todo.pop()
        if node.tag in ("input", "property", "independentVar"):
            found.add(node.text.removeprefix("-"))
        todo.extend(node.children)
    return found


def _main_gear(contacts: tuple[Contact, ...], file: Path) -> list[Contact]:
    """The main wheels: the BOGEY contacts of the brake groups LEFT and RIGHT (the A320 also declares its
    engine pods and wing tips as BOGEY contacts off the centreline, without brakes), else, in a file
    without brake groups, every BOGEY contact off the centreline; braked wheels on one side only are refused
    (the gear point would sit off the centreline)."""
    braked = [c for c in contacts if c.kind == "BOGEY" and c.brake_group in ("LEFT", "RIGHT")]
    if braked and {c.brake_group for c in braked} != {"LEFT", "RIGHT"}:
        raise ValueError(f"{file}: main wheels braked on one side only ({', '.join(c.name for c in braked)}; "
                         "brake groups LEFT and RIGHT, as JSBSim spells them): the gear point is not imported")
    return braked or [c for c in contacts if c.kind == "BOGEY" and c.location[1] != 0.0]
