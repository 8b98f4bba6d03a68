"""Read a JSBSim aircraft definition (``<fdm_config>``) into SI data: metrics, mass, engines, gear.

Folders: an aircraft ``NAME`` is ``<root>/aircraft/NAME/NAME.xml`` and its engines
``<root>/engine/FILE.xml``, as JSBSim looks them up; ``root`` is the installed ``jsbsim`` package's
data (``jsbsim.get_default_root_dir()``) unless a user's own folder of the same layout is given.

Locations stay in JSBSim's structural frame (x aft, y right, z up, origin anywhere) converted to m;
:func:`body_offset` turns one into the body frame (x forward, y right, z down) about the CG, as
``FGMassBalance::StructuralToBody`` does. Mass and inertia follow ``FGMassBalance::Run``: empty
weight, point masses and tank contents (as point masses) give the mass and CG; the inertia is the
file's base matrix plus the parallel-axis terms of the empty mass, the point masses and the tanks
about that CG.

Elements read here are listed in :data:`IMPORTED`; the sections in :data:`LEFT_OUT` are not part of
the symbolic model (each is named in the data sheets); any other top-level element is refused.
"""

from __future__ import annotations

import importlib.util
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from models.jsbsim.xmldoc import LBF, Node, UnsupportedElement, parse

__all__ = ["Definition", "Turbine", "Contact", "Engine", "load", "aircraft_file", "default_root",
           "body_offset", "IMPORTED", "LEFT_OUT"]

IMPORTED = ("metrics", "mass_balance", "ground_reactions", "propulsion", "flight_control", "aerodynamics")
LEFT_OUT = {
    "fileheader": "documentation",
    "ground_reactions": "contact forces (springs, dampers, friction, steering, brakes): contact points are imported as locations only",
    "external_reactions": "external forces (e.g. a pushback force, zero unless commanded)",
    "system": "system files (autopilots, helpers)",
    "autopilot": "autopilot channels",
    "output": "output directives",
    "input": "socket input directives",
}


def default_root() -> Path:
    """The data folder of the installed ``jsbsim`` package (found without loading its extension)."""
    spec = importlib.util.find_spec("jsbsim")
    if spec is None or not spec.submodule_search_locations:
        raise FileNotFoundError("the jsbsim package is not installed: no default aircraft folder")
    return Path(next(iter(spec.submodule_search_locations)))


def aircraft_file(name: str, root: str | Path | None = None) -> Path:
    """``root/aircraft/name/name.xml`` (``root`` defaults to :func:`default_root`); FileNotFoundError if absent."""
    path = Path(root or default_root()) / "aircraft" / name / f"{name}.xml"
    if not path.is_file():
        raise FileNotFoundError(f"no JSBSim aircraft {name!r}: {path} does not exist")
    return path


@dataclass(frozen=True)
class Contact:
    """A ground contact point: name, type (BOGEY or STRUCTURE), structural location [m] and brake group
    (``LEFT``, ``RIGHT``, ... of JSBSim's braked wheels; ``NONE``)."""

    name: str
    kind: str
    location: tuple[float, float, float]
    brake_group: str


@dataclass(frozen=True)
class Turbine:
    """A ``<turbine_engine>`` (``FGTurbine``): thrusts [N], spool limits [% N2], the thrust tables."""

    name: str
    file: str
    mil_thrust: float
    bypass_ratio: float
    bleed: float
    idle_n2: float
    max_n2: float
    idle_thrust_table: Node
    mil_thrust_table: Node
    spool_functions: dict[str, Node]


@dataclass(frozen=True)
class Engine:
    """One installed engine: its turbine and the direct thruster's structural location [m]."""

    turbine: Turbine
    location: tuple[float, float, float]


@dataclass(frozen=True)
class Definition:
    """An aircraft file read into SI units (m, m^2, kg, kg m^2, rad; see the module docstring)."""

    name: str
    file: Path
    wing_area: float
    span: float
    chord: float
    wing_incidence: float
    aero_rp: tuple[float, float, float]
    mass: float
    cg: tuple[float, float, float]
    inertia: np.ndarray
    contacts: tuple[Contact, ...]
    engines: tuple[Engine, ...]
    fcs_components: tuple[Node, ...]
    aero_functions: tuple[Node, ...]
    axes: dict[str, tuple[Node, ...]]
    left_out: tuple[str, ...]

    @property
    def functions(self) -> tuple[Node, ...]:
        """Every aerodynamic function: those outside the axes, then each axis's."""
        return (*self.aero_functions, *[f for fs in self.axes.values() for f in fs])


def body_offset(location: tuple[float, float, float], cg: tuple[float, float, float]) -> np.ndarray:
    """Body-frame vector [m] (x forward, y right, z down) from the CG to a structural ``location``."""
    return np.array([cg[0] - location[0], location[1] - cg[1], cg[2] - location[2]])


def _point_inertia(mass: float, r: np.ndarray) -> np.ndarray:
    return mass * (float(r @ r) * np.eye(3) - np.outer(r, r))


def _with_inertia(node: Node, masses: list) -> tuple[float, tuple[float, float, float], np.ndarray]:
    total = sum(m for m, _ in masses)
    cg = tuple(sum(m * np.asarray(r) for m, r in masses) / total)
    ixx, iyy, izz = (node.child_si(k, "SLUG*FT2") for k in ("ixx", "iyy", "izz"))
    ixy, ixz, iyz = (node.child_si(k, "SLUG*FT2", 0.0) for k in ("ixy", "ixz", "iyz"))
    s = 1.0 if node.attrib.get("negated_crossproduct_inertia", "true") == "false" else -1.0
    base = np.array([[ixx, s * ixy, -s * ixz], [s * ixy, iyy, s * iyz], [-s * ixz, s * iyz, izz]])
    inertia = base + sum(_point_inertia(m, body_offset(r, cg)) for m, r in masses)
    return total, cg, inertia


def _plain(node: Node, tag: str, default: float) -> float:
    """A unitless child number, with FGTurbine's default where the file has none."""
    child = node.find(tag)
    return default if child is None else child.number()


def _brake_group(contact: Node) -> str:
    """A contact's ``<brake_group>`` as JSBSim's FGLGear reads it: case-sensitive, ``NONE`` when absent or
    empty (an unknown name brakes nothing, as NONE does)."""
    group = contact.find("brake_group")
    return group.text if group is not None and group.text else "NONE"


def _turbine(path: Path) -> Turbine:
    root = parse(path)
    if root.tag != "turbine_engine":
        raise UnsupportedElement(root, "is not a turbine engine (the importer reads <turbine_engine> only)")
    augmented = root.find("augmented")
    if augmented is not None and augmented.number() != 0:
        raise UnsupportedElement(augmented, "an afterburner is not imported")
    # <injected>: water injection acts only while propulsion/engine[i]/injection_cmd is set (JSBSim's default
    # 0), which no input of the import sets: an injected engine is imported as JSBSim flies it uncommanded
    functions = {f.attrib.get("name", ""): f for f in root.findall("function")}
    for name in functions:
        if name not in ("IdleThrust", "MilThrust", "N2SpoolUp", "N2SpoolDown", "N1SpoolUp", "N1SpoolDown"):
            raise UnsupportedElement(functions[name], f"engine function {name!r} is not imported")
    for f in ("IdleThrust", "MilThrust"):
        if f not in functions:
            raise UnsupportedElement(root, f"lacks the {f} function")
    tsfc = root.find("tsfc")
    if tsfc is not None and tsfc.children:
        raise UnsupportedElement(tsfc, "a TSFC function is not imported (fuel flow is not modelled)")
    return Turbine(
        name=root.attrib.get("name", path.stem), file=str(path),
        mil_thrust=root.require("milthrust").number() * LBF,
        bypass_ratio=_plain(root, "bypassratio", 0.0), bleed=_plain(root, "bleed", 0.0),
        idle_n2=_plain(root, "idlen2", 60.0), max_n2=_plain(root, "maxn2", 100.0),
        idle_thrust_table=functions["IdleThrust"], mil_thrust_table=functions["MilThrust"],
        spool_functions={k: v for k, v in functions.items() if k.startswith(("N2Spool", "N1Spool"))})


def _propulsion(node: Node, root: Path) -> tuple[list[Engine], list]:
    engines, tanks = [], []
    for child in node.children:
        if child.tag == "engine":
            turbine = _turbine(root / "engine" / f"{child.attrib['file']}.xml")
            thruster = child.require("thruster")
            if thruster.attrib.get("file") != "direct":
                raise UnsupportedElement(thruster, "only the 'direct' thruster is imported")
            orient = thruster.find("orient")
            if orient is not None and any(orient.child_si(a, "DEG", 0.0) != 0.0 for a in ("roll", "pitch", "yaw")):
                raise UnsupportedElement(orient, "a thruster tilted from the body x axis is not imported")
            engines.append(Engine(turbine, thruster.require("location").location()))
        elif child.tag == "tank":
            tanks.append((child.child_si("contents", "LBS"), child.require("location").location()))
        else:
            raise UnsupportedElement(child, "is not a propulsion element the importer reads (engine, tank)")
    return engines, tanks


def load(name_or_path: str | Path, root: str | Path | None = None, fuel: float = 1.0) -> Definition:
    """Read the aircraft ``name_or_path`` (a name under ``root``, or a file path whose engines lie in
    ``root/engine``, ``root`` then defaulting to the folder two levels above the file), every tank holding
    ``fuel`` times the file's contents (mass, CG and inertia follow)."""
    path = Path(name_or_path)
    if path.suffix != ".xml":
        path = aircraft_file(str(name_or_path), root)
    root = Path(root) if root is not None else path.parent.parent.parent
    if not (root / "engine").is_dir():
        root = default_root()
    doc = parse(path)
    if doc.tag != "fdm_config":
        raise UnsupportedElement(doc, "is not a JSBSim aircraft (<fdm_config>)")
    left_out = []
    for child in doc.children:
        if child.tag in LEFT_OUT and child.tag not in IMPORTED:
            left_out.append(child.tag)
        elif child.tag not in IMPORTED:
            raise UnsupportedElement(child, "is not a section the importer reads or knowingly leaves out")
    metrics = doc.require("metrics")
    aero_rp = next((loc.location() for loc in metrics.findall("location") if loc.attrib.get("name") == "AERORP"), None)
    if aero_rp is None:
        raise UnsupportedElement(metrics, "lacks the AERORP location")
    mb = doc.require("mass_balance")
    engines, tanks = _propulsion(doc.require("propulsion"), root)
    masses = [(mb.child_si("emptywt", "LBS"), mb.require("location").location())]
    for pm in mb.findall("pointmass"):
        if pm.find("form") is not None:
            raise UnsupportedElement(pm.find("form"), "point-mass shapes are not imported")
        masses.append((pm.child_si("weight", "LBS"), pm.require("location").location()))
    for tank_mass, where in tanks:
        masses.append((fuel * tank_mass, where))
    mass, cg, inertia = _with_inertia(mb, masses)
    contacts = tuple(Contact(c.attrib.get("name", ""), c.attrib.get("type", "BOGEY"), c.require("location").location(),
                             _brake_group(c)) for c in doc.require("ground_reactions").findall("contact"))
    fcs = doc.find("flight_control")
    components = tuple(comp for ch in (fcs.findall("channel") if fcs is not None else []) for comp in ch.children)
    aero = doc.require("aerodynamics")
    axes: dict[str, tuple[Node, ...]] = {}
    for child in aero.children:
        if child.tag == "axis":
            if any(c.tag != "function" for c in child.children if c.tag != "description"):
                bad = next(c for c in child.children if c.tag not in ("function", "description"))
                raise UnsupportedElement(bad, "is not a function of an aerodynamic axis")
            axes[child.attrib.get("name", "")] = tuple(child.findall("function"))
        elif child.tag != "function":
            raise UnsupportedElement(child, "is not an aerodynamics element the importer reads (axis, function)")
    for name, functions in axes.items():
        if name not in ("LIFT", "DRAG", "SIDE", "ROLL", "PITCH", "YAW"):
            raise UnsupportedElement(aero, f"axis {name!r}: only the LIFT, DRAG, SIDE, ROLL, PITCH, YAW axes are imported")
        for f in functions:
            if f.attrib.get("apply_at_cg") == "true":
                raise UnsupportedElement(f, "apply_at_cg is not imported")
    return Definition(
        name=doc.attrib.get("name", path.stem), file=path,
        wing_area=metrics.child_si("wingarea", "FT2"), span=metrics.child_si("wingspan", "FT"),
        chord=metrics.child_si("chord", "FT"), wing_incidence=metrics.child_si("wing_incidence", "RAD", 0.0),
        aero_rp=aero_rp, mass=mass, cg=cg, inertia=inertia, contacts=contacts, engines=tuple(engines),
        fcs_components=components, aero_functions=tuple(aero.findall("function")), axes=axes,
        left_out=tuple(dict.fromkeys(left_out)))
