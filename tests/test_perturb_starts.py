"""Perturbed start values (``mops run --perturb-starts REL --perturb-seed K``): the draw, its clipping
into the bounds, its record in result.json and the run folder, and resumes that reproduce it."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import TOY_RUN

from mops import cli
from mops.commands.runner import perturbed_starts, run
from mops.errors import MopsError
from mops.record.reader import RunFolder
from mops.record.runfolder import RecordMismatch
from mops.runfile import load_run


def _run(path, out, **kw):
    return run(path, out, report=False, progress=None, **kw)


def test_each_start_is_scaled_by_its_own_draw_in_the_run_files_order(toy_run):
    loaded = load_run(toy_run())
    names = list(loaded.config.tunables)
    assert names == ["a", "b", "c"]
    u = np.random.default_rng(7).uniform(-1.0, 1.0, 3)
    got = perturbed_starts(loaded, 0.2, 7)
    for n, ui in zip(names, u, strict=True):
        t = loaded.config.tunables[n]
        assert got[n] == pytest.approx(min(max(t.start * (1 + 0.2 * ui), t.lower), t.upper), rel=1e-15)
    assert perturbed_starts(loaded, 0.2, 7) == got and perturbed_starts(loaded, 0.2, 8) != got
    assert perturbed_starts(loaded, 0.0, 7) == {n: t.start for n, t in loaded.config.tunables.items()}
    # the order is the run file's: the same tunables declared the other way round take the draws in turn
    a_line, c_line = ('  a: {start: 1.5, lower: -2.0, upper: 2.0, unit: "-"}\n',
                      "  c: {start: 0.5, lower: 0.1, upper: 10.0, scale: log, unit: s}\n")
    swapped = TOY_RUN.replace(a_line, "").replace(c_line, c_line + a_line)
    other = load_run(toy_run(swapped, "swapped.yaml"))
    assert list(other.config.tunables) == ["b", "c", "a"]
    assert perturbed_starts(other, 0.2, 7)["b"] == pytest.approx(0.5 * (1 + 0.2 * u[0]), rel=1e-15)


def test_starts_are_clipped_into_the_bounds(toy_run):
    loaded = load_run(toy_run())
    # a = 1.5 in [-2, 2]: with REL 1 every draw u above 1/3 would leave the box
    clipped = [perturbed_starts(loaded, 1.0, k)["a"] for k in range(40)]
    assert max(clipped) == 2.0 and min(clipped) >= 0.0
    assert all(-2.0 <= v <= 2.0 for k in range(40) for v in perturbed_starts(loaded, 3.0, k).values())


def test_the_run_starts_there_and_records_it(toy_run, tmp_path):
    path, out = toy_run(), tmp_path / "out"
    result = _run(path, out, perturb_starts=0.1, perturb_seed=3)
    expected = perturbed_starts(load_run(path), 0.1, 3)
    assert result["perturbation"] == {"rel": 0.1, "seed": 3, "starts": expected}
    assert json.loads((out / "result.json").read_text())["perturbation"] == result["perturbation"]
    folder = RunFolder(out)
    assert folder.perturbation.starts == expected and folder.perturbation.seed == 3
    assert folder.evaluations[0].tunables == pytest.approx(expected, rel=1e-14)  # step one's first evaluation
    plain = _run(path, tmp_path / "plain")
    assert "perturbation" not in plain and plain["steps"][0]["tunables"] != result["steps"][0]["tunables"]


def test_a_resume_takes_the_recorded_perturbation_and_refuses_another(toy_run, tmp_path):
    path, out = toy_run(), tmp_path / "out"
    first = _run(path, out, perturb_starts=0.1, perturb_seed=3)
    n = len(RunFolder(out).evaluations)
    again = _run(path, out, resume=True)  # no values given: the recorded ones, nothing re-evaluated
    assert again["perturbation"] == first["perturbation"] and again["steps"] == first["steps"]
    assert len(RunFolder(out).evaluations) == n
    assert _run(path, out, resume=True, perturb_starts=0.1, perturb_seed=3)["steps"] == first["steps"]
    refused = r"recorded with --perturb-starts 0.1 --perturb-seed 3, now --perturb-starts 0.1 --perturb-seed 4"
    with pytest.raises(RecordMismatch, match=refused):
        _run(path, out, resume=True, perturb_starts=0.1, perturb_seed=4)
    forced = _run(path, out, resume=True, force=True, perturb_starts=0.1, perturb_seed=4)
    assert forced["perturbation"]["seed"] == 4 and len(RunFolder(out).evaluations) > n  # re-solved from there
    unperturbed = tmp_path / "unperturbed"
    _run(path, unperturbed)
    with pytest.raises(RecordMismatch, match="recorded with no perturbation"):
        _run(path, unperturbed, resume=True, perturb_starts=0.05)


def test_invalid_values_are_refused_before_the_run_folder_is_written(toy_run, tmp_path):
    refused = [({"perturb_seed": 2}, "needs --perturb-starts"), ({"perturb_starts": -0.1}, ">= 0"),
               ({"perturb_starts": 0.1, "perturb_seed": -1}, "seed must be >= 0")]
    for kw, message in refused:
        with pytest.raises(MopsError, match=message):
            _run(toy_run(), tmp_path / "out", **kw)
        assert not (tmp_path / "out" / "history.sqlite").exists()


def test_the_command_line_flags_reach_the_run(toy_run, tmp_path):
    out = tmp_path / "cli"
    assert cli.main(["run", str(toy_run()), "--out", str(out), "--no-report", "--perturb-starts", "0.1",
                     "--perturb-seed", "3"]) == 0
    recorded = json.loads((out / "result.json").read_text())["perturbation"]
    assert (recorded["rel"], recorded["seed"]) == (0.1, 3)
    assert recorded["starts"] == perturbed_starts(load_run(toy_run()), 0.1, 3)
