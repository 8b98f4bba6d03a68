"""``mops bench sim`` end to end on a tiny batch: its figures and its vector path's present, the child's own peak
memory parsed."""

import subprocess
import sys

import numpy as np
import pytest

from models.bench_sim import main


# The stand-in laws only: the autoland frame takes 20 s to 36 s to compile in its two forms here, and its
# vector path is checked against the scalar one on whole landings in tests/test_vector_sim.py; the
# benchmark itself runs it (`mops bench sim`, --laws autoland by default). One tiny run for the benchmark's
# figures and its vector path's (each run compiles four simulators).
@pytest.mark.filterwarnings("ignore:All-NaN slice")  # 1 s ends before touchdown: the touchdown deviations are NaN
def test_tiny_benchmark_reports_its_figures_and_the_vector_path_s(tmp_path):
    r = main(["--n", "3", "--duration", "1", "--n-ref", "1", "--repeats", "2", "--cache-dir", str(tmp_path),
              "--laws", "standin"])
    assert r["laws"] == "standin" and r["n"] == 3 and r["ref_n"] == 1 and len(r["batch_runs_s"]) == 2
    # a fresh interpreter with numpy and CasADi loaded holds tens of MB at least, and far below a GB here
    assert 30.0 < r["peak_mem_mb"] < 1024.0
    assert r["ref_deviation"] < 1e-2 and r["ref_deviation"] == max(r["ref_dev_by_signal"].values())
    # the reported figures are the measured ones: median batch time, per landing, the ratio, the pass rule
    assert r["batch_s"] == np.median(r["batch_runs_s"]) and r["batch_per_landing_s"] == r["batch_s"] / 3
    assert r["ratio"] == pytest.approx(r["ref_per_landing_s"] / r["batch_per_landing_s"], rel=1e-12)
    assert r["pass"] == (r["batch_s"] < 4.0 and r["ratio"] >= 100.0 and r["peak_mem_mb"] < 1024.0)
    assert list(tmp_path.glob("mops_sim_*.so"))  # built in the given cache, not the user's
    # the vector path against the scalar compiled one
    assert r["vector_s"] == r["batch_s"] and r["scalar_s"] == np.median(r["scalar_runs_s"])
    assert r["speedup"] == pytest.approx(r["scalar_s"] / r["vector_s"], rel=1e-12)
    assert r["scalar_flags"] == ["-O2"] and "-ffp-contract=off" in r["vector_flags"]
    assert r["lanes"] in (2, 4, 8) and r["frame_instructions"] > 1000
    assert r["max_dev"] <= r["max_dev_all"] < 1e-9 and r["flips"] == len(r["flipped_landings"]) == 0
    ops = r["frame_instructions"] * 50 * 3 / (r["vector_s"] * r["threads"] * r["clock_hz"])
    assert r["ops_per_cycle_core"] == pytest.approx(ops, rel=1e-12)
    assert r["vector_pass"] == (r["speedup"] >= 2.5 and r["max_dev"] <= 1e-9)


def test_peak_memory_is_the_child_process_own_not_its_parents():
    """A child started from a big process (as the benchmark is from the test suite) reports its own peak:
    ru_maxrss would carry the parent's high-water mark over fork and exec."""
    ballast = np.ones(100_000_000)  # 800 MB resident in this process while the child runs
    code = "from models.bench_sim import peak_resident_mb; print(peak_resident_mb())"
    child_mb = float(subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True).stdout)
    assert 30.0 < child_mb < 0.5 * ballast.nbytes / 2**20
