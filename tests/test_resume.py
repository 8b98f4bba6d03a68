"""A killed run resumes from its SQLite record without recomputing, and ends as an uninterrupted one."""

import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path


from conftest import TOY_RUN
from mops.record import RunFolder

TESTS = Path(__file__).parent
SLOW = TOY_RUN.replace('pt: {function: "toy_setup:point"}', 'pt: {function: "toy_setup:point", args: {sleep_s: 0.02}}')


def _mops(*args, **kw):
    env = {**os.environ, "PYTHONPATH": str(TESTS) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    return subprocess.Popen([sys.executable, "-m", "mops.cli", *args], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, **kw)


def _count(out: Path, step: str | None = None) -> int:
    try:
        return sum(step in (None, e.step) for e in RunFolder(out).evaluations)
    except (sqlite3.Error, FileNotFoundError):
        return 0


def test_kill_and_resume_matches_uninterrupted(toy_run, tmp_path):
    path = toy_run(SLOW)
    full = _mops("run", str(path), "--out", str(tmp_path / "full"), "--no-report")
    assert full.wait(timeout=120) == 0, full.stderr.read()
    n_full = _count(tmp_path / "full")
    n_one = _count(tmp_path / "full", "one")
    kill_at = n_one + (n_full - n_one) // 2   # in the middle of step two

    out = tmp_path / "killed"
    proc = _mops("run", str(path), "--out", str(out), "--no-report")
    deadline = time.time() + 60
    while _count(out) < kill_at and time.time() < deadline and proc.poll() is None:
        time.sleep(0.02)
    assert proc.poll() is None, "the run finished before it could be killed"
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    n_killed = _count(out)
    assert n_one < n_killed < n_full
    assert not (out / "result.json").exists()
    half = RunFolder(out)   # the half-finished run reads as its completed steps and evaluations so far
    assert not half.finished and [s.name for s in half.steps] == ["one"] and len(half.evaluations) == n_killed

    resumed = _mops("run", str(path), "--out", str(out), "--resume", "--no-report", "--json")
    stdout, stderr = resumed.communicate(timeout=120)
    assert resumed.returncode == 0, stderr
    assert len(stdout.strip().splitlines()) == 1 and json.loads(stdout)["run"] == "toy"
    # nothing recorded twice: the resumed run took the recorded evaluations instead of recomputing
    assert _count(out) == n_full
    a = json.loads((tmp_path / "full" / "result.json").read_text())
    b = json.loads((out / "result.json").read_text())
    assert a["steps"] == b["steps"]


def test_resume_refuses_changed_run_file_unless_forced(toy_run, tmp_path):
    path = toy_run()
    out = tmp_path / "out"
    assert _mops("run", str(path), "--out", str(out), "--no-report").wait(timeout=60) == 0
    before = {f: (out / f).read_bytes() for f in ("run.yaml", "run.sha256", "result.json")}
    path.write_text(TOY_RUN.replace("start: 0.5, lower: -2.0", "start: 0.4, lower: -2.0"))
    p = _mops("run", str(path), "--out", str(out), "--resume", "--no-report")
    _, err = p.communicate(timeout=60)
    assert p.returncode == 2 and "another version of the run file" in err and "--force" in err
    assert {f: (out / f).read_bytes() for f in before} == before   # the refused resume changed nothing
    p = _mops("run", str(path), "--out", str(out), "--resume", "--force", "--no-report")
    assert p.wait(timeout=60) == 0
