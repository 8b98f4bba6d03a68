"""A landing from its vector of standard normals (models.landing_inputs): layout, inverse CDFs, the same
inputs as the (seed, index) path where the two draw the same numbers, and bit-for-bit replay."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import norm

from models.environment.turbulence import N_STATES
from models.landing_inputs import LandingInputs, land, parameter_values, prepare
from models.montecarlo import IntegerUniform, Normal, Uniform, draw, parameter_generator, sample_generator
from models.scenarios.landing import TURBULENCE_START_STREAM, landing_model

DURATION, X_START, SEED = 20.0, -700.0, 3  # a short final: touchdown after about 12 s
CONTINUOUS = {"mass": Uniform(100_000.0, 150_000.0), "wind_head_20ft": Normal(2.5, 3.6, -5.0, 12.8),
              "approach_speed_error": Normal(0.0, 1.3, -10.0, 10.0)}


def test_inverse_cdfs():
    dists = {"a": Uniform(2.0, 4.0), "b": Normal(1.0, 2.0), "c": IntegerUniform(2, 4), "d": Normal(0.0, 1.0, -1.0, 3.0)}
    mid = parameter_values(dists, np.zeros((1, 4)))[0]
    assert mid["a"] == 3.0 and mid["b"] == pytest.approx(1.0) and mid["c"] == 3.0
    assert mid["d"] == pytest.approx(norm.ppf((norm.cdf(-1.0) + norm.cdf(3.0)) / 2))
    z = norm.ppf((np.arange(3000) + 0.5) / 3000)  # equally likely probabilities
    values = parameter_values(dists, np.column_stack([z] * 4))
    c = np.array([v["c"] for v in values])
    assert [np.sum(c == k) for k in (2, 3, 4)] == [1000, 1000, 1000]
    d = np.array([v["d"] for v in values])
    assert d.min() >= -1.0 and d.max() <= 3.0


def test_a_parameter_stays_in_its_range_where_phi_rounds_to_one():
    """The autoland's crosswind, Normal(0, 3.6011111111111114) truncated to +-7.716666666666667 m/s: at z = 9
    Phi(z) is 1.0, and its inverse CDF at 1 rounds to 7.71666666666667, past the bound (a shifted rare-event
    draw met it); a Uniform clipped alike."""
    half = 7.716666666666667
    dists = {"wind": Normal(0.0, 3.6011111111111114, -half, half), "u": Uniform(-half, half)}
    a, b = norm.cdf([-half / 3.6011111111111114, half / 3.6011111111111114])
    assert 3.6011111111111114 * norm.ppf(a + (b - a) * 1.0) > half  # the rounding this guards against
    low, high = parameter_values(dists, np.array([[-9.0, -9.0], [9.0, 9.0]]))
    assert low == {"wind": -half, "u": -half} and high == {"wind": half, "u": half}


def test_layout_of_a_90_s_autoland_landing():
    model = landing_model()
    inputs = LandingInputs.of(model, {f"p{i}": Uniform(0, 1) for i in range(16)}, 90.0)
    assert inputs.dimension == 16 + N_STATES + 4500 * model.n_noise
    with pytest.raises(ValueError, match="normals"):
        inputs.split(np.zeros((1, 10)))


def _seed_path_normals(inputs: LandingInputs, n: int) -> np.ndarray:
    """The normals the (seed, index) path draws for landings 0 .. n - 1 of SEED, as vectors: the
    parameters' uniforms through Phi^-1, the turbulence start and the disturbance streams as drawn."""
    model = landing_model()
    zp = np.array([[norm.ppf(parameter_generator(SEED, i, name).random()) for name in inputs.parameters]
                   for i in range(n)])
    zt = np.array([sample_generator(SEED, i, TURBULENCE_START_STREAM).standard_normal(N_STATES) for i in range(n)])
    dist = model.disturbances(n, inputs.n_frames, SEED)
    return np.hstack([zp, zt, dist.reshape(n, -1)])


def test_same_inputs_as_the_seed_path_where_they_draw_the_same_numbers():
    model = landing_model()
    inputs = LandingInputs.of(model, CONTINUOUS, DURATION)
    z = _seed_path_normals(inputs, 3)
    mine = prepare(model, inputs, CONTINUOUS, z, x_start=X_START)
    seeded = model.prepare(draw(CONTINUOUS, 3, SEED), DURATION, seed=SEED, x_start=X_START)
    np.testing.assert_array_equal(mine.disturbances, seeded.disturbances)
    np.testing.assert_allclose(mine.params, seeded.params, rtol=1e-12)  # Phi(Phi^-1(u)) rounds
    np.testing.assert_allclose(mine.x0, seeded.x0, rtol=1e-7, atol=1e-9)
    np.testing.assert_array_equal(mine.trim_failed, seeded.trim_failed)


def test_a_vector_replays_bit_for_bit_in_any_batch():
    model = landing_model()
    inputs = LandingInputs.of(model, CONTINUOUS, DURATION)
    z = np.random.default_rng(5).standard_normal((3, inputs.dimension))
    together, _ = land(model, inputs, CONTINUOUS, z, x_start=X_START)
    alone, _ = land(model, inputs, CONTINUOUS, z[2:], x_start=X_START)
    assert not together.failed.any()
    for name, values in together.touchdown.items():
        assert values[2] == alone.touchdown[name][0], name
    assert len(set(together.touchdown["x_td"])) == 3  # three different landings
