"""The command line: run with --json, report files, schema, plug-ins, clear errors."""

import json

import matplotlib.pyplot as plt
import numpy as np
import pytest

from conftest import TOY_RUN
from mops import registry
from mops.cli import main


def test_run_json_is_one_line_and_report_written(toy_run, tmp_path, capsys):
    path = toy_run(TOY_RUN + "report: {figures: [toy_tunables]}\n")
    out = tmp_path / "run"
    assert main(["run", str(path), "--out", str(out), "--json"]) == 0
    captured = capsys.readouterr()
    lines = captured.out.strip().splitlines()
    assert len(lines) == 1
    summary = json.loads(lines[0])
    assert [s["name"] for s in summary["steps"]] == ["one", "two"]
    assert "[one] evals" in captured.err  # progress goes to stderr
    report = out / "report"
    result = json.loads((out / "result.json").read_text())
    # the figures: not blank, each with the limit line at 1
    names = list(dict.fromkeys(f"{c['setup']}.{c['name']}" for s in result["steps"] for c in s["criteria"]
                               if c.get("scaling") or c["role"] in ("objective", "inequality")))
    for name in ("scaled_criteria.png", "convergence.png"):
        image = plt.imread(report / name)
        assert min(image.shape[:2]) >= 400, name  # readable at the size it is written
        # the limit line at 1: one pixel row that is red (anti-aliased: full red, equal green and blue)
        # over most of the width
        red = (image[..., 0] > 0.9) & (np.abs(image[..., 1] - image[..., 2]) < 0.03) & (image[..., 1] < 0.75)
        assert red.sum(axis=1).max() > 0.6 * image.shape[1], name
    html = (report / "parallel_coordinates.html").read_text()
    assert "parcoords" in html and "cdn.plot.ly" not in html.split("<body>")[0]  # standalone, no network
    assert all(f'"label":"{n}' in html for n in names)  # one axis per scaled criterion
    # the table says what result.json says, criterion by criterion (5 significant digits)
    md = (report / "criteria.md").read_text()
    sections = md.split("## Step ")[1:]
    assert len(sections) == len(result["steps"])
    for step, section in zip(result["steps"], sections):
        assert section.startswith(f"{step['name']} ({step['solver']}, {step['nfev']} evaluations)")
        for c in step["criteria"]:
            cells = [c["setup"], c["name"], c["case"]]
            row = next(line for line in section.splitlines() if line.startswith("| " + " | ".join(cells) + " |"))
            assert f"| {c['value']:.5g} | {c['scaled']:.5g} |" in row, row
    assert json.loads((report / "toy_tunables.txt").read_text()) == summary["tunables"]
    # report can be rewritten from the folder alone
    (report / "criteria.md").unlink()
    assert main(["report", str(out)]) == 0
    assert (report / "criteria.md").exists()


def test_config_error_exit_code_and_message(toy_run, capsys):
    path = toy_run(TOY_RUN.replace("lower: -2.0", "lowr: -2.0", 1))
    assert main(["run", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"{path}:4: tunables.a.lowr: unknown key" in err


@pytest.mark.parametrize("command", ["report", "assess", "robust"])
def test_a_folder_that_is_no_run_folder_is_refused_in_one_line(tmp_path, capsys, command):
    """Neither a missing folder nor one without result.json or history.sqlite: exit 2, the message alone."""
    assert main([command, str(tmp_path / "missing")]) == 2
    assert capsys.readouterr().err.strip().splitlines() == [f"mops: {tmp_path / 'missing'}: no such run folder"]
    assert main([command, str(tmp_path)]) == 2
    assert capsys.readouterr().err.strip().splitlines() == [
        f"mops: {tmp_path} holds neither result.json nor history.sqlite: not a run folder"]


def test_schema_and_plugins(capsys):
    assert main(["schema"]) == 0
    assert json.loads(capsys.readouterr().out)["title"] == "RunConfig"
    assert main(["plugins"]) == 0
    out = capsys.readouterr().out
    assert "minmax" in out and "rcam" in out


def test_unknown_plugin_is_a_clear_error(capsys):
    assert main(["bench", "nosuchbench"]) == 2
    assert "no benchmark named 'nosuchbench'" in capsys.readouterr().err
    with pytest.raises(registry.UnknownPlugin):
        registry.get("models", "nosuchmodel")


def test_version_is_the_installed_distributions(capsys):
    from importlib.metadata import version

    with pytest.raises(SystemExit) as stop:
        main(["--version"])
    assert stop.value.code == 0
    assert capsys.readouterr().out.strip() == f"mops {version('mops-flightcontrol')}"
