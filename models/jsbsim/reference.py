"""JSBSim itself as the reference of an imported aircraft: its trim and its simulation, in SI units.

tests/test_jsbsim_validation.py compares the import with it, ``mops bench sim --aircraft jsbsim:737``
(:mod:`models.jsbsim.replay`) flies the compiled batch's landings on it. The reference flies a copy of
the aircraft file (written into a folder the caller gives) whose only changes are

* a ``<planet>`` of JSBSim's own format: a non-rotating sphere of radius ``planet_radius`` (default
  :data:`REFERENCE_RADIUS`, 1e9 m) with standard gravity ``g0`` at its surface, J2 = 0, and the
  inverse-square gravity model (``simulation/gravity-model`` 0), instead of JSBSim's rotating WGS84
  earth: the import is a flat, non-rotating earth model, so Coriolis and centrifugal terms and the
  curvature are left out on both sides (on the earth's radius, the local vertical turns by 7e-4 rad
  over the 4.5 km of a 30 s flight at 150 m/s, which moves u by about 0.2 m/s);
* optionally, the file's yaw damper taken out of the rudder sum (:func:`yaw_damper_inputs`:
  ``<input>fcs/yaw-damper-final`` of the 737, 787-8, MD-11 and 747, ``-rate`` and ``-beta`` of the A320,
  ``-rate`` of the Global 5000),
  so that a response shows the airframe, not JSBSim's flight control feedback;
* optionally, no ground reactions: every contact's spring and damping coefficients zero (the import
  has contact points but no gear forces; a landing ends at the first contact on both sides).

Fuel burn is frozen (``propulsion/fuel_freeze``): the import's mass is constant. JSBSim integrates
with its third-order Adams-Bashforth method at 480 Hz for all four integrators by default (its own
defaults, rectangular Euler for the rotation at 120 Hz, differ from the exact solution by up to 4 %
of a weakly excited state's range over 30 s).
"""

from __future__ import annotations

import os
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import jsbsim
import numpy as np

from models.environment import atmosphere
from models.environment.units import FT
from models.jsbsim.definition import aircraft_file, default_root

__all__ = ["REFERENCE_RADIUS", "yaw_damper_inputs", "SURFACE_PROPS", "COMMAND_PROPS", "ReferenceTrim",
           "JSBSimReference", "reference_root"]

REFERENCE_RADIUS = 1e9  # m, assumption: a planet large enough to be flat over a 30 s flight

# a contact's spring and damping coefficients, zeroed in a copy without ground reactions
_GEAR_COEFFICIENT = re.compile(r"(<(spring_coeff|damping_coeff|damping_coeff_rebound)\b[^>]*>)[^<]*(</\2>)")
_RUDDER_SUM = re.compile(r'<summer name="Rudder Sum">(.*?)</summer>', re.S)
_DAMPER_INPUT = re.compile(r"<input>fcs/yaw-damper-[\w-]+</input>")


def yaw_damper_inputs(name: str, text: str) -> tuple[str, ...]:
    """The inputs through which the yaw damper of aircraft file ``text`` enters its Rudder Sum (the 737's, 787-8's,
    MD-11's and 747's last stage; the A320's rate and sideslip gains; the Global 5000's rate gain); each must stand
    in the file once."""
    sums = _RUDDER_SUM.findall(text)
    found = tuple(_DAMPER_INPUT.findall(sums[0])) if len(sums) == 1 else ()
    if not found or any(text.count(i) != 1 for i in found):
        raise ValueError(f"{name}: no yaw damper input found to take out of the Rudder Sum (fcs/yaw-damper-*, each "
                         "once in the file)")
    return found


def reference_root(name: str, folder: str | Path, *, yaw_damper: bool = True, ground_reactions: bool = True,
                   planet_radius: float = REFERENCE_RADIUS, g0: float = atmosphere.G0) -> Path:
    """Write the reference copy of aircraft ``name`` under ``folder`` (a JSBSim root: ``aircraft/NAME/``
    with the copy and the other files of the aircraft's folder linked, e.g. its ``Systems/`` or autopilot;
    ``engine/`` and ``systems/`` linked to the installed data) and return ``folder``."""
    folder = Path(folder)
    src_root, source = default_root(), aircraft_file(name)
    target = folder / "aircraft" / name
    target.mkdir(parents=True, exist_ok=True)
    links = [(src_root / sub, folder / sub) for sub in ("engine", "systems")]
    links += [(entry, target / entry.name) for entry in source.parent.iterdir() if entry != source]
    for src, link in links:
        if not link.exists():
            os.symlink(src, link)
    text = source.read_text()
    gm = g0 * planet_radius**2 / FT**3
    planet = (f'<planet name="non-rotating sphere"><semimajor_axis unit="M">{planet_radius!r}</semimajor_axis>'
              f'<semiminor_axis unit="M">{planet_radius!r}</semiminor_axis>'
              f'<rotation_rate unit="RAD/SEC">0</rotation_rate><GM unit="FT3/SEC2">{gm!r}</GM><J2>0</J2></planet>\n')
    text = text.replace("<metrics>", planet + "<metrics>", 1)
    if not yaw_damper:
        for damper in yaw_damper_inputs(name, text):
            text = text.replace(damper, "")
    if not ground_reactions:
        text, count = _GEAR_COEFFICIENT.subn(r"\g<1>0\g<3>", text)
        if count == 0:
            raise ValueError(f"{name}: no contact spring or damping coefficients found")
    (target / f"{name}.xml").write_text(text)
    return folder


@dataclass(frozen=True)
class ReferenceTrim:
    """JSBSim's trim: alpha [rad], elevator position [rad], throttle [0..1] and the trimmed states (SI)."""

    alpha: float
    elevator: float
    throttle: float
    states: dict[str, float]


_STATE_PROPS = {"u": ("velocities/u-fps", FT), "v": ("velocities/v-fps", FT), "w": ("velocities/w-fps", FT),
                "p": ("velocities/p-rad_sec", 1.0), "q": ("velocities/q-rad_sec", 1.0),
                "r": ("velocities/r-rad_sec", 1.0), "phi": ("attitude/phi-rad", 1.0),
                "theta": ("attitude/theta-rad", 1.0), "psi": ("attitude/psi-rad", 1.0),
                "h": ("position/h-sl-meters", 1.0)}
_IC_PROPS = {"u": "ic/u-fps", "v": "ic/v-fps", "w": "ic/w-fps", "p": "ic/p-rad_sec", "q": "ic/q-rad_sec",
             "r": "ic/r-rad_sec", "phi": "ic/phi-rad", "theta": "ic/theta-rad", "psi": "ic/psi-true-rad",
             "h": "ic/h-sl-ft"}
SURFACE_PROPS = {"elevator": "fcs/elevator-pos-rad", "aileron": "fcs/left-aileron-pos-rad", "rudder": "fcs/rudder-pos-rad"}
COMMAND_PROPS = {"elevator": "fcs/elevator-cmd-norm", "aileron": "fcs/aileron-cmd-norm", "rudder": "fcs/rudder-cmd-norm"}
_TRIM_COMMANDS = ("fcs/pitch-trim-cmd-norm", "fcs/roll-trim-cmd-norm", "fcs/yaw-trim-cmd-norm")


class JSBSimReference:
    """One JSBSim run of aircraft ``name`` from the reference ``root`` (see :func:`reference_root`)."""

    def __init__(self, name: str, root: str | Path, dt: float = 1.0 / 480.0,
                 planet_radius: float = REFERENCE_RADIUS, integrator: int = 4):
        self.fdm = jsbsim.FGFDMExec(str(root))
        self.fdm.set_debug_level(0)
        self.fdm.load_model(name)
        self.fdm["simulation/gravity-model"] = 0
        for which in ("rate/rotational", "rate/translational", "position/rotational", "position/translational"):
            self.fdm[f"simulation/integrator/{which}"] = integrator  # 4: Adams-Bashforth 3
        self.fdm.set_dt(dt)
        self.dt, self.radius = dt, planet_radius
        self.engines = self.fdm.get_propulsion().get_num_engines()
        self._origin = (0.0, 0.0)  # runway x, y [m] of the start point

    def trim(self, airspeed: float, gamma: float, altitude: float, flaps: float = 0.0, gear: float = 0.0) -> ReferenceTrim:
        """JSBSim's full trim (``simulation/do_simple_trim`` 1) at true ``airspeed`` [m/s], ``gamma``
        [rad] and ``altitude`` [m above sea level], heading north from latitude and longitude 0."""
        f = self.fdm
        for k, v in {"ic/h-sl-ft": altitude / FT, "ic/vt-fps": airspeed / FT, "ic/gamma-deg": np.degrees(gamma),
                     "ic/lat-geod-deg": 0.0, "ic/long-gc-deg": 0.0, "ic/psi-true-deg": 0.0, "ic/beta-deg": 0.0,
                     "fcs/flap-cmd-norm": flaps, "gear/gear-cmd-norm": gear, "propulsion/fuel_freeze": 1}.items():
            f[k] = v
        f["propulsion/set-running"] = -1
        f.run_ic()
        f["simulation/do_simple_trim"] = 1
        self._start = (f["position/lat-gc-rad"], f["position/long-gc-rad"])
        return ReferenceTrim(f["aero/alpha-rad"], f["fcs/elevator-pos-rad"], f["fcs/throttle-pos-norm[0]"],
                             self.states())

    def start_at(self, state: Mapping[str, float]) -> None:
        """Restart (``run_ic``) from ``state`` in the import's names and SI units (body velocity, rates, Euler
        angles, runway x, y, CG height above sea level, spool ``n2_<i>`` [%]), heading ``psi`` from north,
        with zero trim commands. After :meth:`trim`, whose settled flaps and gear (JSBSim's kinematic
        components reach their commands at once while trimming) the restart keeps."""
        f = self.fdm
        for k, prop in _IC_PROPS.items():
            f[prop] = state[k] / FT if prop.endswith(("-fps", "-ft")) else state[k]
        f["ic/lat-geod-deg"], f["ic/long-gc-deg"] = 0.0, 0.0
        for prop in _TRIM_COMMANDS:
            f[prop] = 0.0
        f.run_ic()
        f.run_ic()  # twice: JSBSim's frame-delayed inputs (accelerations, cl-squared) then belong to this state
        self._start = (f["position/lat-gc-rad"], f["position/long-gc-rad"])
        self._origin = (state["x"], state["y"])
        for i in range(self.engines):
            f[f"propulsion/engine[{i}]/n2"] = state[f"n2_{i + 1}"]

    def states(self) -> dict[str, float]:
        """The rigid-body and spool states in the import's names and SI units (x north, y east of the start,
        plus the start's runway x, y)."""
        f = self.fdm
        out = {k: f[prop] * scale for k, (prop, scale) in _STATE_PROPS.items()}
        out["psi"] = (out["psi"] + np.pi) % (2 * np.pi) - np.pi
        lat0, lon0 = self._start
        out["x"] = self._origin[0] + (f["position/lat-gc-rad"] - lat0) * self.radius
        out["y"] = self._origin[1] + (f["position/long-gc-rad"] - lon0) * self.radius * np.cos(lat0)
        out.update({f"n2_{i + 1}": f[f"propulsion/engine[{i}]/n2"] for i in range(self.engines)})
        return out

    def run(self, commands: dict[str, np.ndarray], every: int = 1) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
        """Fly from the trim with the command increments ``commands`` (``elevator``, ``aileron``,
        ``rudder``, ``throttle`` (every engine): arrays of normalised commands, each held for ``every`` frames, added to the
        trimmed ones). Returns the states at the end of every such period and the surface positions
        [rad] and throttle JSBSim's flight control system applied during it (by name)."""
        f = self.fdm
        n = len(next(iter(commands.values()))) * every
        props = {k: [COMMAND_PROPS[k]] if k in COMMAND_PROPS else
                 [f"fcs/throttle-cmd-norm[{e}]" for e in range(self.engines)] for k in commands}
        base = {k: f[props[k][0]] for k in commands}
        states: dict[str, list[float]] = {}
        surfaces: dict[str, list[float]] = {k: [] for k in (*SURFACE_PROPS, "throttle")}
        for i in range(n):
            for k, c in commands.items():
                for prop in props[k]:
                    f[prop] = base[k] + c[i // every]
            f.run()
            if i % every == 0:
                for k, prop in SURFACE_PROPS.items():
                    surfaces[k].append(f[prop])
                surfaces["throttle"].append(f["fcs/throttle-pos-norm[0]"])
            if i % every == every - 1:
                for k, v in self.states().items():
                    states.setdefault(k, []).append(v)
        return ({k: np.array(v) for k, v in states.items()}, {k: np.array(v) for k, v in surfaces.items()})

    def replay(self, commands: Mapping[str, np.ndarray], every: int, stop=None) -> dict[str, np.ndarray]:
        """Fly ``commands`` (by JSBSim property: one value per JSBSim frame, set before it) from the
        present state; returns the states (:meth:`states`) at the start of every ``every``-th frame,
        the present one first. ``stop(states) -> bool``, asked at each of those points, ends the run early."""
        f = self.fdm
        n = len(next(iter(commands.values())))
        out: dict[str, list[float]] = {}
        for i in range(n):
            if i % every == 0:
                s = self.states()
                for k, v in s.items():
                    out.setdefault(k, []).append(v)
                if stop is not None and stop(s):
                    break
            for prop, c in commands.items():
                f[prop] = c[i]
            f.run()
        return {k: np.array(v) for k, v in out.items()}
