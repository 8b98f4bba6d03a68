"""The landing set-up: batched landings equal single calls, shared preparation, batches in worker processes,
the run end to end (killed, resumed)."""

import io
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
import yaml

from conftest import reproducible
from models.scenarios.landing import landing_model
from models.parameters import ParameterError
from mops.core.cases import Case
from mops.record.recorder import read_history
from mops.commands.runner import run
from setups.landing_standin import QUANTITIES, landings

ROOT = Path(__file__).parents[1]
SMALL = {"n": 5, "seed": 3, "duration": 20.0, "x_start": -700.0}  # a short final: touchdown after about 12 s


def test_batched_landings_equal_single_calls_bit_for_bit():
    designs = [{"ap_K_theta": 2.0}, {"ap_K_theta": 2.6, "ap_H_flare": 12.0}, {"ap_K_theta": 99.0},
               {"ap_tau_flare": 5.0}]
    cases = [Case("nominal"), Case("nominal"), Case("nominal"), Case("heavy", {"mass": 140_000.0})]
    batch = landings(designs, cases, **SMALL)
    assert isinstance(batch[2], ParameterError)  # out of its range: that pair fails, the others fly
    for k in (0, 1, 3):
        single = landings([designs[k]], [cases[k]], **SMALL)[0]
        assert len(single) == SMALL["n"] and not single.failed.any()
        for q in QUANTITIES:
            np.testing.assert_array_equal(batch[k][q], single[q])
        np.testing.assert_array_equal(batch[k].failed, single.failed)
    # the designs and the case change the landings (the gains reached the simulation)
    assert not np.array_equal(batch[0]["x_td"], batch[1]["x_td"])
    assert not np.array_equal(batch[0]["x_td"], batch[3]["x_td"])


def test_designs_share_the_samples_disturbances_and_start(monkeypatch):
    model = landing_model()
    samples = [{"mass": 110_000.0 + 1000.0 * i} for i in range(4)]
    trims = []
    original = model.initial_state
    monkeypatch.setattr(model, "initial_state", lambda *a, **k: trims.append(1) or original(*a, **k))
    gains = [{"ap_K_theta": 2.0 + 0.1 * j} for j in range(5)]
    b = model.prepare_designs(samples, gains, 1.0, seed=11, x_start=-701.0)
    assert b.disturbances.shape[0] == 4 and b.params.shape[1] == b.x0.shape[1] == 20
    assert b.sample.tolist() == list(range(4)) * 5
    assert len(trims) == 1  # the gains do not enter the trim: one trim for the five designs
    np.testing.assert_array_equal(b.x0[:, :4], b.x0[:, 16:])
    # a design that changes a parameter the trim depends on gets its own start
    assert "approach_speed_ref" in model.start_parameters and "ap_K_theta" not in model.start_parameters
    other = model.prepare_designs(samples, [{"approach_speed_ref": 75.0}, {"ap_K_theta": 2.0}], 1.0, seed=11,
                                  x_start=-701.0)
    assert len(trims) == 2  # only the new start was trimmed, the gains' one came from the cache
    assert not np.array_equal(other.x0[:, :4], other.x0[:, 4:])
    np.testing.assert_array_equal(other.x0[:, 4:], b.x0[:, :4])
    assert other.disturbances is b.disturbances  # the same samples' disturbances, prepared once


def _small_run(tmp_path: Path, first_step_only: bool = False) -> Path:
    text = (ROOT / "setups" / "landing_standin.yaml").read_text()
    for old, new in (("n: 400, seed: 1, duration: 80.0, x_start: -3500.0", "n: 12, seed: 1, duration: 20.0, x_start: -700.0"),
                     ("args: {n: 100}", "args: {n: 6}"), ("max_evals: 40,", "max_evals: 14,"),
                     ("max_evals: 60}", "max_evals: 48}")):
        assert text.count(old) == 1, old
        text = text.replace(old, new)
    if first_step_only:
        run_file = yaml.safe_load(text)
        run_file["steps"] = run_file["steps"][:1]
        text = yaml.safe_dump(run_file, sort_keys=False)
    path = tmp_path / "landing_small.yaml"
    path.write_text(text)
    return path


def _mops(*args):
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    return subprocess.Popen([sys.executable, "-m", "mops.cli", *args], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, cwd=ROOT)


def _count(out: Path, step: str | None = None) -> int:
    try:
        db = sqlite3.connect(f"file:{out / 'history.sqlite'}?mode=ro", uri=True)
        sql, args = ("SELECT COUNT(*) FROM evaluations", ()) if step is None else (
            "SELECT COUNT(*) FROM evaluations WHERE step = ?", (step,))
        n = db.execute(sql, args).fetchone()[0]
        db.close()
        return n
    except sqlite3.Error:
        return 0


def test_landing_batches_in_two_worker_processes_give_the_serial_result(tmp_path):
    path = _small_run(tmp_path, first_step_only=True)  # its gradients go out as batches of designs
    serial = run(path, tmp_path / "serial", report=False, progress=None, live_report_every=None)
    stream = io.StringIO()
    parallel = run(path, tmp_path / "parallel", report=False, progress=stream, live_report_every=None, jobs=2)
    assert "mc: chunk 2/2 done" in stream.getvalue()  # the batches went out in two chunks
    assert reproducible(parallel) == reproducible(serial)


@pytest.mark.slow
def test_landing_run_end_to_end_resumes_after_a_kill_and_reports(tmp_path):
    path = _small_run(tmp_path)
    run(path, tmp_path / "full", report=False, progress=None, live_report_every=None)  # uninterrupted, in-process
    n_full, n_one = _count(tmp_path / "full"), _count(tmp_path / "full", "sqp_100")
    assert n_one == json.loads((tmp_path / "full" / "result.json").read_text())["steps"][0]["nfev"]
    assert n_full > n_one + 20

    out = tmp_path / "killed"
    proc = _mops("run", str(path), "--out", str(out), "--no-report")
    deadline = time.time() + 300
    while _count(out) < n_one + (n_full - n_one) // 2 and time.time() < deadline and proc.poll() is None:
        time.sleep(0.02)
    assert proc.poll() is None, "the run finished before it could be killed"
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert n_one < _count(out) < n_full and not (out / "result.json").exists()

    resumed = _mops("run", str(path), "--out", str(out), "--resume", "--json")
    stdout, err = resumed.communicate(timeout=600)
    assert resumed.returncode == 0, err
    assert _count(out) == n_full  # nothing recomputed twice
    a = json.loads((tmp_path / "full" / "result.json").read_text())
    b = json.loads((out / "result.json").read_text())
    assert reproducible(a) == reproducible(b)  # in-process and killed-then-resumed command lines
    assert [s["name"] for s in b["steps"]] == ["sqp_100", "pattern_400"]
    names = {c["name"] for c in b["steps"][1]["criteria"]}
    assert names == {"meanXTD", "stdevXTD", "limXTD", "limXTDlow", "meanVZTD", "stdevVZTD", "limVZTD", "FAIL"}
    first_of_two = next(r for r in read_history(out / "history.sqlite") if r["step"] == "pattern_400")
    assert first_of_two["tunables"] == b["steps"][0]["tunables"]  # pattern search starts from the SQP result
    assert (out / "report" / "criteria.md").exists()
    # the step-level args are part of each step's recorded definition
    db = sqlite3.connect(out / "history.sqlite")
    # a layout's definition: [criterion definition (its analysis's [function, args] last), case parameters]
    defs = {json.loads(d)[0][-1][1]["n"] for (d,) in db.execute("SELECT definition FROM layouts")}
    db.close()
    assert defs == {6, 12}
