"""Solver back-ends as plug-ins: the registry kind ``solvers``, option schemas, status codes,
multi-start and pattern search without bounds."""

from __future__ import annotations

import sys
from importlib import metadata
from pathlib import Path

import numpy as np
import pytest

from mops import registry, solve_minmax
from mops.runfile import ConfigError, load_run
from mops.solvers.minmax import start_points
from mops.commands.runner import run
from mops.solvers import Status, solver


def _two_wells(x):
    """max((x1 - 1)^2 + x2^2, (x1 + 1)^2 + x2^2): min 1 at the origin."""
    return np.array([(x[0] - 1) ** 2 + x[1] ** 2, (x[0] + 1) ** 2 + x[1] ** 2])


@pytest.fixture
def random_entry_point(tmp_path, monkeypatch):
    """The random-search back-end declared in the entry-point group ``mops.solvers`` of a temporary
    distribution on sys.path (the shared environment's installed package is not reinstalled)."""
    dist = tmp_path / "site" / "mops_random_search-0.1.dist-info"
    dist.mkdir(parents=True)
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: mops-random-search\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text("[mops.solvers]\nrandom = random_search:SOLVER\n")
    monkeypatch.syspath_prepend(str(tmp_path / "site"))
    monkeypatch.syspath_prepend(str(Path(__file__).parent))
    assert "random" in [ep.name for ep in metadata.entry_points(group="mops.solvers")]
    yield
    registry._registered["solvers"].pop("random", None)  # loaded from the entry point on first use
    sys.modules.pop("random_search", None)


def test_a_plugin_from_the_entry_point_group_solves_and_reports_its_status(random_entry_point):
    assert {"sqp", "pattern", "random"} <= set(registry.names("solvers"))
    res = solve_minmax(_two_wells, [0.8, -0.6], bounds=[(-2, 2), (-2, 2)], method="random",
                       options={"max_evals": 40, "block": 8})
    assert res.status == Status.MAX_EVALS.value and not res.success
    assert res.nfev == 33  # x0 and four blocks of 8; the fifth block would pass the budget
    assert 1.0 < res.fun < float(np.max(_two_wells([0.8, -0.6])))
    with pytest.raises(ValueError, match="needs finite bounds"):
        solve_minmax(_two_wells, [0.8, -0.6], method="random")
    with pytest.raises(ValueError, match="unknown solver option 'ftol' for 'random' .it is an option of 'sqp'"):
        solve_minmax(_two_wells, [0.8, -0.6], bounds=[(-2, 2), (-2, 2)], method="random", options={"ftol": 1e-3})


TOY = """\
run: plugin
modules: [{modules}toy_setup]
tunables:
  a: {{start: 0.8, lower: -2.0, upper: 2.0, unit: "-"}}
  b: {{start: -0.6, lower: -2.0, upper: 2.0, unit: "-"}}
analyses:
  pt: {{function: {analysis}}}
setups:
  wells:
    tunables: [a, b]
    criteria:
      left:  {{analysis: pt, function: "toy_setup:sq_dist", args: {{a0: 1.0}}, unit: "-"}}
      right: {{analysis: pt, function: "toy_setup:sq_dist", args: {{a0: -1.0}}, unit: "-"}}
steps:
  - {{name: one, setups: [wells], solver: {solver}}}
"""


def toy(solver: str, analysis: str = '"toy_setup:point"', modules: str = "") -> str:
    """The two-wells run file with ``solver`` (flow YAML), the analysis ``pt`` and extra ``modules``."""
    return TOY.format(solver=solver, analysis=analysis, modules=modules)


def test_a_run_file_step_with_the_plugin(random_entry_point, tmp_path):
    path = tmp_path / "plugin.yaml"
    path.write_text(toy("{method: random, max_evals: 24, options: {block: 4}}"))
    step = run(path, tmp_path / "out", report=False, progress=None)["steps"][0]
    assert step["solver"] == "random" and step["status"] == "max_evals" and step["nfev"] == 21
    assert step["minmax"] < 1.8 ** 2 + 0.6 ** 2  # better than the start
    assert step["starts"] == [{"tunables": step["tunables"], "minmax": step["minmax"], "feasible": True, "nfev": 21}]


@pytest.mark.parametrize(("solver_text", "key", "message"), [
    ("{method: pattern, options: {restarts: 2}}", "steps[0].solver.options.restarts", "it is an option of 'sqp'"),
    ("{method: sqp, options: {xtol: 1.0e-3}}", "steps[0].solver.options.xtol", "it is an option of 'pattern'"),
    ("{method: sqp, options: {starts: 0}}", "steps[0].solver.options.starts", "must be an integer >= 1"),
    ("{method: simplex}", "steps[0].solver.method", "unknown solver 'simplex'"),
])
def test_solver_options_are_checked_at_load_with_file_line_key(tmp_path, solver_text, key, message):
    path = tmp_path / "bad.yaml"
    path.write_text(toy(solver_text))
    sys.path.insert(0, str(Path(__file__).parent))
    try:
        with pytest.raises(ConfigError) as err:
            load_run(path)
    finally:
        sys.path.remove(str(Path(__file__).parent))
    assert f"{path}:15: {key}: " in str(err.value) and message in str(err.value)


def test_builtin_capabilities():
    assert not solver("sqp").capabilities.needs_finite_bounds and solver("sqp").capabilities.deterministic
    assert not solver("pattern").capabilities.needs_finite_bounds


def test_start_points_are_sobol_in_the_given_dimension_order():
    x0, lo, hi = np.array([0.5, 0.5, 0.5]), np.zeros(3), np.ones(3)
    plain = start_points(x0, lo, hi, 5, seed=3)
    swapped = start_points(x0, lo, hi, 5, seed=3, order=[2, 0, 1])
    assert np.array_equal(plain[0], x0) and len(plain) == 5
    for a, b in zip(plain[1:], swapped[1:]):
        assert np.array_equal(b[[2, 0, 1]], a)  # variable order[k] takes Sobol dimension k
        assert np.all((a >= 0) & (a <= 1))
    assert len({p.tobytes() for p in plain}) == 5
    free = start_points(np.array([3.0]), np.array([-np.inf]), np.array([np.inf]), 3, seed=0)
    assert all(0.0 <= p[0] <= 6.0 for p in free)  # x0 +- max(1, |x0|) without bounds


def test_multistart_keeps_the_best_feasible_start_and_lists_every_start():
    # two basins: max of two shifted wells plus a bump; the start sits in the worse one
    def f(x):
        return np.array([(x[0] - 2) ** 2 * (x[0] + 2) ** 2 / 4 + 0.5 * x[0] + x[1] ** 2])
    single = solve_minmax(f, [1.5, 0.5], bounds=[(-3, 3), (-3, 3)])
    multi = solve_minmax(f, [1.5, 0.5], bounds=[(-3, 3), (-3, 3)], options={"starts": 4, "max_evals": 60})
    assert len(multi.starts) == 4 and np.array_equal(multi.starts[0].x0, [1.5, 0.5])
    assert multi.starts[0].fun == pytest.approx(single.fun, abs=1e-9)
    assert multi.fun == min(s.fun for s in multi.starts) and multi.fun < single.fun - 1.0
    assert multi.nfev == sum(s.nfev for s in multi.starts) and all(s.nfev <= 60 for s in multi.starts)


def test_pattern_search_without_bounds():
    res = solve_minmax(_two_wells, [3.0, -2.0], method="pattern", options={"max_evals": 600})
    assert res.fun == pytest.approx(1.0, abs=1e-3) and np.all(np.abs(res.x) < 0.05)
    half = solve_minmax(_two_wells, [30.0, -2.0], bounds=[(None, None), (-5.0, 5.0)], method="pattern",
                        options={"max_evals": 800})
    assert half.fun == pytest.approx(1.0, abs=1e-2)
