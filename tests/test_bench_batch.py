"""``mops bench batch`` on a tiny batch: its keys, its pass rule, and batch = single calls bit for bit
(timings are reported, never asserted). Called through the function: the ``mops.benchmarks`` entry
point ``batch`` is declared in pyproject.toml and visible once the package is (re)installed."""

import json
import tomllib
from pathlib import Path

import pytest

from setups import bench_batch

KEYS = {"points", "samples", "prep_s", "sim_per_landing_ms", "single_s", "batch_s", "batch_jobs2_s", "overhead",
        "cores_effective", "peak_mem_mb", "identical", "pass"}


def test_bench_batch_keys_rule_and_identity():
    r = bench_batch.main(["--points", "3", "--samples", "4", "--duration", "20", "--x-start", "-700", "--repeats", "1"])
    assert set(r) == KEYS and json.loads(json.dumps(r)) == r
    assert (r["points"], r["samples"]) == (3, 4) and r["identical"] is True
    assert r["overhead"] == pytest.approx(r["batch_s"] / (3 * 4 * r["sim_per_landing_ms"] / 1e3) - 1.0, rel=1e-12)
    rule = (r["overhead"] <= 0.10 and r["cores_effective"] >= 1.7 and r["batch_jobs2_s"] <= 1.05 * r["batch_s"]
            and r["peak_mem_mb"] < 2048 and r["identical"])
    assert r["pass"] is rule


def test_declared_as_a_benchmark_entry_point():
    project = tomllib.loads((Path(__file__).parents[1] / "pyproject.toml").read_text())["project"]
    assert project["entry-points"]["mops.benchmarks"]["batch"] == "setups.bench_batch:main"
