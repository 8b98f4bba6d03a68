"""``mops trim rcam`` and ``mops linearize rcam``: the model plug-in (protocol in mops/registry.py).

Options (SI units except where a name says DEG): ``--airspeed V`` [m/s, TAS unless ``--cas``],
``--gamma DEG``, ``--altitude H`` (CG height above the threshold, m), ``--bank DEG`` (coordinated,
beta = 0), ``--no-ground-effect``, ``--const-density`` (the published 1.225 kg/m^3), ``--mass KG``,
``--param NAME=VALUE`` (any of ``models.rcam.aircraft.PARAMETERS``, SI; repeatable),
``--wind X Y Z`` (runway frame, m/s); for linearize also ``--inputs``, ``--outputs`` (comma
lists of names), ``--delay S`` with ``--pade-order N`` or ``--dt S`` (discrete time).
Errors (unbalanced or impossible trim, unknown or out-of-range parameter) raise ``ValueError``
subclasses with a message that names the problem. ``parameters`` is the model's parameter table: a run
file's ``uncertain_from: rcam`` takes its uncertain tolerances (``tol_*``) with their bounds as the
worst-case box (docs/worst-case.md). ``aircraft`` is the RCAM as an aircraft of the interface
(:mod:`models.rcam.interface`), which scenarios and laws find by the plug-in's name.
"""

from __future__ import annotations

import argparse

import numpy as np

from models.linearize import linearize as linearize_model
from models.parameters import ParameterError
from models.rcam import interface as aircraft
from models.rcam.aircraft import PARAMETERS as parameters
from models.rcam.operating_point import trim_flight

__all__ = ["add_arguments", "trim", "linearize", "parameters", "aircraft"]


def _param(text: str) -> tuple[str, float]:
    name, sep, value = text.partition("=")
    if not sep:
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE, got {text!r}")
    try:
        return name.strip(), float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"value of {name!r} is not a number: {value!r}") from None


def _names(text: str) -> list[str]:
    return [n.strip() for n in text.split(",") if n.strip()]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Declare the RCAM trim and linearisation options on ``parser``."""
    parser.add_argument("--airspeed", type=float, default=85.0, help="airspeed, m/s (TAS unless --cas)")
    parser.add_argument("--cas", action="store_true", help="--airspeed is calibrated airspeed")
    parser.add_argument("--gamma", type=float, default=0.0, help="flight path angle, deg")
    parser.add_argument("--altitude", type=float, default=300.0, help="CG height above the threshold, m")
    parser.add_argument("--bank", type=float, default=0.0, help="bank angle of a coordinated turn, deg")
    parser.add_argument("--no-ground-effect", dest="ground_effect", action="store_false")
    parser.add_argument("--const-density", action="store_true", help="published RCAM density 1.225 kg/m^3")
    parser.add_argument("--mass", type=float, default=None, help="aircraft mass, kg")
    parser.add_argument("--param", type=_param, action="append", default=[], metavar="NAME=VALUE",
                        help="model parameter override (SI units), repeatable")
    parser.add_argument("--wind", type=float, nargs=3, default=[0.0, 0.0, 0.0], metavar=("X", "Y", "Z"),
                        help="wind velocity in the runway frame (x landing direction, y right, z down), m/s")
    parser.add_argument("--inputs", type=_names, default=None, help="linearize: comma list of inputs")
    parser.add_argument("--outputs", type=_names, default=None, help="linearize: comma list of outputs/states")
    parser.add_argument("--delay", type=float, default=0.0, help="linearize: input delay, s")
    parser.add_argument("--pade-order", type=int, default=3, help="linearize: Pade order of the delay")
    parser.add_argument("--dt", type=float, default=None, help="linearize: sample time for a discrete model, s")


def _trim(args: argparse.Namespace):
    params = dict(args.param)
    if args.mass is not None:
        if "mass" in params:
            raise ParameterError("mass given both by --mass and --param mass=...")
        params["mass"] = args.mass
    return trim_flight(args.airspeed, np.radians(args.gamma), args.altitude, np.radians(args.bank), cas=args.cas,
                       params=params, wind=args.wind, ground_effect=args.ground_effect,
                       const_density=args.const_density)


def trim(args: argparse.Namespace) -> dict:
    """Trimmed states, commands, disturbances and outputs by name (SI, rad) as a JSON-able dict."""
    _, point = _trim(args)
    return point.values()


def linearize(args: argparse.Namespace) -> dict:
    """A, B, C, D (nested lists), ``states``, ``inputs``, ``outputs``, ``eigenvalues`` ([re, im]) and ``dt``."""
    model, point = _trim(args)
    sys = linearize_model(model, point, args.inputs, args.outputs, delay=args.delay,
                          pade_order=args.pade_order, dt=args.dt)
    eig = np.linalg.eigvals(sys.A)
    eig = eig[np.lexsort((eig.imag, eig.real))]
    return {"A": sys.A.tolist(), "B": sys.B.tolist(), "C": sys.C.tolist(), "D": sys.D.tolist(),
            "states": list(sys.state_labels), "inputs": list(sys.input_labels),
            "outputs": list(sys.output_labels), "eigenvalues": [[float(e.real), float(e.imag)] for e in eig],
            "dt": args.dt}
