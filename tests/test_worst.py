"""Worst-case search and automatic case selection (mops/commands/worst.py, mops worst, step option worst_case).

The test set-up: tunable a, case parameters k (gain on a distance) and m (read by nothing). The
inequality ``near`` is k (a - 1)^2 <= 1 (scaled: good 0.5, bad 1), the objective ``low`` pushes a down.
On the hand-written case k = 1 the tuned a is 0; the worst model of the box k in [0.5, 3] is k = 3,
where a = 0 gives k (a - 1)^2 = 3: violated. Re-tuned on it, a = 1 - 1/sqrt(3).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mops import registry
from mops.cli import main
from mops.runfile import ConfigError, load_run
from mops.record.reader import RunFolder
from mops.commands.runner import run
from mops.commands.worst import ALL_CORNERS_UP_TO, box_samples, corners, find_worst, select, uncertain_box

ROOT = Path(__file__).resolve().parents[1]

WORST_RUN = """\
run: wtoy
modules: [toy_setup]
tunables:
  a: {start: 1.5, lower: -2.0, upper: 2.0, unit: "-"}
  b: {start: 0.0, lower: -1.0, upper: 1.0, unit: "-"}
cases:
  nominal: {params: {k: 1.0, m: 0.5}}
uncertain: {k: [0.5, 3.0], m: [0.0, 1.0]}
analyses:
  pt: {function: "toy_setup:point"}
setups:
  s:
    tunables: [a]
    criteria:
      low: {analysis: pt, function: "toy_setup:coord", args: {name: a}, unit: "-", good_high: -2.0, bad_high: 2.0}
      near: {analysis: pt, function: "toy_setup:sq_dist", args: {a0: 1.0}, unit: "-", good_high: 0.5,
             bad_high: 1.0, role: inequality}
steps:
  - {name: tune, setups: [s], cases: [nominal], solver: {method: sqp}, WORST}
  - {name: again, setups: [s], cases: [nominal, added], solver: {method: sqp}}
"""
LOOP = "worst_case: {parameters: [k, m], rounds: 3}"


def _write(tmp_path: Path, worst: str = LOOP, name: str = "w.yaml") -> Path:
    path = tmp_path / name
    path.write_text(WORST_RUN.replace("WORST", worst))
    return path


def test_corners_all_up_to_ten_then_a_seeded_subset():
    box = {f"p{i}": (0.0, 1.0 + i) for i in range(ALL_CORNERS_UP_TO)}
    every = corners(box)
    assert len(every) == 2 ** ALL_CORNERS_UP_TO
    assert len({tuple(c.values()) for c in every}) == len(every)
    assert all(c[f"p{i}"] in (0.0, 1.0 + i) for c in every for i in range(ALL_CORNERS_UP_TO))
    big = box | {"q": (-1.0, 1.0)}
    some = corners(big, max_corners=50, seed=0)
    assert len(some) == 50 and len({tuple(c.values()) for c in some}) == 50
    assert some == corners(big, max_corners=50, seed=0)
    assert some != corners(big, max_corners=50, seed=1)
    inside = box_samples(big, 20, seed=1)
    assert all(lo <= p[n] <= hi for p in inside for n, (lo, hi) in big.items())


def test_select_by_pattern_and_unknown_parameter():
    box = {"mass": (1.0, 2.0), "cg_x": (0.1, 0.2), "cg_z": (0.0, 0.1)}
    assert list(select(box, ["cg_*"])) == ["cg_x", "cg_z"]
    with pytest.raises(ValueError, match="no uncertain parameter matches 'inertia'"):
        select(box, ["inertia"])


def test_uncertain_box_from_a_registered_model_table(tmp_path):
    class Param:
        def __init__(self, name, kind, lower, upper):
            self.name, self.kind, self.lower, self.upper = name, kind, lower, upper

    class Model:  # a model plug-in with a parameter table (models.parameters.Parameter fields)
        parameters = [Param("k", "uncertain", 0.5, 3.0), Param("m", "uncertain", 0.0, np.inf),
                      Param("g", "known", 9.0, 10.0), Param("w", "environment", -1.0, 1.0)]

    registry.register_model("worst-test-model", Model)
    text = WORST_RUN.replace("WORST", LOOP).replace("uncertain: {k: [0.5, 3.0], m: [0.0, 1.0]}",
                                                  "uncertain_from: worst-test-model\nuncertain: {m: [0.0, 1.0]}")
    (tmp_path / "m.yaml").write_text(text)
    box = uncertain_box(load_run(tmp_path / "m.yaml").config)
    assert box == {"k": (0.5, 3.0), "m": (0.0, 1.0)}  # m unbounded in the table: from the run file


def test_rcam_tolerances_are_the_box_of_uncertain_from_rcam(tmp_path):
    from models.rcam.aircraft import PARAMETERS

    text = WORST_RUN.replace("WORST", LOOP).replace("uncertain: {k: [0.5, 3.0], m: [0.0, 1.0]}",
                                                  "uncertain_from: rcam\nuncertain: {k: [0.5, 3.0], m: [0.0, 1.0]}")
    (tmp_path / "r.yaml").write_text(text)
    box = uncertain_box(load_run(tmp_path / "r.yaml").config)
    uncertain = [p for p in PARAMETERS if p.kind == "uncertain"]
    assert len(uncertain) == 27 and box["tol_Ixz"] == (0.7, 1.3)  # rcam data sheet: 30 % lateral
    assert {p.name: (p.lower, p.upper) for p in uncertain} | {"k": (0.5, 3.0), "m": (0.0, 1.0)} == box


def test_config_errors_name_the_key(tmp_path):
    with pytest.raises(ConfigError, match=r"steps\[0\]\.worst_case\.parameters\[0\]: 'x' matches no parameter"):
        load_run(_write(tmp_path, "worst_case: {parameters: [x]}"))
    bad = WORST_RUN.replace("WORST", LOOP).replace("k: [0.5, 3.0]", "k: [3.0, 0.5]")
    (tmp_path / "b.yaml").write_text(bad)
    with pytest.raises(ConfigError, match="uncertain.*low 3.0 must be below high 0.5"):
        load_run(tmp_path / "b.yaml")
    with pytest.raises(ConfigError, match=r"steps\[1\]\.cases\[1\]: unknown case 'added'"):
        load_run(_write(tmp_path, "roles: {}"))  # no earlier worst-case step: 'added' is unknown


def test_loop_finds_the_worst_model_outside_the_hand_written_cases(tmp_path):
    result = run(_write(tmp_path), tmp_path / "out", progress=None, report=True)
    tune, again = result["steps"]
    assert tune["added_cases"] == {"tune_worst1": {"k": 3.0, "m": 0.0}}
    rounds = tune["worst_case"]["rounds"]
    assert rounds[0]["case"] == {"k": 3.0, "m": 0.0} and rounds[0]["criterion"] == "s.near"
    # before: a = 0 tuned on k = 1 gives 3 (a - 1)^2 = 3, scaled (3 - 0.5) / 0.5 = 5
    assert rounds[0]["before"] == pytest.approx(5.0, abs=1e-3)
    assert rounds[0]["after"] == pytest.approx(1.0, abs=1e-4)
    assert rounds[1]["added"] is None and len(rounds) == 2
    assert tune["tunables"]["a"] == pytest.approx(1 - 1 / math.sqrt(3), abs=1e-4)
    check = tune["worst_case"]["check"]
    assert not check["violated"] and check["evaluated"] == 4 + 64 and check["corners"] == 4
    assert tune["cases"] == ["nominal", "tune_worst1"] and tune["feasible"]
    # a later step names the added cases with the family 'added'
    assert again["cases"] == ["nominal", "tune_worst1"]
    # the record holds the step with its cases; the report shows the rounds
    folder = RunFolder(tmp_path / "out")
    assert folder.step("tune").added_cases == tune["added_cases"]
    again_eval = folder.evaluate(step="again")
    assert {c.case for c in again_eval.criteria} == {"nominal", "tune_worst1"}
    table = (tmp_path / "out" / "report" / "worst_case.md").read_text()
    assert "| 1 | s.near | k=3,m=0 | 4 | 5 | tune_worst1 | 1 |" in table and "no demand violated" in table


def test_without_the_loop_the_worst_model_violates_and_mops_worst_finds_it(tmp_path, capsys):
    run(_plain(tmp_path), tmp_path / "plain", progress=None, report=False)
    assert main(["worst", str(tmp_path / "plain"), "--step", "tune", "--parameters", "k", "m", "--json"]) == 0
    line = json.loads(capsys.readouterr().out)
    assert line["step"] == "tune" and line["evaluated"] == 4
    assert line["worst"] == {"k": 3.0, "m": 0.0} and line["worst_scaled"] == pytest.approx(5.0, abs=1e-3)
    assert set(line["per_criterion"]) == {"s.low", "s.near"}
    assert line["per_criterion"]["s.near"]["case"] == {"k": 3.0, "m": 0.0}
    assert main(["worst", str(tmp_path / "plain"), "--step", "tune", "--parameters", "k"]) == 0
    text = capsys.readouterr().out
    assert "violates its demand" in text and "tune_worst: {params: {k: 3.0, m: 0.5}}" in text
    assert main(["worst", str(tmp_path / "plain"), "--step", "nope", "--parameters", "k"]) == 2
    # refusals in one line, the message alone (no exception name, no traceback hint)
    assert capsys.readouterr().err.strip().splitlines() == [
        f"mops: {tmp_path / 'plain'}: no completed step 'nope' (completed: tune, again)"]
    assert main(["worst", str(tmp_path / "plain"), "--parameters", "zz"]) == 2
    assert capsys.readouterr().err.strip().splitlines() == ["mops: no uncertain parameter matches 'zz' (uncertain: k, m)"]


def test_loop_with_search(tmp_path):
    result = run(_write(tmp_path, "worst_case: {parameters: [k], rounds: 2, method: search, budget: 10}"),
                 tmp_path / "out", progress=None, report=False)
    tune = result["steps"][0]
    assert tune["added_cases"] == {"tune_worst1": {"k": 3.0, "m": 0.5}}
    assert tune["worst_case"]["method"] == "search" and tune["worst_case"]["rounds"][0]["evaluated"] > 2
    assert not tune["worst_case"]["check"]["violated"]


def _plain(tmp_path: Path) -> Path:
    path = tmp_path / "plain.yaml"
    path.write_text(WORST_RUN.replace(", WORST", "").replace("[nominal, added]", "[nominal]"))
    return path


def test_mops_worst_with_parallel_jobs_finds_the_same_worst_case(tmp_path, capsys):
    path = _plain(tmp_path)
    path.write_text(path.read_text().replace('pt: {function: "toy_setup:point"}',
                                             'pt: {function: "toy_setup:point", cost: expensive}'))
    run(path, tmp_path / "plain", progress=None, report=False)
    lines = []
    for jobs in ("1", "2"):
        assert main(["worst", str(tmp_path / "plain"), "--step", "tune", "--parameters", "k", "m",
                     "--jobs", jobs, "--json"]) == 0
        lines.append(json.loads(capsys.readouterr().out))
    assert lines[0] == lines[1] and lines[0]["worst"] == {"k": 3.0, "m": 0.0}
    with pytest.raises(SystemExit) as refused:
        main(["worst", str(tmp_path / "plain"), "--parameters", "k", "--jobs", "0"])
    assert refused.value.code == 2 and "--jobs must be at least 1" in capsys.readouterr().err


def test_search_refines_inside_the_box(tmp_path):
    """A worst model inside the box: the criterion peaks at k = 2 (not a corner); NOMAD finds it."""
    run(_plain(tmp_path), tmp_path / "plain", progress=None, report=False)
    folder = RunFolder(tmp_path / "plain")
    done = folder.step("tune")
    calls = []

    def evaluate(cases):
        calls.append(len(cases))
        # move k so that the worst lies at k = 2 inside [0.5, 3]: k' = 3 - |k - 2| * 2
        moved = {n: {**p, "k": 3.0 - 2.0 * abs(p["k"] - 2.0)} for n, p in cases.items()}
        return folder.evaluate(done.values, "tune", list(moved), moved)

    box = {"k": (0.5, 3.0)}
    at_corners = find_worst(evaluate, "tune", {"k": 1.0, "m": 0.5}, box)
    assert calls == [2]  # both corners in one evaluation call
    found = find_worst(evaluate, "tune", {"k": 1.0, "m": 0.5}, box, method="search", budget=30)
    assert found.scaled > at_corners.scaled + 1.0
    assert found.varied["k"] == pytest.approx(2.0, abs=0.02)
    assert found.evaluated <= 2 + 30


def test_resume_refinds_the_added_cases(tmp_path):
    path = _write(tmp_path)
    first = run(path, tmp_path / "out", progress=None, report=False)
    again = run(path, tmp_path / "out", resume=True, progress=None, report=False)
    assert again["steps"] == first["steps"]  # every step taken from the record, its timings too
    # a run killed inside the loop: drop the finished step so that resume redoes its loop from the record
    import sqlite3

    with sqlite3.connect(tmp_path / "out" / "history.sqlite") as db:
        db.execute("DELETE FROM steps")
        n = db.execute("SELECT COUNT(*) FROM evaluations").fetchone()[0]
    resumed = run(path, tmp_path / "out", resume=True, progress=None, report=False)
    assert resumed["steps"][0]["added_cases"] == first["steps"][0]["added_cases"]
    assert resumed["steps"][0]["tunables"] == first["steps"][0]["tunables"]
    with sqlite3.connect(tmp_path / "out" / "history.sqlite") as db:
        assert db.execute("SELECT COUNT(*) FROM evaluations").fetchone()[0] == n  # nothing recomputed twice


def test_example_worst_runs_end_to_end(tmp_path):
    out = tmp_path / "ex"
    proc = subprocess.run([sys.executable, "-m", "mops.cli", "run", str(ROOT / "setups" / "example_worst.yaml"),
                           "--out", str(out), "--json"], capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert proc.returncode == 0, proc.stderr
    result = json.loads((out / "result.json").read_text())
    robust = result["steps"][1]
    assert robust["added_cases"], "the wider box holds a case that violates a demand at the nominal design"
    rounds = robust["worst_case"]["rounds"]
    assert rounds[0]["violation_before"] > 0 and rounds[0]["after"] < rounds[0]["before"]
    assert not robust["worst_case"]["check"]["violated"] and robust["feasible"]
    assert set(robust["added_cases"]) <= set(result["steps"][2]["cases"])
    assert "worst cases over gain, delay_s" in (out / "report" / "worst_case.md").read_text()
