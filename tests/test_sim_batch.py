"""Compiled batched simulation against the per-sample numpy RK4 reference path (toy closed loop)."""

import casadi as ca
import numpy as np
import pytest

from models.simulation import FrameModel, SimulationError, Simulator, simulate_reference


def toy_loop() -> FrameModel:
    """Damped pendulum (states angle, rate) with a PI controller on a noisy, quantised angle sample.

    Parameters per sample: length [m], damping [1/s], gains kp [N m/rad], ki [N m/(rad s)], reference [rad].
    """
    xc = ca.SX.sym("xc", 2)
    u = ca.SX.sym("u")
    p = ca.SX.sym("p", 5)
    length, damp = p[0], p[1]
    plant = ca.Function("plant", [xc, u, p], [ca.vertcat(xc[1], -9.81 / length * ca.sin(xc[0]) - damp * xc[1] + u)])
    xd = ca.SX.sym("xd", 2)  # integrator state, last command
    d = ca.SX.sym("d", 1)
    meas = 1e-4 * ca.floor((xc[0] + 0.01 * d[0]) / 1e-4 + 0.5)
    err = p[4] - meas
    integ = xd[0] + 0.02 * err
    cmd = ca.fmin(ca.fmax(p[2] * err + p[3] * integ, -5.0), 5.0)  # limiter
    mode = ca.if_else(meas > 0.5 * p[4], 1.0, 0.0)
    disc = ca.Function("disc", [xc, xd, d, p], [ca.vertcat(integ, cmd), cmd, ca.vertcat(xc[0], xc[1], cmd, mode)])
    return FrameModel(plant, disc, ("angle", "rate", "cmd", "mode"))


def cases(n: int, n_frames: int, seed: int = 3):
    rng = np.random.default_rng(seed)
    params = np.vstack([rng.uniform(0.5, 2.0, n), rng.uniform(0.1, 1.0, n), rng.uniform(2, 8, n),
                        rng.uniform(0.5, 3, n), rng.uniform(0.1, 0.6, n)])
    x0 = np.vstack([rng.uniform(-0.3, 0.3, (2, n)), np.zeros((2, n))])
    dist = rng.standard_normal((n, n_frames, 1))
    return x0, params, dist


def test_batch_equals_reference_per_sample(compiled_cache):
    model, log, n_frames = toy_loop(), ["angle", "cmd", "mode"], 300
    x0, params, dist = cases(7, n_frames)
    sim = Simulator(model, log, n_frames, cache_dir=compiled_cache, chunk=50)
    got = sim.run(x0, params, dist)
    ref = simulate_reference(model, log, n_frames, x0, params, dist)
    for name in log:
        assert got.logs[name].shape == (7, n_frames)
        scale = np.max(np.abs(ref.logs[name]), axis=1, keepdims=True) + 1e-300
        assert np.max(np.abs(got.logs[name] - ref.logs[name]) / scale) < 1e-9, name
    np.testing.assert_allclose(got.x_final, ref.x_final, rtol=1e-9, atol=1e-12)
    # the samples really differ (parameters were not shared across the batch)
    assert np.ptp(got.logs["angle"][:, -1]) > 0.05
    assert not got.failed.any()


@pytest.mark.parametrize("n_frames, chunk", [(1009, 100), (7, 100)])
def test_frame_count_not_a_multiple_of_the_chunk(compiled_cache, n_frames, chunk):
    """A prime frame count runs as full chunks plus a shorter last one (or one short chunk), still exact."""
    model, log = toy_loop(), ["angle", "cmd"]
    x0, params, dist = cases(3, n_frames, seed=5)
    got = Simulator(model, log, n_frames, cache_dir=compiled_cache, chunk=chunk).run(x0, params, dist)
    ref = simulate_reference(model, log, n_frames, x0, params, dist)
    for name in log:
        assert got.logs[name].shape == (3, n_frames)
        scale = np.max(np.abs(ref.logs[name]), axis=1, keepdims=True) + 1e-300
        assert np.max(np.abs(got.logs[name] - ref.logs[name]) / scale) < 1e-9, name
    np.testing.assert_allclose(got.x_final, ref.x_final, rtol=1e-9, atol=1e-12)  # the state after the last frame


def test_sample_does_not_depend_on_batch_size_or_threads(compiled_cache):
    model, n_frames = toy_loop(), 120
    x0, params, dist = cases(5, n_frames)
    many = Simulator(model, ["angle"], n_frames, cache_dir=compiled_cache).run(x0, params, dist)
    serial = Simulator(model, ["angle"], n_frames, cache_dir=compiled_cache, n_threads=1)
    one = serial.run(x0[:, 3:4], params[:, 3:4], dist[3:4])
    np.testing.assert_array_equal(many.logs["angle"][3], one.logs["angle"][0])


def test_library_is_cached_on_disk(compiled_cache):
    model = toy_loop()
    first = Simulator(model, ["rate"], 60, cache_dir=compiled_cache)
    again = Simulator(model, ["rate"], 60, cache_dir=compiled_cache)
    assert again.name == first.name and (compiled_cache / f"{first.name}.so").exists()
    other = Simulator(model, ["cmd"], 60, cache_dir=compiled_cache)
    assert other.name != first.name


def test_bad_inputs_raise(compiled_cache):
    model = toy_loop()
    with pytest.raises(SimulationError, match="unknown signal"):
        Simulator(model, ["speed"], 10, cache_dir=compiled_cache)
    sim = Simulator(model, ["angle"], 10, cache_dir=compiled_cache)
    x0, params, dist = cases(2, 10)
    with pytest.raises(SimulationError, match="params must have shape"):
        sim.run(x0, params[:3], dist)
    with pytest.raises(SimulationError, match="disturbances"):
        sim.run(x0, params, dist[:, :5])
    params[0, 0] = np.nan
    with pytest.raises(SimulationError, match="finite"):
        sim.run(x0, params, dist)


def test_diverging_sample_is_flagged(compiled_cache):
    model, n_frames = toy_loop(), 200
    x0, params, dist = cases(3, n_frames)
    params[1, 1] = -300.0  # strongly negative damping: sample 1 overflows
    res = Simulator(model, ["angle"], n_frames, cache_dir=compiled_cache).run(x0, params, dist)
    ref = simulate_reference(model, ["angle"], n_frames, x0, params, dist)
    assert res.failed.tolist() == [False, True, False]
    assert ref.failed.tolist() == [False, True, False]


def latched_loop() -> FrameModel:
    """A falling mass (height, speed) that is frozen once its height reaches zero (latch state xd[0])."""
    xc, u, p = ca.SX.sym("xc", 2), ca.SX.sym("u", 1), ca.SX.sym("p", 1)
    plant = ca.Function("plant", [xc, u, p], [u[0] * ca.vertcat(xc[1], -p[0])])
    xd, d = ca.SX.sym("xd", 1), ca.SX.sym("d", 1)
    latch = ca.fmax(xd[0], ca.if_else(xc[0] <= 0, 1.0, 0.0))
    disc = ca.Function("disc", [xc, xd, d, p], [latch, 1.0 - latch, ca.vertcat(xc[0], latch + 0 * d[0])])
    return FrameModel(plant, disc, ("height", "latched"), frozen_state=0)


def test_frozen_frames_are_skipped_exactly(compiled_cache):
    model, n_frames = latched_loop(), 150
    x0 = np.array([[3.0, 1.0], [0.0, -2.0], [0.0, 0.0]])  # two samples: heights 3 and 1 m
    params = np.array([[9.81, 3.0]])
    got = Simulator(model, ["height", "latched"], n_frames, cache_dir=compiled_cache).run(x0, params)
    ref = simulate_reference(model, ["height", "latched"], n_frames, x0, params)
    np.testing.assert_allclose(got.logs["height"], ref.logs["height"], rtol=1e-12, atol=1e-14)
    np.testing.assert_array_equal(got.logs["latched"], ref.logs["latched"])
    assert got.logs["latched"][:, -1].tolist() == [1.0, 1.0]  # both reached the ground and stayed there
    assert np.ptp(got.logs["height"][:, -20:], axis=1).max() == 0.0


def test_shared_samples_by_index_equal_the_expanded_disturbances(compiled_cache):
    """M designs x S samples: the disturbances of the S samples once plus a per-column sample index give
    the numbers of the fully expanded (M S) disturbances, bit for bit, on any thread count."""
    model, n_frames = toy_loop(), 80
    x0, params, dist = cases(3, n_frames, seed=9)  # 3 distinct samples
    sample = np.array([0, 1, 2, 2, 0, 1, 0, 1, 2, 1, 2])  # 11 columns, blocks of 8: copied and in-place rows
    sim = Simulator(model, ["angle", "cmd"], n_frames, cache_dir=compiled_cache)
    cols_x0, cols_p = x0[:, sample], params[:, sample] * np.linspace(1.0, 1.2, sample.size)  # designs differ
    expanded = sim.run(cols_x0, cols_p, dist[sample])
    for threads in (1, 2):
        shared = sim.run(cols_x0, cols_p, dist, sample, n_threads=threads)
        for name in ("angle", "cmd"):
            np.testing.assert_array_equal(shared.logs[name], expanded.logs[name])
        np.testing.assert_array_equal(shared.x_final, expanded.x_final)
    with pytest.raises(SimulationError, match="sample indices must lie in"):
        sim.run(cols_x0, cols_p, dist, sample + 1)
    with pytest.raises(SimulationError, match="integer indices"):
        sim.run(cols_x0, cols_p, dist, sample[:4])
