"""Batched analyses, step-level analysis args, the byte-bounded analysis cache and parallel chunks."""

import io
import json

import numpy as np
import pytest

import toy_setup
from conftest import TOY_RUN, reproducible
from mops.core.batching import analysis_threads, per_pair, worker_threads
from mops.core.cases import Case
from mops.runfile import ConfigError, load_run
from mops.engine.evaluation import Evaluator
from mops.errors import StartPointFailure
from mops.engine.problem import build_step
from mops.record.reader import RunFolder
from mops.record.recorder import Recorder
from mops.commands.runner import run

PT = 'pt: {function: "toy_setup:point"}'


def _with(pt: str, text: str = TOY_RUN) -> str:
    return text.replace(PT, pt)


def test_batched_analysis_gives_the_unbatched_numbers_in_fewer_calls(toy_run, tmp_path):
    plain = run(toy_run(), tmp_path / "plain", report=False, progress=None)
    toy_setup.BATCH_SIZES.clear()
    toy_setup.CALLS.clear()
    batched = run(toy_run(_with('pt: {function: "toy_setup:points", batched: true}')), tmp_path / "b",
                  report=False, progress=None)
    assert reproducible(batched) == reproducible(plain)  # bit for bit
    sizes = toy_setup.BATCH_SIZES
    assert sum(sizes) == toy_setup.CALLS["point"] and len(sizes) < sum(sizes)
    # step two: 3 free tunables x 3 cases: every perturbed point of a forward Jacobian in one call
    assert 3 * 3 in sizes and max(sizes) == 9


def test_per_pair_wraps_a_one_pair_analysis(toy_run, tmp_path):
    plain = run(toy_run(), tmp_path / "plain", report=False, progress=None)
    wrapped = run(toy_run(_with('pt: {function: "toy_setup:point_pairs", batched: true}')), tmp_path / "w",
                  report=False, progress=None)
    assert reproducible(wrapped) == reproducible(plain)
    out = per_pair(toy_setup.point)([{"a": 1.0, "b": 0.0}, {"a": 3.0, "b": 0.0}], [Case("n")] * 2,
                                      fail_above=2.0)
    assert out[0]["a"] == 1.0 and isinstance(out[1], RuntimeError)


def test_a_returned_exception_fails_its_pair_a_raised_one_all(toy_run, tmp_path):
    toy_setup.BATCH_SIZES.clear()
    one = run(toy_run(_with('pt: {function: "toy_setup:points", batched: true, args: {fail_k: 3.0}}')),
              tmp_path / "one", report=False, progress=None)
    assert max(toy_setup.BATCH_SIZES) == 9  # failing and sound pairs in the same calls
    two = [c for c in one["steps"][1]["criteria"] if c["name"] != "sum"]  # 'sum' comes from another analysis
    assert {c["case"] for c in two if c["failed"]} == {"heavy[k=3.0]"}
    assert all("pair fails at k = 3.0" in c["error"] for c in two if c["failed"])
    assert any(not c["failed"] for c in two)
    # a raised exception fails every pair: at the start point that stops the run (failure rule)
    with pytest.raises(StartPointFailure, match="failed on every case .* fails as a whole"):
        run(toy_run(_with('pt: {function: "toy_setup:points", batched: true, args: {raise_all: true}}')),
            tmp_path / "all", report=False, progress=None)


def test_batched_flag_must_fit_the_function(toy_run):
    with pytest.raises(ConfigError, match=r"toy\.yaml:\d+: analyses\.pt\.batched: toy_setup:point does not accept "
                                          r"the batched form"):
        load_run(toy_run(_with('pt: {function: "toy_setup:point", batched: true}')))
    with pytest.raises(ConfigError, match=r"analyses\.pt\.batched: toy_setup:points is a batched analysis"):
        load_run(toy_run(_with('pt: {function: "toy_setup:points", batched: false}')))
    assert load_run(toy_run(_with('pt: {function: "toy_setup:points"}'))).config.analyses["pt"].batched
    with pytest.raises(ConfigError, match=r"analyses\.pt\.args: args do not fit"):
        load_run(toy_run(_with('pt: {function: "toy_setup:point_pairs", batched: true, args: {nope: 1}}')))


def test_pattern_search_gets_blocks_of_n_plus_1_when_batched(toy_run, tmp_path):
    one_step = TOY_RUN[:TOY_RUN.index("  - {name: two")]
    text = one_step.replace("solver: {method: sqp}}", "solver: {method: pattern, max_evals: 40}}")
    toy_setup.BATCH_SIZES.clear()
    run(toy_run(_with('pt: {function: "toy_setup:points", batched: true}', text)), tmp_path / "b",
        report=False, progress=None)
    # 2 free tunables, one case: NOMAD blocks of up to n + 1 = 3 points (fewer where it skips known points),
    # each in one call; without batching they come one at a time
    assert 1 < max(toy_setup.BATCH_SIZES) <= 3


STEP_ARGS = TOY_RUN.replace(PT, 'pt: {function: "toy_setup:point", args: {nan_above: 100.0}}').replace(
    "  - {name: two, setups: [first, second],",
    "  - {name: two, setups: [first, second], analyses: {pt: {args: {nan_above: -100.0}}},")


def test_step_overrides_analysis_args_and_records_them(toy_run, tmp_path):
    loaded = load_run(toy_run(STEP_ARGS))
    one, two = (build_step(loaded, i, {"a": 1.5, "b": 0.5, "c": 0.5}) for i in (0, 1))
    assert one.analyses["pt"].args == {"nan_above": 100.0} and two.analyses["pt"].args == {"nan_above": -100.0}
    assert "-100.0" in two.criteria[0].definition and "-100.0" not in one.criteria[0].definition
    # in step two every criterion of 'pt' reads a NaN (the override reached the analysis): the run stops
    # at step two's start point (failure rule), after step one completed without failures
    with pytest.raises(StartPointFailure, match=r"\[two\] first\.left failed on every case .* value is nan"):
        run(toy_run(STEP_ARGS), tmp_path / "out", report=False, progress=None)
    one_done = RunFolder(tmp_path / "out").steps
    assert [s.name for s in one_done] == ["one"] and not any(c.failed for c in one_done[0].criteria)
    with pytest.raises(ConfigError, match=r"steps\[1\]\.analyses\.pt\.args: args do not fit"):
        load_run(toy_run(STEP_ARGS.replace("{nan_above: -100.0}", "{nan_abov: -100.0}")))
    with pytest.raises(ConfigError, match=r"steps\[1\]\.analyses\.nope: unknown analysis 'nope'"):
        load_run(toy_run(STEP_ARGS.replace("analyses: {pt:", "analyses: {nope:")))


def test_recorded_layout_sees_the_analysis_args(toy_run, tmp_path):
    loaded = load_run(toy_run(STEP_ARGS))
    rec = Recorder(tmp_path / "h.sqlite", run="toy", sha256=loaded.sha256)
    start = {"a": 1.5, "b": 0.5, "c": 0.5}
    p0, p1 = build_step(loaded, 1, start), build_step(load_run(toy_run(TOY_RUN)), 1, start)
    assert rec._layout(p0) != rec._layout(p1)  # same criteria, other analysis args: another layout
    rec.close()


def test_jobs_on_a_cheap_run_says_it_cannot_help(toy_run, tmp_path):
    stream = io.StringIO()
    run(toy_run(), tmp_path / "cheap", report=False, progress=stream, jobs=2)
    notes = [line for line in stream.getvalue().splitlines() if "cannot help" in line]
    assert notes == ["--jobs 2 cannot help: every analysis of this run is cheap and runs in-process "
                     "(parallel batches are for analyses marked cost: expensive)"]


def test_parallel_batches_go_out_in_chunks_with_progress(toy_run, tmp_path):
    text = _with('pt: {function: "toy_setup:points", batched: true, cost: expensive}')
    serial = run(toy_run(text), tmp_path / "s", report=False, progress=None)
    stream = io.StringIO()
    toy_setup.BATCH_SIZES.clear()
    parallel = run(toy_run(text), tmp_path / "p", report=False, progress=stream, jobs=2)
    assert reproducible(parallel) == reproducible(serial)
    assert toy_setup.BATCH_SIZES == []  # every call ran in a worker
    lines = [line for line in stream.getvalue().splitlines() if " pt: chunk " in line]
    assert any("chunk 2/2 done" in line for line in lines) and "cannot help" not in stream.getvalue()
    # a Jacobian of step two (3 points x 3 cases) went out as two chunks of 4 and 5 pairs
    assert any("chunk 1/2 done, 4 pairs" in line for line in lines)
    assert any("chunk 2/2 done, 5 pairs" in line for line in lines)
    assert reproducible(json.loads((tmp_path / "p" / "result.json").read_text())) == reproducible(serial)


def test_workers_run_single_threaded():
    assert analysis_threads() >= 1
    worker_threads(1)
    try:
        assert analysis_threads() == 1
    finally:
        worker_threads(None)


def test_cli_says_when_jobs_cannot_help(toy_run, tmp_path, capsys):
    from mops.cli import main

    assert main(["run", str(toy_run()), "--out", str(tmp_path / "c"), "--no-report", "--jobs", "2",
                 "--json"]) == 0
    out, err = capsys.readouterr()
    assert json.loads(out)["run"] == "toy" and err.count("--jobs 2 cannot help") == 1
