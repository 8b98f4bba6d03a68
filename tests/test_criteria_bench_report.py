"""What the criteria benchmark prints and reports is what it measured, on the response it states."""

import numpy as np
import pytest
from scipy import signal
from scipy.linalg import expm

from criteria import bench
from criteria import time as tm


def test_benchmark_step_response_is_the_stated_second_order_step():
    """zeta = 0.5, wn = 2 rad/s, 0.1 at t = 1 s (bench doc): scipy's step of wn^2 / (s^2 + 2 zeta wn s + wn^2)."""
    resp = bench._step_response()
    after = resp.t >= 1.0
    tau = resp.t[after] - 1.0
    ss = signal.tf2ss([4.0], [1.0, 2.0, 4.0])
    a, b, c = (np.asarray(m) for m in ss[:3])
    # unit step from rest: y(tau) = C A^-1 (e^(A tau) - I) B
    y = [(c @ np.linalg.solve(a, (expm(a * s) - np.eye(2)) @ b)).item() for s in tau]
    np.testing.assert_allclose(resp["y"][after], 0.1 * np.array(y), atol=1e-12)
    assert np.all(resp["y"][~after] == 0.0)
    metrics = {name: fn() for name, fn in bench._step_metrics(resp).items()}
    assert set(metrics) <= set(dir(tm)) and len(metrics) == 15  # each named after its criteria.time function
    assert all(isinstance(v, float) and np.isfinite(v) for v in metrics.values())
    assert metrics["overshoot"] == pytest.approx(100 * np.exp(-np.pi * 0.5 / np.sqrt(0.75)), abs=0.05)  # 16.3 %
    assert metrics["peak_time"] == pytest.approx(np.pi / np.sqrt(3.0), abs=0.02)  # pi / wd after the command
    assert metrics["coupling"] == pytest.approx(0.3 * resp["y"].max() / 0.1, rel=1e-5)  # peak of x per command


def test_printed_tables_and_summary_are_the_measured_numbers(capsys):
    result = bench.main(["--repeats", "3"])
    err = capsys.readouterr().err
    for table in ("linear_ms", "step_ms"):
        for name, ms in result[table].items():
            assert f"{name:<28} {ms:10.4f}" in err, name
    assert result["margin_call_ms"] == np.median(
        [v for k, v in result["linear_ms"].items() if k.startswith(("gain_", "phase_"))])
    assert (f"slowest step metric {result['step_metric_ms']:.4f} ms (target < 0.1)" in err
            and f"max margin deviation {result['max_margin_deviation']}" in err)
    assert f"over {result['crossover_phase_margins_compared']} break points" in err
