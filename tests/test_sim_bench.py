"""``mops bench sim`` end to end on a tiny batch: figures present, the child's own peak memory parsed."""

import subprocess
import sys

import numpy as np
import pytest

from models.bench_sim import main


# The stand-in laws only: the autoland frame takes 20 s to 36 s to compile in its two forms here, and its
# vector path is checked against the scalar one on whole landings in tests/test_vector_sim.py; the
# benchmark itself runs it (`mops bench sim`, --laws autoland by default).
@pytest.mark.filterwarnings("ignore:All-NaN slice")  # 1 s ends before touchdown: the touchdown deviations are NaN
@pytest.mark.parametrize("laws", ["standin"])
def test_tiny_benchmark_reports_its_figures(tmp_path, laws):
    r = main(["--n", "2", "--duration", "1", "--n-ref", "1", "--repeats", "1", "--cache-dir", str(tmp_path),
              "--laws", laws])
    assert r["laws"] == laws and r["n"] == 2 and r["ref_n"] == 1 and len(r["batch_runs_s"]) == 1
    # a fresh interpreter with numpy and CasADi loaded holds tens of MB at least, and far below a GB here
    assert 30.0 < r["peak_mem_mb"] < 1024.0
    assert r["ref_deviation"] < 1e-2 and r["ref_deviation"] == max(r["ref_dev_by_signal"].values())
    # the reported figures are the measured ones: median batch time, per landing, the ratio, the pass rule
    assert r["batch_s"] == np.median(r["batch_runs_s"]) and r["batch_per_landing_s"] == r["batch_s"] / 2
    assert r["ratio"] == pytest.approx(r["ref_per_landing_s"] / r["batch_per_landing_s"], rel=1e-12)
    assert r["pass"] == (r["batch_s"] < 4.0 and r["ratio"] >= 100.0 and r["peak_mem_mb"] < 1024.0)
    assert list(tmp_path.glob("mops_sim_*.so"))  # built in the given cache, not the user's


def test_peak_memory_is_the_child_process_own_not_its_parents():
    """A child started from a big process (as the benchmark is from the test suite) reports its own peak:
    ru_maxrss would carry the parent's high-water mark over fork and exec."""
    ballast = np.ones(100_000_000)  # 800 MB resident in this process while the child runs
    code = "from models.bench_sim import peak_resident_mb; print(peak_resident_mb())"
    child_mb = float(subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True).stdout)
    assert 30.0 < child_mb < 0.5 * ballast.nbytes / 2**20
