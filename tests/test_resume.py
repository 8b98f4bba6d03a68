"""Fault injection: a run stopped at random moments (SIGINT, SIGTERM, kill -9, a failing disk) resumes
from its SQLite record to the uninterrupted result, bit for bit; one process per run folder."""

from __future__ import annotations

import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import TOY_RUN, reproducible
from mops.record.reader import RunFolder

from mops.errors import Interrupted, RunFolderError
from mops.record.recorder import Recorder, read_history
from mops.commands.runner import run

TESTS = Path(__file__).parent
PATTERN = TOY_RUN.replace("solver: {method: sqp}}\n  - {name: two", "solver: {method: pattern, max_evals: 120}}\n  - {name: two")
# pattern search from a = 0.9 next to the failing region a > 1: the record holds failed evaluations
FAILING = PATTERN.replace("a: {start: 1.5,", "a: {start: 0.9,").replace(
    'pt: {function: "toy_setup:point"}', 'pt: {function: "toy_setup:point", args: {fail_above: 1.0}}')
SETUPS = {"sqp": TOY_RUN, "pattern": PATTERN, "failing": FAILING}


def _slow(text: str, sleep_s: float = 0.01) -> str:
    return text.replace('args: {fail_above: 1.0}}', f'args: {{fail_above: 1.0, sleep_s: {sleep_s}}}}}').replace(
        'pt: {function: "toy_setup:point"}', f'pt: {{function: "toy_setup:point", args: {{sleep_s: {sleep_s}}}}}')


def _mops(*args: str) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(TESTS) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    return subprocess.Popen([sys.executable, "-m", "mops.cli", *args], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def _count(out: Path, step: str | None = None) -> int:
    try:
        return sum(step in (None, e.step) for e in RunFolder(out).evaluations)
    except (sqlite3.Error, FileNotFoundError):
        return 0


def _steps_done(out: Path) -> list[str]:
    return [s.name for s in RunFolder(out).steps]


def _run(path, out, **kw):
    return run(path, out, report=False, progress=None, **kw)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The uninterrupted result and evaluation count of each set-up, run in-process."""
    root = tmp_path_factory.mktemp("reference")
    out = {}
    for name, text in SETUPS.items():
        (root / f"{name}.yaml").write_text(text)
        result = _run(root / f"{name}.yaml", root / name)
        out[name] = (result, _count(root / name))
    return out


@pytest.fixture(scope="module")
def cli_reference(tmp_path_factory):
    """The uninterrupted results of the command line (its own process: an in-process reference may
    differ in the last bits where a library loaded by an earlier test changed the floating-point mode)."""
    root = tmp_path_factory.mktemp("cli_reference")
    procs = {}
    for name, text in SETUPS.items():
        (root / f"{name}.yaml").write_text(text)
        procs[name] = _mops("run", str(root / f"{name}.yaml"), "--out", str(root / name), "--no-report")
    out = {}
    for name, proc in procs.items():
        _, err = proc.communicate(timeout=120)
        assert proc.returncode == 0, err
        out[name] = (json.loads((root / name / "result.json").read_text()), _count(root / name))
    return out


def _interrupt_after(monkeypatch, k: int, action) -> None:
    """Call ``action()`` right after the k-th evaluation is committed."""
    seen = {"n": 0}
    record = Recorder.record

    def counting(self, problem, ev):
        record(self, problem, ev)
        seen["n"] += 1
        if seen["n"] == k:
            action()

    monkeypatch.setattr(Recorder, "record", counting)


@pytest.mark.parametrize("setup", ["sqp", "pattern", "failing"])
@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_signal_at_random_moments_then_resume_gives_the_uninterrupted_result(toy_run, tmp_path, monkeypatch,
                                                                              reference, setup, signum):
    ref, n_ref = reference[setup]
    path = toy_run(SETUPS[setup])
    rng = np.random.default_rng([signum, len(setup)])  # fixed moments, different per case
    for trial, k in enumerate(rng.integers(1, n_ref, size=3)):
        out = tmp_path / f"t{trial}"
        with monkeypatch.context() as m:
            _interrupt_after(m, int(k), lambda: os.kill(os.getpid(), signum))
            with pytest.raises(Interrupted) as exc:
                _run(path, out)
        assert exc.value.signum == signum and exc.value.exit_code == 128 + signum
        assert not (out / "result.json").exists()
        kept = _count(out)
        assert k <= kept < n_ref
        assert len(_steps_done(out)) < 2   # the interrupted step is not marked done
        half = RunFolder(out)              # the half-finished run reads as its steps and evaluations so far
        assert not half.finished and len(half.evaluations) == kept
        resumed = _run(path, out, resume=True)
        assert reproducible(resumed) == reproducible(ref), f"trial {trial}: interrupted after {k} evaluations"
        assert _count(out) == n_ref        # every evaluation recorded once
    if setup == "failing":                 # resumed with failed evaluations in the record
        assert any(c["error"] for h in read_history(out / "history.sqlite") for c in h["criteria"])


@pytest.mark.parametrize("setup", ["sqp", "pattern"])
def test_failing_disk_stops_the_run_naming_out_and_resume_completes(toy_run, tmp_path, monkeypatch, reference, setup):
    ref, n_ref = reference[setup]
    path, out = toy_run(SETUPS[setup]), tmp_path / "out"

    def full_disk():
        raise sqlite3.OperationalError("database or disk is full")

    with monkeypatch.context() as m:
        _interrupt_after(m, n_ref // 2, full_disk)
        with pytest.raises(RunFolderError, match=rf"--out {out}: cannot write the run record: OperationalError: "
                                                 r"database or disk is full \(what was committed is kept"):
            _run(path, out)
    assert not (out / "result.json").exists()
    assert reproducible(_run(path, out, resume=True)) == reproducible(ref)
    assert _count(out) == n_ref


def test_failing_result_write_leaves_no_partial_result(toy_run, tmp_path, monkeypatch, reference):
    ref, _ = reference["sqp"]
    path, out = toy_run(), tmp_path / "out"
    real = Path.write_text

    def no_space(self, *a, **kw):
        if self.name.endswith(".json.tmp"):
            raise OSError(28, "No space left on device")
        return real(self, *a, **kw)

    with monkeypatch.context() as m:
        m.setattr(Path, "write_text", no_space)
        with pytest.raises(RunFolderError, match="No space left on device"):
            _run(path, out)
    assert not (out / "result.json").exists()
    assert reproducible(_run(path, out, resume=True)) == reproducible(ref)


def _wait_for(out: Path, n: int, proc: subprocess.Popen, timeout: float = 60.0) -> None:
    deadline = time.time() + timeout
    while _count(out) < n and time.time() < deadline and proc.poll() is None:
        time.sleep(0.01)
    assert proc.poll() is None, f"the run finished before {n} evaluations: {proc.stderr.read()}"


@pytest.mark.slow
@pytest.mark.parametrize(("setup", "signum"), [("sqp", signal.SIGKILL), ("failing", signal.SIGKILL),
                                               ("sqp", signal.SIGINT), ("pattern", signal.SIGTERM)],
                         ids=["sqp-kill9", "failing-kill9", "sqp-SIGINT", "pattern-SIGTERM"])
def test_command_line_run_stopped_at_a_random_moment_resumes_bit_for_bit(toy_run, tmp_path, cli_reference, setup,
                                                                          signum):
    ref, n_ref = cli_reference[setup]
    path, out = toy_run(_slow(SETUPS[setup])), tmp_path / "out"
    # a moment before the last few evaluations (a signal after the run's end finds it complete)
    k = int(np.random.default_rng([signum, len(setup), 7]).integers(2, n_ref - 10))
    proc = _mops("run", str(path), "--out", str(out), "--no-report")
    _wait_for(out, k, proc)
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == (-signal.SIGKILL if signum == signal.SIGKILL else 128 + signum), err
    if signum != signal.SIGKILL:
        assert "Traceback" not in err
        name = signal.Signals(signum).name
        assert err.strip().splitlines()[-1] == (f"mops: interrupted by {name}; the evaluations finished so far are "
                                                f"kept; continue with: mops run {path} --out {out} --resume")
    assert not (out / "result.json").exists() and k <= _count(out) <= n_ref
    resumed = _mops("run", str(path), "--out", str(out), "--resume", "--no-report", "--json")
    stdout, stderr = resumed.communicate(timeout=120)
    assert resumed.returncode == 0, stderr
    assert len(stdout.strip().splitlines()) == 1 and json.loads(stdout)["run"] == "toy"
    assert reproducible(json.loads((out / "result.json").read_text())) == reproducible(ref)
    assert _count(out) == n_ref


def test_second_run_on_a_folder_in_use_is_refused_at_once_naming_the_holder(toy_run, tmp_path, reference):
    from mops.record.runfolder import LockedRunFolder

    path, out = toy_run(), tmp_path / "out"
    _run(path, out)
    before = (out / "result.json").read_bytes()
    with LockedRunFolder(out):   # this process holds the folder, as a running mops run does
        others = [_mops("run", str(path), "--out", str(out), "--no-report", *extra)
                  for extra in (["--resume", "--force"], [])]
        for second in others:
            _, err = second.communicate(timeout=60)
            assert second.returncode == 2 and err.strip() == (
                f"mops: {out} is in use by process {os.getpid()} on {os.uname().nodename}; wait for it to end or "
                f"use another --out"), err
    assert (out / "result.json").read_bytes() == before and not (out / "generations").exists()
    assert reproducible(_run(path, out, resume=True)) == reproducible(reference["sqp"][0])   # free again


@pytest.mark.slow
def test_two_concurrent_runs_on_one_folder(toy_run, tmp_path, cli_reference):
    ref, n_ref = cli_reference["sqp"]
    path, out = toy_run(_slow(TOY_RUN, 0.05)), tmp_path / "out"
    first = _mops("run", str(path), "--out", str(out), "--no-report")
    _wait_for(out, 1, first)
    second = _mops("run", str(path), "--out", str(out), "--no-report", "--resume")
    _, err = second.communicate(timeout=60)
    assert first.poll() is None, "the first run ended before the second was refused: make it slower"
    assert second.returncode == 2 and f"is in use by process {first.pid}" in err
    assert first.wait(timeout=120) == 0, first.stderr.read()
    assert reproducible(json.loads((out / "result.json").read_text())) == reproducible(ref)
    assert _count(out) == n_ref     # nothing computed twice


def test_lock_of_a_dead_process_is_taken_over(toy_run, tmp_path, cli_reference):
    ref, n_ref = cli_reference["sqp"]
    path, out = toy_run(_slow(TOY_RUN)), tmp_path / "out"
    dead = _mops("run", str(path), "--out", str(out), "--no-report")
    _wait_for(out, 2, dead)
    dead.kill()
    dead.wait()
    assert str(dead.pid) in (out / "run.lock").read_text()     # the lock file stays behind
    resumed = _mops("run", str(path), "--out", str(out), "--resume", "--no-report")
    assert resumed.wait(timeout=120) == 0, resumed.stderr.read()
    assert reproducible(json.loads((out / "result.json").read_text())) == reproducible(ref)
    assert _count(out) == n_ref


def test_run_started_with_sigint_ignored_keeps_ignoring_it(toy_run, tmp_path, monkeypatch, reference):
    # a background job of a shell script starts with SIGINT ignored: a Ctrl-C is not meant for it
    ref, _ = reference["sqp"]
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        with monkeypatch.context() as m:
            _interrupt_after(m, 5, lambda: os.kill(os.getpid(), signal.SIGINT))
            assert reproducible(_run(toy_run(), tmp_path / "out")) == reproducible(ref)
        assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN    # and left as found
    finally:
        signal.signal(signal.SIGINT, previous)
