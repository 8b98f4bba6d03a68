"""Exploring a run: select by ranges, replay bit for bit, views of the result types, the live report."""

from __future__ import annotations

import io

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

from mops.commands import explore  # noqa: E402

from mops import registry
from mops.record.reader import RunFolder  # noqa: E402
from mops.record.recorder import Recorder  # noqa: E402
from mops.commands.report.live import LiveReport  # noqa: E402
from mops.commands.report.write import write_report  # noqa: E402
from mops.commands.runner import run  # noqa: E402


@pytest.fixture
def toy_folder(toy_run, tmp_path) -> RunFolder:
    out = tmp_path / "run"
    run(toy_run(), out, report=False, progress=None)
    return RunFolder(out)


def half_finished(toy_run, out, monkeypatch) -> RunFolder:
    """A run killed while saving its second step: step one completed, step two's evaluations recorded."""
    save = Recorder.save_step

    def killed(self, index, name, result, definition):
        if index == 1:
            raise KeyboardInterrupt
        save(self, index, name, result, definition)

    monkeypatch.setattr(Recorder, "save_step", killed)
    with pytest.raises(KeyboardInterrupt):
        run(toy_run(), out, report=False, progress=None)
    monkeypatch.undo()
    return RunFolder(out)


def raw(criteria) -> bytes:
    return np.array([np.nan if c.value is None else c.value for c in criteria], dtype=float).tobytes()


def test_select_returns_what_the_ranges_say(toy_folder):
    evaluations = toy_folder.evaluations
    got = explore.select(toy_folder, {"a": (1.0, 2.0), "first.left": (0.0, 0.7)})
    # by hand: a from the recorded tunables, first.left the max over cases of its scaled values
    expected = [e.id for e in evaluations
                if 1.0 <= e.tunables["a"] <= 2.0
                and 0.0 <= max(c.scaled for c in e.criteria if c.key == "first.left") <= 0.7]
    assert [e.id for e in got] == expected
    assert 0 < len(expected) < len(evaluations)
    # a criterion only step two has: step one's evaluations are outside any range on it
    two = explore.select(toy_folder, {"second.near": (-np.inf, np.inf)})
    assert {e.step for e in two} == {"two"} and len(two) == sum(e.step == "two" for e in evaluations)
    assert [e.id for e in explore.select(toy_folder, {}, step="one")] == [e.id for e in evaluations if e.step == "one"]
    with pytest.raises(KeyError, match="no axes nosuch"):
        explore.select(toy_folder, {"nosuch": (0, 1)})


def test_axes_are_tunables_then_scaled_criteria(toy_folder):
    assert explore.axes(toy_folder) == ["a", "b", "c", "first.left", "first.right", "second.near", "second.bpos"]


def test_replay_reproduces_recorded_raw_criteria_bit_for_bit(toy_folder):
    evaluations = toy_folder.evaluations
    for e in (evaluations[0], evaluations[len(evaluations) // 2], evaluations[-1]):
        again = explore.replay(toy_folder, e)
        assert raw(again.criteria) == raw(e.criteria), e.id
        assert [c.scaled for c in again.criteria] == [c.scaled for c in e.criteria]
    # on other cases: the step's criteria, evaluated on those cases only
    on_heavy = explore.replay(toy_folder, evaluations[-1], cases=["heavy"])
    assert len({c.case for c in on_heavy.criteria}) == 2
    assert all(c.case.startswith("heavy[") for c in on_heavy.criteria)


def test_half_finished_run_is_explored_and_reported_as_such(toy_run, tmp_path, monkeypatch):
    folder = half_finished(toy_run, tmp_path / "run", monkeypatch)
    assert not folder.finished and [s.name for s in folder.steps] == ["one"]
    assert {e.step for e in folder.evaluations} == {"one", "two"}
    last = folder.evaluations[-1]
    assert raw(explore.replay(folder, last).criteria) == raw(last.criteria)
    write_report(folder.path)
    report = folder.path / "report"
    assert "half-finished run: 1 of 2 steps completed" in (report / "criteria.md").read_text()
    assert "half-finished run" in (report / "index.html").read_text()
    assert not list(report.glob(".*.tmp"))  # written through temporary files and renames


def test_live_report_refreshes_at_most_every_interval(toy_folder):
    live = LiveReport(toy_folder.path, every_s=3600.0)
    live()
    assert live.refreshes == 0 and not (toy_folder.path / "report").exists()
    live = LiveReport(toy_folder.path, every_s=0.0, budget=float("inf"))
    live()
    live()
    assert live.refreshes == 2 and live.seconds > 0
    # within its budget: after a refresh of d seconds the next waits d / budget
    budgeted = LiveReport(toy_folder.path, every_s=0.0, budget=0.04)
    budgeted()
    budgeted()
    assert budgeted.refreshes == 1
    report = toy_folder.path / "report"
    page = (report / "index.html").read_text()
    assert '<meta http-equiv="refresh" content="1">' in page and '<script src="plotly.min.js">' in page
    html = (report / "parallel_coordinates.html").read_text()
    assert 'src="plotly.min.js"' in html and len(html) < 500_000  # the bundle once beside, not inside
    assert (report / "plotly.min.js").stat().st_size > 1_000_000
    assert not (report / "convergence.png").exists()  # PNGs and run figures: the final report
    assert LiveReport(toy_folder.path, None).summary(10.0).startswith("live report: 0 refreshes")
    broken = LiveReport(toy_folder.path / "missing", every_s=0.0)
    broken()  # a failing refresh never stops the run: it is kept and reported, and no more are tried
    assert broken.error.startswith("NotARunFolder") and "stopped after a failure" in broken.summary(1.0)


def test_run_reports_live_refreshes_on_its_stream(toy_run, tmp_path):
    stream = io.StringIO()
    run(toy_run(), tmp_path / "run", progress=stream, live_report_every=0.0)
    line = next(s for s in stream.getvalue().splitlines() if s.startswith("live report:"))
    assert "refreshes" in line and "% of the run's" in line
    assert "reloads every" not in (tmp_path / "run" / "report" / "index.html").read_text()  # final: no reload


def test_views_are_found_by_function_then_type():
    import setups.views as views
    from criteria.types import SampleSet, TimeResponse

    resp = TimeResponse(np.linspace(0, 1, 11), {"y": np.linspace(0, 1, 11), "u": np.ones(11)}, {"t_cmd": 0.0})
    assert explore.view_for(resp) is views.time_response_view
    fig = explore.view_for(resp)(resp)
    ax = fig.axes[0]
    assert ax.get_xlabel() == "t [s]" and ax.get_ylabel()
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["y", "u", "command at 0 s"]
    samples = SampleSet({"x": np.random.default_rng(1).normal(size=50)})
    assert explore.view_for(samples) is views.exceedance_view
    with pytest.raises(registry.UnknownPlugin, match="no view registered"):
        explore.view_for(object())


def test_example_views_draw_every_analysis(tmp_path):
    import setups.views  # noqa: F401
    from mops.record.reader import evaluate_design

    again = evaluate_design("setups/example.yaml", {"kp": 0.6, "ki": 0.5}, step="nominal")
    for (analysis, case), result in again.results.items():
        fn = {"lin": "setups.example:linear_loop", "step": "setups.example:step_response"}[analysis]
        fig = explore.view_for(result, fn)(result)
        for ax in fig.axes:
            assert ax.get_xlabel() and ax.get_ylabel() and ax.get_legend() is not None
    poles = setups.views.poles_view(again.results[("lin", "nominal")].closed_loop(), region=(0.5, -0.2, 3.0))
    ax = poles.axes[0]
    assert ax.get_aspect() == 1.0  # equal scales: circles stay circles
    assert any("region" in t.get_text() for t in ax.get_legend().get_texts())


def test_announced_modules_register_the_figures_and_views():
    """Each module pyproject announces in ``mops.modules`` registers figures or views on import."""
    import tomllib
    from pathlib import Path

    pyproject = tomllib.loads((Path(__file__).parent.parent / "pyproject.toml").read_text())
    announced = set(pyproject["project"]["entry-points"]["mops.modules"].values())
    assert registry.import_declared_modules() == {}
    registering = {registry.sources(kind)[n] for kind in ("figures", "views") for n in registry.names(kind)}
    assert announced <= registering
    assert {n for n in registry.names("figures") if n.startswith("flutter_")} == {
        "flutter_root_locus", "flutter_poles", "flutter_gain_plane", "flutter_step", "flutter_actuators",
        "flutter_comparison"}


def test_cli_live_report_flags(toy_run, tmp_path, capsys):
    from mops.cli import main

    assert main(["run", str(toy_run()), "--out", str(tmp_path / "a"), "--live-report-every", "0"]) == 0
    assert "live report: " in capsys.readouterr().err
    assert main(["run", str(toy_run()), "--out", str(tmp_path / "b"), "--no-live-report"]) == 0
    assert "live report: " not in capsys.readouterr().err
    assert (tmp_path / "b" / "report" / "index.html").exists()  # the final report as before
