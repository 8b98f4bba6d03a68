"""mops robust (mops/commands/robust.py) on a run folder of a toy set-up with a robust plug-in: a mass-spring-damper
m x'' + c f x' + k x with the damping coefficient c tuned, stiffness k in [35, 65] N/m and damping factor
f in [0.6, 1.4] uncertain, whose worst damping over the box is 0.6 c / (2 sqrt(65 m)) in closed form."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from mops import registry
from mops.cli import main
from mops.record.reader import RunFolder
from mops.commands.robust import robust
from mops.commands.runner import run

TOY = '''\
"""Toy mass-spring-damper for the mops robust tests."""
from dataclasses import dataclass

import numpy as np

M = 2.0  # kg (assumption of the test)


def system(tunables, case):
    """Analysis: the state matrix [[0, 1], [-k/m, -c f/m]] at the case."""
    k, f = case.params["k"], case.params["f"]
    return np.array([[0.0, 1.0], [-k / M, -tunables["c"] * f / M]])


def damping(a):
    """Criterion: least damping ratio [-] of a."""
    lam = np.linalg.eigvals(a)
    return float(np.min(-lam.real / np.abs(lam)))


@dataclass(frozen=True)
class Loop:
    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray
    sizes: tuple
    names: tuple
    states: tuple
    centre: dict
    half: dict

    def parameters(self, delta):
        return {n: self.centre[n] + self.half[n] * float(x) for n, x in zip(self.names, delta)}


def build(tunables, case, box):
    """The uncertain form of ``system`` over box (k, f)."""
    centre = {"k": case.params["k"], "f": case.params["f"]} | {n: 0.5 * (lo + hi) for n, (lo, hi) in box.items()}
    half = {"k": 0.0, "f": 0.0} | {n: 0.5 * (hi - lo) for n, (lo, hi) in box.items()}
    c = tunables["c"]
    a = np.array([[0.0, 1.0], [-centre["k"] / M, -c * centre["f"] / M]])
    b = np.array([[0.0, 0.0], [-half["k"] / M, -c * half["f"] / M]])
    return Loop(a, b, np.eye(2), np.zeros((2, 2)), (1, 1), ("k", "f"), ("x", "v"), centre, half)


@dataclass(frozen=True)
class Plugin:
    analysis: str = "toy_robust:system"
    build: object = build
    bounds: object = None


PLUGIN = Plugin(bounds={"toy_robust:damping": "criteria.mu:robust_damping"})
'''

RUN = """\
run: rtoy
modules: [toy_robust]
tunables:
  c: {start: 2.0, lower: 1.0, upper: 20.0, unit: N s/m}
cases:
  nominal: {params: {k: 50.0, f: 1.0}}
uncertain: {k: [35.0, 65.0], f: [0.6, 1.4]}
analyses:
  sys: {function: "toy_robust:system"}
setups:
  s:
    tunables: [c]
    criteria:
      damp: {analysis: sys, function: "toy_robust:damping", unit: "-", good_low: 0.35, bad_low: 0.3}
steps:
  - {name: tune, setups: [s], solver: {method: sqp}}
"""


@pytest.fixture
def folder(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    (tmp_path / "toy_robust.py").write_text(TOY)
    (tmp_path / "r.yaml").write_text(RUN)
    monkeypatch.syspath_prepend(str(tmp_path))
    import toy_robust  # noqa: PLC0415 - written by the fixture

    monkeypatch.setitem(registry._registered["robust"], "toy", toy_robust.PLUGIN)
    run(tmp_path / "r.yaml", out=tmp_path / "out", report=False)
    return tmp_path / "out"


def test_bracket_holds_the_closed_form_worst_damping(folder: Path):
    c = RunFolder(folder).step("tune").values["c"]
    exact = 0.6 * c / (2.0 * math.sqrt(65.0 * 2.0))
    outcome = robust(folder)
    (crit,) = outcome.criteria
    assert crit.name == "damp" and crit.certified
    assert crit.found == pytest.approx(exact, abs=1e-6)
    assert 0.98 * exact <= crit.guaranteed <= exact + 1e-9
    assert crit.perturbation == pytest.approx({"k": 65.0, "f": 0.6}, abs=1e-4)
    assert crit.frequency > 0.0 and max(crit.mu) < 1.0


def test_json_line_and_figure(folder: Path, capsys: pytest.CaptureFixture[str]):
    assert main(["robust", str(folder), "--json"]) == 0
    line = json.loads(capsys.readouterr().out.strip())
    assert set(line) == {"step", "criteria", "seconds"} and line["step"] == "tune"
    assert [set(c) for c in line["criteria"]] == [{"name", "found", "guaranteed", "frequency"}]
    assert line["criteria"][0]["guaranteed"] <= line["criteria"][0]["found"]
    assert (folder / "report" / "robust_tune_damp.png").stat().st_size > 0
    # a sub-box: the stiffness alone, the damping factor at its centre (f = 1)
    assert main(["robust", str(folder), "--parameters", "k", "--json"]) == 0
    sub = json.loads(capsys.readouterr().out.strip())["criteria"][0]
    assert sub["found"] > line["criteria"][0]["found"]


def test_without_a_box_or_bound_it_says_so(folder: Path):
    assert main(["robust", str(folder), "--parameters", "nope"]) == 2
    monkeypatch_free = dict(registry._registered["robust"])
    registry._registered["robust"].clear()
    try:
        with pytest.raises(ValueError, match="no criterion of step 'tune' has a registered robustness bound"):
            robust(folder)
    finally:
        registry._registered["robust"].update(monkeypatch_free)


def test_a_folder_without_a_box_is_refused_in_one_line_naming_its_run_file(folder: Path, tmp_path: Path,
                                                                           capsys: pytest.CaptureFixture[str]):
    (tmp_path / "nobox.yaml").write_text(RUN.replace("uncertain: {k: [35.0, 65.0], f: [0.6, 1.4]}\n", ""))
    run(tmp_path / "nobox.yaml", out=tmp_path / "nobox", report=False)
    capsys.readouterr()
    assert main(["robust", str(tmp_path / "nobox")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"mops: {tmp_path / 'nobox' / 'run.yaml'} declares no uncertain box (uncertain: or uncertain_from:; "
                   "docs/robustness.md)"]
    assert main(["robust", str(folder), "--step", "nope"]) == 2  # a step the folder has not completed: one line too
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert line.startswith("mops: ") and "nope" in line and "Error" not in line
