"""The same run file gives the same result.json, bit for bit, in fresh processes with other BLAS threads."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import yaml

from conftest import reproducible

ROOT = Path(__file__).resolve().parents[1]


def _short_example(tmp_path: Path) -> Path:
    """setups/example.yaml with smaller budgets (both solvers still run)."""
    run = yaml.safe_load((ROOT / "setups" / "example.yaml").read_text())
    for step, budget in zip(run["steps"], (40, 40), strict=True):
        step["solver"]["max_evals"] = budget
    path = tmp_path / "example_short.yaml"
    path.write_text(yaml.safe_dump(run, sort_keys=False))
    return path


def test_two_processes_with_one_and_two_blas_threads_write_the_same_result(tmp_path):
    path = _short_example(tmp_path)
    procs = []
    for threads in ("1", "2"):
        env = os.environ | {"OPENBLAS_NUM_THREADS": threads}
        procs.append(subprocess.Popen([sys.executable, "-m", "mops.cli", "run", str(path), "--out",
                                       str(tmp_path / threads), "--no-report", "--json"],
                                      cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE))
    for p in procs:
        _, err = p.communicate(timeout=120)
        assert p.returncode == 0, err.decode()[-2000:]
    one, two = (json.loads((tmp_path / t / "result.json").read_text()) for t in ("1", "2"))
    assert [s["nfev"] for s in one["steps"]] == [40, 40]
    assert reproducible(one) == reproducible(two)
