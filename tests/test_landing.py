"""The production landing model: compiled batch against the reference path, latches, bad input."""

import numpy as np
import pytest

from criteria.montecarlo import failed_fraction, mean
from criteria.types import SampleSet
from models.environment.ils import glide_slope_error
from models.environment.runway import surface_height
from models.environment.wind import mean_wind
from models.scenarios.landing import AUTOLAND_MONTE_CARLO, landing_model
from models.montecarlo import draw
from models.parameters import ParameterError
from models.rcam import aircraft
from models.simulation import SimulationResult

LOG = ["x", "h", "true_Vcas", "meas_gs_dev", "meas_h_radio", "cmd_dT_c", "cmd_dth1_c", "wind_x",
       "gear_clearance", "x_gear", "touched"]
START = -700.0  # m before the threshold: a short final, touchdown after about 12 s
DURATION = 20.0  # s


@pytest.fixture(scope="module")
def model():
    return landing_model()


@pytest.fixture(scope="module")
def samples(model):
    return draw(AUTOLAND_MONTE_CARLO, 3, seed=7, parameters=model.parameters)


@pytest.fixture(scope="module")
def batch(model, samples, compiled_cache):
    return model.simulate(samples, DURATION, seed=7, log=LOG, x_start=START, cache_dir=compiled_cache)


def test_batch_equals_numpy_reference(model, samples, batch):
    ref = model.simulate(samples, DURATION, seed=7, log=LOG, x_start=START, reference="rk4")
    for name in LOG:
        scale = np.max(np.abs(ref.logs[name]), axis=1, keepdims=True) + 1e-12
        assert np.max(np.abs(batch.logs[name] - ref.logs[name]) / scale) < 1e-9, name
    for name, v in batch.touchdown.items():
        np.testing.assert_allclose(v, ref.touchdown[name], rtol=1e-9, err_msg=name)
    # the three landings differ (per-sample parameters and disturbances reached the samples)
    assert np.ptp(batch.touchdown["x_td"]) > 1.0 and np.ptp(batch.logs["wind_x"][:, 0]) > 0.5


def test_touchdown_latch_matches_the_logged_gear_path(batch):
    td = batch.touchdown
    assert not batch.failed.any()
    for i in range(3):
        c, xg, t = batch.logs["gear_clearance"][i], batch.logs["x_gear"][i], batch.t
        k = int(np.argmax(c <= 0.0))  # first frame on or below the runway surface
        assert k > 0 and c[k - 1] > 0.0
        s = c[k - 1] / (c[k - 1] - c[k])
        assert td["x_td"][i] == pytest.approx(xg[k - 1] + s * (xg[k] - xg[k - 1]), abs=1e-9)
        assert td["t_td"][i] == pytest.approx(t[k - 1] + s * (t[k] - t[k - 1]), abs=1e-9)
        # frozen after touchdown, and the HTP60 value is the clearance where the gear passes 60 m
        assert np.all(batch.logs["x"][i, k + 1:] == batch.logs["x"][i, k + 1])
        if td["x_td"][i] > 60.0:
            assert td["htp60"][i] == pytest.approx(np.interp(60.0, xg[:k], c[:k]), abs=1e-9)
        assert 0.0 < td["vz_td"][i] < 5.0


def test_every_sample_starts_trimmed_on_its_own_glide_path(model, samples):
    """Checked on the simulation's own aircraft function (backlash and limits on) in the sample's mean wind."""
    params = model.parameter_matrix(samples)
    x0, trim_failed = model.initial_state(params, START)
    assert not trim_failed.any()
    ac = aircraft.aircraft_function()
    for i in range(len(samples)):
        p = dict(zip(model.parameters.names, params[:, i]))
        x = dict(zip(aircraft.STATE_NAMES, x0[:model.nxc, i]))
        h_ground = float(surface_height(x["x"], p))
        wind = [float(w) for w in mean_wind(x["h"] - h_ground, p)] + [0.0]
        u = [x["dA"], x["dT"], x["dR"], x["thr1"], x["thr2"]]
        p_aircraft = [p[n] for n in aircraft.PARAMETERS.names]
        xdot, y = (np.array(v).ravel() for v in ac(x0[:model.nxc, i], u, wind, p_aircraft, h_ground))
        out = dict(zip(aircraft.OUTPUT_NAMES, y))
        steady = [k for k, n in enumerate(aircraft.STATE_NAMES) if n not in ("x", "y", "h")]
        assert np.max(np.abs(xdot[steady])) < 1e-8
        v_app = p["approach_speed_ref"] * np.sqrt(p["mass"] / p["approach_speed_mass"]) + p["approach_speed_error"]
        assert out["Vcas"] == pytest.approx(v_app, abs=1e-8)
        assert out["gamma"] == pytest.approx(-p["glide_path_angle"] * (1 + p["gs_beam_bias_ratio"]), abs=1e-9)
        assert float(glide_slope_error(out["x_ils"], out["y_ils"], out["h_ils"], p)) == pytest.approx(0.0, abs=1e-9)
        assert (x["x"], x["y"], out["chi"], out["beta"]) == pytest.approx((START, 0.0, 0.0, 0.0), abs=1e-9)
        assert x["thr1"] == x["thr2"] == pytest.approx(x["dth1"], abs=1e-12)


def test_unknown_and_out_of_range_parameters_raise(model, compiled_cache):
    with pytest.raises(ParameterError, match="unknown model parameter 'mas'"):
        model.simulate([{"mas": 1.2e5}], 1.0, cache_dir=compiled_cache)
    with pytest.raises(ParameterError, match="outside its range"):
        model.simulate([{"mass": 2.0e5}], 1.0, cache_dir=compiled_cache)


def test_unflyable_samples_are_flagged_not_reported(model, compiled_cache):
    # sample 1 cannot trim (the throttle is stuck at idle); a 4 s run ends before any touchdown
    samples = [{}, {"max_throttle": 0.5 * np.pi / 180}, {}]
    _, trim_failed = model.initial_state(model.parameter_matrix(samples), START)
    assert trim_failed.tolist() == [False, True, False]
    short = model.simulate(samples, 4.0, log=["h"], x_start=START, cache_dir=compiled_cache)
    assert short.failed.all() and np.all(np.isnan(short.touchdown["x_td"]))
    full = model.simulate(samples, DURATION, log=["h"], x_start=START, cache_dir=compiled_cache)
    assert full.failed.tolist() == [False, True, False]
    assert np.isnan(full.touchdown["vz_td"][1]) and np.isfinite(full.touchdown["vz_td"][0])
    # plain data that a set-up wraps for the criteria
    td = SampleSet(full.touchdown, full.failed)
    assert failed_fraction(td, "x_td") == pytest.approx(1 / 3)
    assert mean(td, "x_td") == pytest.approx(np.mean(full.touchdown["x_td"][[0, 2]]), rel=1e-12)


def test_landing_i_is_the_same_in_a_smaller_batch(model, samples, batch, compiled_cache):
    """Common random numbers: parameters, turbulence and noise of landing i depend on (seed, i) only."""
    d5 = model.disturbances(5, 50, seed=7)
    np.testing.assert_array_equal(model.disturbances(3, 50, seed=7), d5[:3])
    np.testing.assert_array_equal(model.disturbances(2, 50, seed=7, first=3), d5[3:])
    two = model.simulate(samples[:2], DURATION, seed=7, log=LOG, x_start=START, cache_dir=compiled_cache)
    for name in LOG:
        np.testing.assert_array_equal(two.logs[name], batch.logs[name][:2])


def test_prepare_gives_landing_i_the_same_inputs_in_any_batch(model, samples):
    """One set-up path for simulate and the benchmark: landing i's inputs depend on (seed, i) only."""
    whole = model.prepare(samples, 1.0, seed=7, x_start=START)
    tail = model.prepare(samples[1:], 1.0, seed=7, first=1, x_start=START)
    assert whole.n_frames == tail.n_frames == 50 and whole.disturbances.shape[0] == 3
    np.testing.assert_array_equal(tail.params, whole.params[:, 1:])
    np.testing.assert_array_equal(tail.x0, whole.x0[:, 1:])
    np.testing.assert_array_equal(tail.disturbances, whole.disturbances[1:])
    np.testing.assert_array_equal(tail.trim_failed, whole.trim_failed[1:])
    assert np.ptp(whole.x0[:model.nxc], axis=1).max() > 0.1  # the samples' starts differ


def test_a_diverged_landing_is_flagged(model, batch):
    """A non-finite state anywhere (here injected into landing 1) flags that landing only."""
    x_final = batch.raw.x_final.copy()
    x_final[0, 1] = np.nan
    logs = {k: v.copy() for k, v in batch.raw.logs.items()}
    res = model.result(SimulationResult(logs, x_final), np.zeros(3, dtype=bool))
    assert res.failed.tolist() == [False, True, False]
    assert np.isnan(res.touchdown["x_td"][1]) and np.isfinite(res.touchdown["x_td"][[0, 2]]).all()
