"""The criteria benchmark runs and its accuracy figures hold (timings are reported, never asserted)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from criteria import bench


@pytest.fixture(scope="module")
def result() -> dict:
    return bench.main(["--repeats", "3"])


def test_bench_runs_and_margins_match_python_control(result: dict) -> None:
    json.dumps(result)  # the CLI prints it as one JSON line
    assert result["closed_loop_stable"] is True
    assert result["margins_compared"] == 8
    assert result["margin_disagreements"] == 0
    assert result["max_margin_deviation"] < 1e-6
    assert result["max_margin_deviation_all_break_points"] < 1e-6
    assert result["max_nyquist_distance_deviation_dense"] < 1e-6
    # timings are reported against their stated targets, never asserted; the summary figures are the
    # ones measured: the slowest step metric is named and is the largest of the per-metric timings
    assert (result["linear_set_target_ms"], result["step_metric_target_ms"]) == (5.0, 0.1)
    assert result["step_metric_ms"] == max(result["step_ms"].values())
    assert result["step_ms"][result["step_metric_slowest"]] == result["step_metric_ms"]
    assert result["margins_compared"] == result["gain_margins_compared"] + result["phase_margins_compared"]


def test_crossover_loop_compares_phase_margins(result: dict) -> None:
    assert result["crossover_closed_loop_stable"] is True
    assert result["crossover_closed_loop_max_real_part"] < 0.0
    assert result["crossover_phase_margins_compared"] > 0  # the comparison is not vacuous
    assert result["crossover_margin_disagreements"] == 0  # no crossover found by one side only
    assert result["max_phase_margin_deviation"] < 1e-6
    assert result["crossover_max_margin_deviation"] < 1e-6
    assert result["crossover_max_nyquist_distance_deviation_dense"] < 1e-6


def test_bench_loop_leaves_global_random_state_alone() -> None:
    np.random.seed(12345)
    expected = np.random.random(3)
    np.random.seed(12345)
    bench.bench_loop()
    assert np.array_equal(np.random.random(3), expected)


def test_bench_loop_is_the_same_plant_every_call() -> None:
    a, b = bench.bench_loop(), bench.bench_loop(bench.CROSSOVER_CONTROLLER_GAIN)
    assert np.array_equal(a.plant.A, b.plant.A) and np.array_equal(a.plant.B, b.plant.B)
    assert np.array_equal(b.controller.D, bench.CROSSOVER_CONTROLLER_GAIN * np.eye(4))
