"""The engine's figures read at the size the docs show them: the grouped parallel coordinates of
``mops.commands.report`` (drawn from the committed autoland result), the PNGs ``mops report`` writes, and the
exceedance panels of ``mops.commands.assess.figure`` (the flare's assessment block on drawn samples)."""

import shutil
from pathlib import Path
from types import SimpleNamespace

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pytest
from test_docs_figures import problems

from criteria.types import SampleSet
from mops.commands.report import grouped, parcoords, pngs, style
from mops.commands.assess.figure import FIGURE_DPI, exceedance_figure
from mops.runfile import load_run
from mops.record.reader import RunFolder

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def autoland_run(tmp_path_factory) -> Path:
    """A run folder of the committed autoland design (no record: its run file and result only)."""
    folder = tmp_path_factory.mktemp("autoland")
    (folder / "run.yaml").write_text(load_run(ROOT / "setups" / "autoland.yaml").resolved)
    shutil.copy(ROOT / "setups" / "results" / "autoland.result.json", folder / "result.json")
    return folder


def _drawn(monkeypatch) -> list[plt.Figure]:
    drawn: list[plt.Figure] = []
    for module in (grouped, pngs):
        monkeypatch.setattr(module, "save_png", lambda fig, path: drawn.append(fig))
    return drawn


def test_grouped_parallel_png_reads_at_its_size(autoland_run, tmp_path, monkeypatch):
    from setups.autoland_figures import GROUPS

    drawn = _drawn(monkeypatch)
    folder = RunFolder(autoland_run)
    grouped.grouped_parallel_png(folder, GROUPS, tmp_path / "p.png")
    fig = drawn[0]
    assert problems(fig, dpi=style.PNG_DPI) == []
    for ax in fig.axes:
        steps = [line for line in ax.get_lines() if line.get_label().startswith("step ")]
        assert len(steps) == len(folder.steps) == len({line.get_color() for line in steps}), "one colour per step"
    labels = [t.get_text() for ax in fig.axes for t in ax.get_xticklabels()]
    assert len(labels) == len(set(labels)), "a code two set-ups share keeps its set-up"
    assert {"tecs.DAMP", "pitch.DAMP", "phrt"} <= set(labels)
    plt.close(fig)


def test_report_pngs_read_at_their_size(tmp_path, monkeypatch):
    """The flutter run's scaled criteria and convergence PNGs (the committed result, a one-step record)."""
    shutil.copy(ROOT / "setups" / "flutter_damping.yaml", tmp_path / "run.yaml")
    shutil.copy(ROOT / "setups" / "regress" / "flutter_damping.result.json", tmp_path / "result.json")
    drawn = _drawn(monkeypatch)
    pngs.write_pngs(RunFolder(tmp_path), tmp_path)
    assert len(drawn) == 2
    for fig in drawn:
        assert problems(fig, dpi=style.PNG_DPI) == []
        plt.close(fig)


def _assessment() -> SimpleNamespace:
    """The flare's assessment block over 500 drawn landings (seed 0), its rows made by its own statistics."""
    block = load_run(ROOT / "setups" / "flare.yaml").config.assessment
    rng = np.random.default_rng(0)
    centre = {"x_td": (450.0, 80.0), "vz_td": (1.8, 0.3), "htp60": (8.0, 2.0), "y_gear_td": (6.0, 1.2),
              "phi_abs_td": (0.01, 0.008)}
    result = SampleSet({k: np.abs(rng.normal(m, s, 500)) for k, (m, s) in centre.items()})
    rows = []
    for name, q in block.quantities.items():
        at = {"probability": q.probability, "side": q.side}
        normal = block.statistics.call("limit", result, q.sample, **at)
        gpd = block.statistics.call("tail", result, q.sample, **at)
        rows.append({"quantity": name, "normal": normal, "gpd": gpd, "gpd_interval": [0.9 * gpd, 1.1 * gpd],
                     "met": normal < q.limit if q.side == "upper" else normal > q.limit})
    return SimpleNamespace(block=block, result=result, rows=rows, subset={}, run="flare", landings=500, seed=0,
                           step="drawn")


def test_exceedance_figure_reads_at_its_size():
    a = _assessment()
    fig = exceedance_figure(a)
    assert problems(fig, dpi=FIGURE_DPI) == []
    for ax, row in zip(fig.axes, a.rows, strict=True):
        assert row["quantity"] not in ax.get_title(), "panels are titled by what they show, not by a code"
        labels = ax.get_legend_handles_labels()[1]
        assert "GPD tail fit" in labels and any(t.startswith("GPD limit, 90 % interval") for t in labels)
        curve = next(line for line in ax.get_lines() if line.get_gid() == "gpd_curve")
        assert len(curve.get_xdata()) > 5, "the GPD estimate is drawn as a curve"
    bank = fig.axes[-1]
    assert bank.get_xlabel().endswith("[deg]")
    limit = next(line for line in bank.get_lines() if line.get_gid() == "limit")
    assert limit.get_xdata()[0] == pytest.approx(np.degrees(a.block.quantities["phitd_rad"].limit))
    plt.close(fig)


def test_plotly_parallel_coordinates_read_at_their_size(autoland_run):
    """The interactive parallel coordinates (their PNG in docs/explore.md is exported 1000 px wide and shown
    800 px wide): text of at least 9 pt there, and a unit on every axis."""
    fig = parcoords.parallel_coordinates(RunFolder(autoland_run))
    shown_pt = parcoords.PARCOORDS_FONT_PX * 800 / 1000 * 72 / 96  # px of the export -> pt at the shown width
    assert shown_pt >= 9.0
    trace = fig.data[0]
    assert {trace.labelfont.size, trace.tickfont.size, trace.rangefont.size, fig.layout.font.size} == {
        parcoords.PARCOORDS_FONT_PX}
    labels = [d.label for d in trace.dimensions]
    assert labels and all("[" in label and "]" in label for label in labels), labels
