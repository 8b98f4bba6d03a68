"""``mops trim jsbsim:NAME`` and ``mops linearize jsbsim:NAME``: JSBSim aircraft as model plug-ins.

Options: ``--airspeed V`` true airspeed [m/s], ``--gamma G`` [deg], ``--altitude H`` [m above sea
level, the runway at sea level], ``--flaps F`` (``fcs/flap-cmd-norm``, 0..1, default 0), ``--gear``
1 down / 0 up (default 0), ``--param NAME=VALUE`` (any parameter of the model, SI; repeatable),
``--root DIR`` (a JSBSim data folder of one's own, default the installed package's); for linearize
also ``--inputs`` and ``--outputs`` (comma lists). The trim's JSON holds the states, inputs and
outputs by name, plus ``alpha`` [rad], ``elevator`` [rad, JSBSim's sign, ``fcs/elevator-pos-rad``]
and ``throttle`` [0..1].

One plug-in object per aircraft (:class:`AircraftPlugin`); the project's ``mops.models`` entry points
name the imports validated against JSBSim (tests/test_jsbsim_validation.py): ``jsbsim:737``, ``jsbsim:787-8``,
``jsbsim:A320``, ``jsbsim:MD11``, ``jsbsim:B747`` and ``jsbsim:global5000``; any other aircraft registers with
``mops.registry.register_model("jsbsim:NAME", AircraftPlugin("NAME"))``.
"""

from __future__ import annotations

import argparse

import numpy as np

from models.jsbsim.definition import load
from models.jsbsim.model import JSBSimModel
from models.jsbsim.operating_point import trim_flight
from models.linearize import linearize as linearize_model
from models.rcam.plugin import _names, _param

__all__ = ["AircraftPlugin", "boeing_737", "boeing_787_8", "airbus_a320", "md_11", "boeing_747", "global_5000"]


class AircraftPlugin:
    """The model plug-in protocol of :mod:`mops.registry` for one JSBSim aircraft."""

    def __init__(self, name: str, root: str | None = None):
        self.name, self.root = name, root
        self._models: dict[str | None, JSBSimModel] = {}

    def model(self, root: str | None = None) -> JSBSimModel:
        """The imported model from ``root`` (default: the plug-in's own), read on first use."""
        root = root if root is not None else self.root
        if root not in self._models:
            self._models[root] = JSBSimModel(load(self.name, root))
        return self._models[root]

    @property
    def parameters(self):
        """The model's parameter table."""
        return self.model().PARAMETERS

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        """Declare the trim and linearisation options on ``parser``."""
        parser.add_argument("--airspeed", type=float, default=80.0, help="true airspeed, m/s")
        parser.add_argument("--gamma", type=float, default=0.0, help="flight path angle, deg")
        parser.add_argument("--altitude", type=float, default=300.0, help="altitude above sea level (runway), m")
        parser.add_argument("--flaps", type=float, default=0.0, help="flap command fcs/flap-cmd-norm, 0..1")
        parser.add_argument("--gear", type=int, choices=(0, 1), default=0, help="gear down 1, up 0")
        parser.add_argument("--param", type=_param, action="append", default=[], metavar="NAME=VALUE",
                            help="model parameter override (SI units), repeatable")
        parser.add_argument("--root", default=None, help="JSBSim data folder (aircraft/, engine/)")
        parser.add_argument("--inputs", type=_names, default=None, help="linearize: comma list of inputs")
        parser.add_argument("--outputs", type=_names, default=None, help="linearize: comma list of outputs/states")

    def _trim(self, args: argparse.Namespace):
        params = {"flaps": args.flaps, "gear": float(args.gear), **dict(args.param)}
        return trim_flight(self.model(args.root), args.airspeed, np.radians(args.gamma), args.altitude, params=params)

    def trim(self, args: argparse.Namespace) -> dict:
        """Trimmed states, inputs and outputs by name (SI, rad), with alpha, elevator and throttle."""
        _, point = self._trim(args)
        values = point.values()
        values.update({"throttle": values["throttle1"], "aircraft": self.name})
        return values

    def linearize(self, args: argparse.Namespace) -> dict:
        """A, B, C, D (nested lists), ``states``, ``inputs``, ``outputs`` and ``eigenvalues`` ([re, im])."""
        model, point = self._trim(args)
        sys = linearize_model(model, point, args.inputs, args.outputs)
        eig = np.linalg.eigvals(sys.A)
        eig = eig[np.lexsort((eig.imag, eig.real))]
        return {"A": sys.A.tolist(), "B": sys.B.tolist(), "C": sys.C.tolist(), "D": sys.D.tolist(),
                "states": list(sys.state_labels), "inputs": list(sys.input_labels),
                "outputs": list(sys.output_labels), "eigenvalues": [[float(e.real), float(e.imag)] for e in eig]}


boeing_737 = AircraftPlugin("737")
boeing_787_8 = AircraftPlugin("787-8")
airbus_a320 = AircraftPlugin("A320")
md_11 = AircraftPlugin("MD11")
boeing_747 = AircraftPlugin("B747")
global_5000 = AircraftPlugin("global5000")
