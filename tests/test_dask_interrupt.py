"""Ctrl-C to a ``mops run --backend dask`` during a pattern step: the workers of the run's own cluster die
with the batch in flight; the run stops with exit 130, what was committed is kept, and it resumes."""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from mops.commands.runner import run

pytest.importorskip("distributed")

HERE = Path(__file__).resolve().parent

RUN = """\
run: interrupted
modules: [toy_setup, test_dask_interrupt]
tunables:
  a: {{start: 0.8, lower: -2.0, upper: 2.0, unit: "-"}}
  b: {{start: -0.6, lower: -2.0, upper: 2.0, unit: "-"}}
analyses:
  pt: {{function: "test_dask_interrupt:busy_point", args: {{started: "{started}"}}, cost: expensive}}
setups:
  wells:
    tunables: [a, b]
    criteria:
      left:  {{analysis: pt, function: "toy_setup:sq_dist", args: {{a0: 1.0}}, unit: "-"}}
      right: {{analysis: pt, function: "toy_setup:sq_dist", args: {{a0: -1.0}}, unit: "-"}}
steps:
  - {{name: one, setups: [wells], solver: {{method: pattern, max_evals: 16}}}}
"""


def busy_point(tunables, case, *, started: str):
    """The point (a, b) after 0.05 s; ``started`` is written as the analysis begins (a task in flight)."""
    Path(started).write_text(str(os.getpid()))
    time.sleep(0.05)
    return {"a": tunables["a"], "b": tunables["b"], "c": 0.0, "k": 1.0}


def _recorded(db: Path) -> int:
    try:
        with sqlite3.connect(f"file:{db}?mode=ro", uri=True) as con:
            return con.execute("SELECT count(*) FROM evaluations").fetchone()[0]
    except sqlite3.Error:
        return 0


def _wait(condition, timeout_s: float) -> None:
    end = time.monotonic() + timeout_s
    while not condition():
        assert time.monotonic() < end, "timed out"
        time.sleep(0.02)


def test_ctrl_c_with_the_batch_in_flight_stops_with_130_and_resumes(tmp_path):
    started = tmp_path / "started"
    path = tmp_path / "run.yaml"
    path.write_text(RUN.format(started=started))
    out = tmp_path / "out"
    env = os.environ | {"PYTHONPATH": os.pathsep.join([str(HERE), *filter(None, [os.environ.get("PYTHONPATH")])])}
    proc = subprocess.Popen([sys.executable, "-m", "mops.cli", "run", str(path), "--out", str(out), "--jobs", "2",
                             "--backend", "dask", "--no-report"], env=env, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        _wait(lambda: _recorded(out / "history.sqlite") >= 2, 60)
        started.unlink(missing_ok=True)
        _wait(started.exists, 10)  # a task of the next batch runs in a worker now
        os.killpg(proc.pid, signal.SIGINT)  # Ctrl-C: the process group, the cluster's workers included
        _, err = proc.communicate(timeout=15)  # before the fix the batch waited for ever
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 130, err[-2000:]
    assert "interrupted by SIGINT; the evaluations finished so far are kept" in err
    kept = _recorded(out / "history.sqlite")
    assert 2 <= kept < 16 and not (out / "result.json").exists()
    step = run(path, out, resume=True, report=False, progress=None, live_report_every=None)["steps"][0]
    assert step["timings"]["resumed"] == kept and step["nfev"] == 16
    assert not any(c["failed"] for c in step["criteria"])
