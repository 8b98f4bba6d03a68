"""Exact step responses (models/lti.py) against scipy and python-control, and the worked example's
step analysis that uses them (setups/example.py) against the criteria library's closed loop."""

from pathlib import Path

import control
import numpy as np
import pytest
import scipy.linalg
import scipy.signal
import yaml

from criteria.loops import closed_loop
from models.lti import step_states
from mops.core.cases import Case
from mops.runfile import ConfigError, load_run
from setups.example import linear_loop, step_response

EXAMPLE = Path(__file__).resolve().parents[1] / "setups" / "example.yaml"


def _random_system(rng: np.random.Generator, n: int, shift: float) -> tuple[np.ndarray, np.ndarray]:
    a = rng.normal(size=(n, n)) + shift * np.eye(n)
    return a, rng.normal(size=n)


@pytest.mark.parametrize("n, shift", [(1, -1.0), (3, -2.0), (7, -3.0), (5, 0.5)])  # the last one unstable
def test_step_states_match_scipy_lsim(n, shift):
    a, b = _random_system(np.random.default_rng(n), n, shift)
    t = np.linspace(0.0, 3.0, 301)
    _, _, ref = scipy.signal.lsim((a, b[:, None], np.eye(n), np.zeros((n, 1))), np.ones_like(t), t)
    x = step_states(a, b, t)
    assert x.shape == (n, t.size)
    np.testing.assert_allclose(x, ref.reshape(t.size, n).T, rtol=0.0, atol=1e-9 * np.abs(ref).max())


def test_step_states_match_control_forced_response_with_integrator():
    """A singular A (a pure integrator in the loop) is exact too: x = b t for the integrator state."""
    a = np.array([[0.0, 1.0, 0.0], [0.0, -1.0, 2.0], [0.0, -4.0, -0.4]])
    b = np.array([0.0, 0.0, 3.0])
    t = np.arange(0.0, 5.0 + 0.005, 0.01)
    ref = control.forced_response(control.ss(a, b[:, None], np.eye(3), 0), T=t, U=np.ones_like(t))
    np.testing.assert_allclose(step_states(a, b, t), ref.outputs, atol=1e-9 * np.abs(ref.outputs).max())


def test_step_states_defective_matrix_closed_form():
    """A Jordan block (defective A): x(t) = A^-1 (exp(A t) - I) b."""
    a = np.array([[-2.0, 1.0], [0.0, -2.0]])
    b = np.array([0.0, 1.0])
    t = np.linspace(0.0, 2.0, 201)
    exact = np.array([np.linalg.solve(a, (scipy.linalg.expm(a * tk) - np.eye(2)) @ b) for tk in t]).T
    np.testing.assert_allclose(step_states(a, b, t), exact, atol=1e-12)


@pytest.mark.parametrize("n_samples", [1, 2, 3, 64, 65, 1000])
def test_step_states_every_sample_count(n_samples):
    """The doubling fills every sample: compare with the one-step recursion x_{k+1} = A_d x_k + b_d."""
    a, b = _random_system(np.random.default_rng(0), 4, -2.0)
    t = 0.01 * np.arange(n_samples)
    ad = scipy.linalg.expm(a * 0.01)
    bd = np.linalg.solve(a, (ad - np.eye(4)) @ b)
    ref = np.zeros((4, n_samples))
    for k in range(1, n_samples):
        ref[:, k] = ad @ ref[:, k - 1] + bd
    np.testing.assert_allclose(step_states(a, b, t), ref, atol=1e-12)


def test_step_states_rejects_bad_time_grids():
    a, b = np.array([[-1.0]]), np.array([1.0])
    with pytest.raises(ValueError, match="start"):
        step_states(a, b, np.array([0.1, 0.2, 0.3]))
    with pytest.raises(ValueError, match="uniformly"):
        step_states(a, b, np.array([0.0, 0.1, 0.3]))


@pytest.mark.parametrize("params", [{"gain": 1.0, "delay_s": 0.1}, {"gain": 2.0, "delay_s": 0.0}])
def test_example_step_matches_forced_response_of_library_closed_loop(params):
    tunables, case = {"kp": 1.7, "ki": 0.9}, Case("c", params)
    r = step_response(tunables, case, t_end=20.0, n=801)
    cl = closed_loop(linear_loop(tunables, case))  # named StateSpace, python-control's time loop below
    ref = control.forced_response(cl[["y", "u"], "r"], T=r.t, U=np.ones_like(r.t))
    for i, name in enumerate(("y", "u")):
        np.testing.assert_allclose(r[name], ref.outputs[i], atol=1e-9 * np.abs(ref.outputs[i]).max())
    assert r["y"][-1] == pytest.approx(1.0, abs=1e-3)  # the integrator removes the steady error


def test_example_analyses_require_their_case_parameters(tmp_path):
    with pytest.raises(KeyError, match="delay_s"):
        step_response({"kp": 1.0, "ki": 0.5}, Case("typo", {"gain": 1.0, "delay": 0.1}))
    load_run(EXAMPLE)  # the example's cases fit the declared case_parameters
    spec = yaml.safe_load(EXAMPLE.read_text())
    spec["cases"]["nominal"]["params"] = {"gain": 1.0, "dealy_s": 0.1}
    path = tmp_path / "typo.yaml"
    path.write_text(yaml.safe_dump(spec))
    with pytest.raises(ConfigError, match="dealy_s"):
        load_run(path)
