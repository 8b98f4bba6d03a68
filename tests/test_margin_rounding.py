"""Rounding robustness of the linear-loop criteria of every committed design (docs/regress.md, "Margins
and rounding").

For each entry of the repository's regression suite, the linear loops of its design (the analyses
read by ``criteria.linear`` functions, on the step's cases) are perturbed at the rounding level: every
entry of the plant's and the controller's A, B, C, D multiplied by (1 + 1e-12 u), u uniform in [-1, 1],
for several seeds (structural zeros stay zero, as rounding leaves them). Every linear-loop criterion
must move by less than its regress tolerance divided by ``FACTOR``: the tolerances of
``setups/regress.yaml`` are then at least ``FACTOR`` times the spread rounding causes, so a machine
with other floating-point kernels (another BLAS, no AVX-512) reproduces the baselines.

With the modal-form frequency response this replaced, the longitudinal SCA's tailplane-loop margins
(gmAD 9.6 / 16.7 dB and pmAD 135 / 166 deg between two BLAS kernels) moved by several dB and tens of
degrees under these perturbations.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import control
import numpy as np
import pytest

from criteria.linear import clear_cache
from criteria.types import LinearLoop
from mops.runfile import load_run
from mops.engine.problem import build_step
from mops.record.reader import result_tunables
from mops.commands.regress import _tolerance, load_suite

SETUPS = Path(__file__).resolve().parents[1] / "setups"
SUITE = SETUPS / "regress.yaml"
RELATIVE = 1e-12  # the perturbation's size, relative to each matrix entry [-]
SEEDS = range(4)
FACTOR = 10.0  # regress tolerance / rounding spread, at least


def _perturbed(sys: control.StateSpace, rng: np.random.Generator) -> control.StateSpace:
    def jitter(m: np.ndarray) -> np.ndarray:
        m = np.asarray(m, dtype=float)
        return m * (1.0 + RELATIVE * rng.uniform(-1.0, 1.0, m.shape))

    return control.ss(jitter(sys.A), jitter(sys.B), jitter(sys.C), jitter(sys.D), inputs=sys.input_labels,
                      outputs=sys.output_labels, states=sys.state_labels)


def _perturbed_result(result: LinearLoop | control.StateSpace, rng: np.random.Generator):
    if isinstance(result, LinearLoop):
        return LinearLoop(_perturbed(result.plant, rng), _perturbed(result.controller, rng))
    return _perturbed(result, rng)


def _problems() -> Iterator[tuple[str, str, object, dict[str, float], list]]:
    """(entry, design, step problem, point, linear-loop criteria) of every suite design that has any."""
    suite = load_suite(SUITE)
    for name, entry in suite.entries.items():
        loaded = load_run(SETUPS / entry.run)
        steps = [s.name for s in loaded.config.steps]
        step = steps[entry.step] if isinstance(entry.step, int) else entry.step or steps[-1]
        for dname, design in entry.designs.items():
            tunables = (dict(design.tunables) if design.tunables is not None
                        else result_tunables(SETUPS / str(design.result), step))
            point = {n: t.start for n, t in loaded.config.tunables.items()} | tunables
            problem = build_step(loaded, steps.index(step), point)
            linear = [c for c in problem.criteria if c.spec.startswith("criteria.linear:")]
            if linear:
                yield name, dname, problem, point, linear


PROBLEMS = list(_problems())


def test_the_suite_has_linear_loop_criteria() -> None:
    assert {p[0] for p in PROBLEMS} >= {"example", "sca_lateral", "sca_longitudinal", "autoland"}


@pytest.mark.parametrize("entry,design,problem,point,linear", PROBLEMS, ids=[f"{p[0]}/{p[1]}" for p in PROBLEMS])
def test_linear_criteria_hold_under_rounding_perturbations(entry: str, design: str, problem, point: dict[str, float],
                                                           linear: list) -> None:
    tolerances = load_suite(SUITE).entries[entry]
    loops: dict[tuple[str, str], LinearLoop | control.StateSpace] = {}
    for c in linear:
        if (c.analysis, c.case) not in loops:
            spec = problem.analyses[c.analysis]
            case = problem.cases[c.case]
            given = spec.inputs(point, problem.held.values)  # what the engine passes the analysis
            loops[(c.analysis, c.case)] = (spec.call([given], [case], **spec.args)[0] if spec.batched
                                           else spec.call(given, case, **spec.args))
    checked = 0
    for (analysis, case), loop in loops.items():
        variants = [loop] + [_perturbed_result(loop, np.random.default_rng(seed)) for seed in SEEDS]
        on_loop = [c for c in linear if (c.analysis, c.case) == (analysis, case)]
        values = np.empty((len(variants), len(on_loop)))
        for i, variant in enumerate(variants):
            clear_cache()
            values[i] = [float(c.function(variant, **c.args)) for c in on_loop]
        for c, v in zip(on_loop, values.T, strict=True):
            tol = _tolerance(tolerances, c.key)
            scaled = np.array([float(c.scaling(x)) for x in v])
            for what, x, floor in (("value", v, tol.abs), ("scaled value", scaled, tol.scaled)):
                spread, allowed = float(x.max() - x.min()), (floor + tol.rel * abs(float(x[0]))) / FACTOR
                assert spread <= allowed, (
                    f"{entry}/{design} {c.key} on {case}: its {what} moves by {spread:.3g} under relative "
                    f"{RELATIVE:g} perturbations ({x.min():.6g} .. {x.max():.6g}); regress tolerance / "
                    f"{FACTOR:g} = {allowed:.3g}")
            checked += 1
    assert checked == len(linear)
