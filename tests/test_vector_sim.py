"""The vectorised simulator against the scalar compiled path (CasADi's C), lane by lane and operation by operation."""

import casadi as ca
import numpy as np
import pytest

from models.jsbsim.tables import interpolate
from models.scenarios.landing import autoland_landing_model
from models.scenarios.landing import AUTOLAND_MONTE_CARLO
from models.montecarlo import draw
from models.simulation import FrameModel, Simulator
from models.vectorsim.build import TARGETS, host_targets
from models.vectorsim.codegen import CodegenError, kernel_source

OPERANDS = np.array([  # pairs (a, b): signed zeros, NaN, infinities, ties, domain edges, ordinary values
    [0.0, -0.0], [-0.0, 0.0], [np.nan, 1.0], [1.0, np.nan], [np.inf, -np.inf], [-np.inf, 2.0], [-1.5, 2.5],
    [2.5, -1.5], [0.3, 0.7], [1e300, 1e-300], [-0.5, -0.5], [0.5, 0.5], [1.0, 1.0], [-2.0, 3.0], [7.25, -0.0],
    [3.0, 0.999], [-0.999, 1e-8], [12.5, 4.0], [-12.5, 4.0], [1e-310, -3.0]])


def operation_loop() -> tuple[FrameModel, tuple[str, ...]]:
    """A frame whose logged signals are every supported operation on the operands a = d0 / d1, b = d2 / d3 of
    the frame's (finite) disturbances, so that 0 / 0, 1 / 0 and -0 / 1 give NaN, infinity and -0."""
    xc, u, p = ca.SX.sym("xc", 1), ca.SX.sym("u", 1), ca.SX.sym("p", 1)
    plant = ca.Function("plant", [xc, u, p], [0.0 * u])
    xd, d = ca.SX.sym("xd", 1), ca.SX.sym("d", 4)
    a, b = d[0] / d[1], d[2] / d[3]
    ops = {"add": a + b, "sub": a - b, "mul": a * b, "div": a / b, "neg": -a, "exp": ca.exp(a), "log": ca.log(a),
           "pow": ca.power(a, b), "constpow": ca.constpow(a, 0.3), "sqrt": ca.sqrt(a), "sq": a ** 2, "twice": 2 * a,
           "sin": ca.sin(a), "cos": ca.cos(a), "tan": ca.tan(a), "asin": ca.asin(a), "acos": ca.acos(a),
           "atan": ca.atan(a), "lt": a < b, "le": a <= b, "eq": a == b, "ne": a != b, "not": ca.logic_not(a),
           "and": ca.logic_and(a, b), "or": ca.logic_or(a, b), "floor": ca.floor(a), "ceil": ca.ceil(a),
           "fmod": ca.fmod(a, b), "fabs": ca.fabs(a), "sign": ca.sign(a), "copysign": ca.copysign(a, b),
           "if_else": ca.if_else(a, b, 0.0), "erf": ca.erf(a), "fmin": ca.fmin(a, b), "fmax": ca.fmax(a, b),
           "inv": 1.0 / a, "sinh": ca.sinh(a), "cosh": ca.cosh(a), "tanh": ca.tanh(a), "atan2": ca.atan2(a, b),
           "asinh": ca.asinh(a), "acosh": ca.acosh(a), "atanh": ca.atanh(a), "log1p": ca.log1p(a),
           "expm1": ca.expm1(a), "hypot": ca.hypot(a, b), "remainder": ca.remainder(a, b)}
    disc = ca.Function("disc", [xc, xd, d, p], [xd, 0.0 * xc[0], ca.vertcat(*ops.values())])
    return FrameModel(plant, disc, tuple(ops), n_sub=1), tuple(ops)


def _same_bits(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Elementwise: the same double bit for bit, any NaN equal to any NaN."""
    return (x.view(np.int64) == y.view(np.int64)) | (np.isnan(x) & np.isnan(y))


def _fraction(v: np.ndarray) -> np.ndarray:
    """(numerator, denominator) of each value: finite, with v = numerator / denominator in IEEE arithmetic."""
    num = np.where(np.isnan(v), 0.0, np.where(np.isinf(v), np.sign(v), v))
    return np.stack([num, np.where(np.isfinite(v), 1.0, 0.0)], axis=-1)


def _operation_results(compiled_cache, **vector):
    model, names = operation_loop()
    n, frames = 3, len(OPERANDS)
    pairs = np.concatenate([_fraction(OPERANDS[:, 0]), _fraction(OPERANDS[:, 1])], axis=1)  # (frames, 4)
    dist = np.stack([np.roll(pairs, k, axis=0) for k in range(n)])  # every lane sees every pair
    x0, params = np.zeros((2, n)), np.zeros((1, n))
    got = Simulator(model, names, frames, cache_dir=compiled_cache, **vector).run(x0, params, dist)
    ref = Simulator(model, names, frames, cache_dir=compiled_cache, backend="casadi").run(x0, params, dist)
    return names, got, ref


def test_every_operation_with_scalar_math_is_the_scalar_path_bit_for_bit(compiled_cache):
    names, got, ref = _operation_results(compiled_cache, math="scalar")
    for name in names:
        assert _same_bits(got.logs[name], ref.logs[name]).all(), (name, got.logs[name], ref.logs[name])


def test_vector_math_is_within_a_few_units_in_the_last_place(compiled_cache):
    """libmvec's functions (maximum error 4 ulp by glibc's documentation) against the C library's; every other
    operation bit for bit."""
    names, got, ref = _operation_results(compiled_cache, math="vector")
    vector_math = {"exp", "log", "pow", "constpow", "sin", "cos", "tan", "asin", "acos", "atan", "erf", "sinh", "cosh",
                   "tanh", "atan2", "asinh", "acosh", "atanh", "log1p", "expm1", "hypot"}
    for name in names:
        a, b = got.logs[name], ref.logs[name]
        if name in vector_math:
            with np.errstate(invalid="ignore"):  # inf - inf where both are infinite: compared bit for bit
                same = _same_bits(a, b) | (np.abs(a - b) <= 8 * np.spacing(np.abs(b)))
        else:
            same = _same_bits(a, b)
        assert same.all(), (name, a[~same], b[~same])


LANDING_LOG = ("h", "x", "true_Vcas", "theta", "cmd_dT_c", "meas_h_radio", "touched")


@pytest.fixture(scope="module")
def landings():
    """Five autoland landings of 80 s (touchdown and the frozen frames after it), inputs as prepared."""
    model = autoland_landing_model()
    samples = draw(AUTOLAND_MONTE_CARLO, 5, 3, parameters=model.parameters)
    return model, model.prepare(samples, 80.0, seed=3)


def test_one_landing_alone_and_in_every_lane_of_a_block_is_the_same(landings, compiled_cache):
    """Landing 0 alone (its block padded with copies of it) and at each lane of blocks with other landings,
    which touch down at other frames (so blocks mix frozen and flying lanes): identical logs and states."""
    model, b = landings
    log = LANDING_LOG
    sim = model.simulator(log, b.n_frames, compiled_cache)
    alone = sim.run(b.x0[:, :1], b.params[:, :1], b.disturbances, np.array([0]))
    others = [1, 2, 3, 4]
    for lane in range(sim.lanes):
        cols = np.array([others[(lane + j) % 4] for j in range(sim.lanes)])
        cols[lane] = 0
        block = sim.run(b.x0[:, cols], b.params[:, cols], b.disturbances, cols, n_threads=1)
        for name in log:
            np.testing.assert_array_equal(block.logs[name][lane], alone.logs[name][0], err_msg=f"{name}, lane {lane}")
        np.testing.assert_array_equal(block.x_final[:, lane], alone.x_final[:, 0])
    t_td = model.result(sim.run(b.x0, b.params, b.disturbances), b.trim_failed).touchdown["t_td"]
    assert np.all(np.isfinite(t_td)) and len(np.unique(t_td)) == 5  # each landing touched down, at its own time


def test_landings_follow_the_scalar_path(landings, compiled_cache):
    """Vector math against the scalar compiled path: every logged value within 1e-9 of the signal's largest
    magnitude (the measured deviation is about 1e-12); scalar math: bit for bit."""
    model, b = landings
    log = LANDING_LOG
    ref = model.simulator(log, b.n_frames, compiled_cache, backend="casadi").run(b.x0, b.params, b.disturbances)
    exact = model.simulator(log, b.n_frames, compiled_cache, math="scalar").run(b.x0, b.params, b.disturbances)
    fast = model.simulator(log, b.n_frames, compiled_cache).run(b.x0, b.params, b.disturbances)
    for name in log:
        np.testing.assert_array_equal(exact.logs[name], ref.logs[name])
        dev = np.max(np.abs(fast.logs[name] - ref.logs[name])) / np.max(np.abs(ref.logs[name]))
        assert dev <= 1e-9, (name, dev)
    np.testing.assert_array_equal(exact.x_final, ref.x_final)


def latched_fall() -> FrameModel:
    """A falling mass frozen once its height reaches zero (latch xd[0]); the plant has a sine of the height."""
    xc, u, p = ca.SX.sym("xc", 2), ca.SX.sym("u", 1), ca.SX.sym("p", 1)
    plant = ca.Function("plant", [xc, u, p], [u[0] * ca.vertcat(xc[1], -p[0] + 0.1 * ca.sin(xc[0]))])
    xd, d = ca.SX.sym("xd", 1), ca.SX.sym("d", 1)
    latch = ca.fmax(xd[0], ca.if_else(xc[0] <= 0, 1.0, 0.0))
    disc = ca.Function("disc", [xc, xd, d, p], [latch, 1.0 - latch, ca.vertcat(xc[0] + 0.01 * d[0], latch)])
    return FrameModel(plant, disc, ("height", "latched"), frozen_state=0)


@pytest.mark.parametrize("target", host_targets()[1:])
def test_other_instruction_sets_give_the_same_numbers(compiled_cache, target):
    """The narrower targets the host runs (down to SSE2, every x86-64 host, and generic C vectors, any host):
    the default (widest) target's numbers bit for bit with scalar math, within 1e-12 with vector math."""
    model, n, frames = latched_fall(), 11, 200
    rng = np.random.default_rng(4)
    x0 = np.vstack([rng.uniform(1.0, 4.0, n), rng.uniform(-2.0, 0.0, n), np.zeros(n)])
    params, dist = rng.uniform(5.0, 12.0, (1, n)), rng.standard_normal((n, frames, 1))
    for math in ("scalar", "vector"):
        base = Simulator(model, ["height", "latched"], frames, cache_dir=compiled_cache, math=math)
        other = Simulator(model, ["height", "latched"], frames, cache_dir=compiled_cache, math=math, target=target)
        assert other.lanes == TARGETS[target].lanes and other.name != base.name
        a, b = other.run(x0, params, dist), base.run(x0, params, dist)
        np.testing.assert_array_equal(a.logs["latched"], b.logs["latched"])
        if math == "scalar":
            np.testing.assert_array_equal(a.logs["height"], b.logs["height"])
        else:
            np.testing.assert_allclose(a.logs["height"], b.logs["height"], rtol=1e-12, atol=1e-12)
        assert a.logs["latched"][:, -1].all()  # every sample landed and froze


def table_loop() -> tuple[FrameModel, np.ndarray, np.ndarray, np.ndarray]:
    """A frame logging a synthetic 2-D table (5 x 4 breakpoints) at the plant state (a, b) that moves along a
    line through and beyond the table, in the form of the imported aircraft (:func:`models.jsbsim.tables.interpolate`)."""
    xs, ys = np.array([-2.0, -0.5, 0.0, 1.5, 4.0]), np.array([0.0, 10.0, 20.0, 50.0])
    values = np.add.outer(np.sin(xs), 0.01 * ys ** 1.5)  # (5, 4)
    xc, u, p = ca.SX.sym("xc", 2), ca.SX.sym("u", 2), ca.SX.sym("p", 1)
    plant = ca.Function("plant", [xc, u, p], [u])
    xd, d = ca.SX.sym("xd", 1), ca.SX.sym("d", 1)
    per_column = [interpolate(xc[0], xs, list(values[:, j])) for j in range(len(ys))]
    table = interpolate(xc[1], ys, per_column)
    disc = ca.Function("disc", [xc, xd, d, p], [xd, ca.vertcat(p[0], 30.0 * p[0]), ca.vertcat(xc[0], xc[1], table)])
    return FrameModel(plant, disc, ("a", "b", "table"), n_sub=1), xs, ys, values


def test_a_table_frame_compiles_to_straight_line_selects_with_the_table_values(compiled_cache):
    model, xs, ys, values = table_loop()
    kernel = kernel_source(model.discrete_part(["table"]), "table")
    assert "for (" not in kernel and "if (" not in kernel and "[" not in kernel  # no loop, branch or indexed load
    n, frames = 6, 400
    x0 = np.vstack([np.linspace(-3.0, -2.5, n), np.linspace(-5.0, 0.0, n), np.zeros(n)])
    params = np.linspace(0.5, 1.0, n)[None, :]  # a' [1/s], b' = 30 a'
    got = Simulator(model, ["a", "b", "table"], frames, cache_dir=compiled_cache).run(x0, params)
    ref = Simulator(model, ["a", "b", "table"], frames, cache_dir=compiled_cache, backend="casadi").run(x0, params)
    np.testing.assert_array_equal(got.logs["table"], ref.logs["table"])
    from scipy.interpolate import RegularGridInterpolator
    a, b = np.clip(got.logs["a"], xs[0], xs[-1]), np.clip(got.logs["b"], ys[0], ys[-1])  # the table holds its ends
    expected = RegularGridInterpolator((xs, ys), values)(np.stack([a.ravel(), b.ravel()], axis=1)).reshape(a.shape)
    np.testing.assert_allclose(got.logs["table"], expected, rtol=0, atol=1e-13)
    assert got.logs["a"].max() > xs[-1] and got.logs["b"].max() > ys[-1]  # the path leaves the table on both axes


def test_the_library_is_cached_per_model_target_and_math(compiled_cache):
    model = latched_fall()
    first = Simulator(model, ["height"], 50, cache_dir=compiled_cache)
    again = Simulator(model, ["height"], 50, cache_dir=compiled_cache)
    assert again.name == first.name and (compiled_cache / f"{first.name}.so").exists()
    assert Simulator(model, ["height"], 50, cache_dir=compiled_cache, math="scalar").name != first.name
    assert "-ffp-contract=off" in first.flags and not any("fast-math" in f for f in first.flags)


def test_an_mx_function_is_refused():
    x = ca.MX.sym("x")
    with pytest.raises(CodegenError, match="SX"):
        kernel_source(ca.Function("f", [x], [2 * x]), "f")
