"""The figures shown in the docs read at the size they are shown: tick labels of at least 9 pt at the
800 px the docs show them at, a unit in every axis label, legends outside the data, one colour per step."""

import re
import shutil

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from criteria.types import TimeResponse  # noqa: E402

SHOWN_PX = 800    # the width [px] of a figure in the docs' content column and the README (an assumption)
SAVED_DPI = 100   # the resolution the figure modules save at
UNIT = re.compile(r"\[[^\]]+\]")


def problems(fig: plt.Figure, dpi: float = SAVED_DPI) -> list[str]:
    """What makes ``fig``, saved at ``dpi``, hard to read at SHOWN_PX: small tick labels, axis labels without
    a unit, legends over an axes' data area (an axes' legend or the figure's)."""
    fig.draw_without_rendering()
    scale = min(1.0, SHOWN_PX / (fig.get_figwidth() * dpi))
    found = []
    for i, ax in enumerate(fig.axes):
        for label in [*ax.get_xticklabels(), *ax.get_yticklabels()]:
            if label.get_visible() and label.get_text() and label.get_fontsize() * scale < 9.0:
                found.append(f"axes {i}: tick label {label.get_text()!r} at {label.get_fontsize() * scale:.1f} pt")
                break
        for text in (ax.get_xlabel(), ax.get_ylabel()):
            if text and not UNIT.search(text):
                found.append(f"axes {i}: axis label {text!r} has no [unit]")
        for legend in [ax.get_legend(), *fig.legends]:
            if legend is not None and legend.get_window_extent().overlaps(ax.get_window_extent()):
                found.append(f"axes {i}: legend inside the axes")
    return found


def test_the_check_finds_unreadable_figures():
    fig, ax = plt.subplots(figsize=(16, 4))
    ax.plot([0, 1], [0, 1], label="a")
    ax.set(xlabel="distance", ylabel="height [m]")
    ax.legend()
    found = problems(fig)
    plt.close(fig)
    assert any("tick label" in p for p in found) and any("'distance' has no [unit]" in p for p in found)
    assert any("legend inside" in p for p in found)


def test_sca_parallel_coordinates_read_at_their_size():
    from setups.sca_figures import parallel_panels

    names = ["sca.gmada", "sca.pmada", "sca.phrt", "sca.dda"]
    table = {f"controller{k}": np.random.default_rng(k).uniform(0, 4, (4, 2)) for k in (1, 2, 3)}
    fig = parallel_panels(names, ["nominal", "worst1"], table)
    assert problems(fig) == []
    colours = {line.get_color() for line in fig.axes[0].get_lines() if not line.get_label().startswith("_")}
    assert len(colours) == 3, "one colour per step"
    assert [t.get_text() for t in fig.axes[-1].get_xticklabels()] == ["gmada", "pmada", "phrt", "dda"]
    plt.close(fig)


def test_criterion_axes_keep_the_set_up_where_set_ups_differ():
    from setups.sca_figures import axis_labels

    assert axis_labels(["sca.damp", "pitch.DAMP"]) == ["sca.damp", "pitch.DAMP"]
    assert axis_labels(["sca.damp", "sca.phrt"]) == ["damp", "phrt"]


def test_backlash_figure_reads_at_its_size():
    from setups.backlash_figure import PLANTS, backlash_view

    t = np.linspace(0.0, 20.0, 201)
    def approach(k):
        return TimeResponse(t, {"x": -4000.0 + 70.0 * t, "gs_height": np.sin(t + k), "thr1": 0.05 + 0.001 * np.cos(t)})
    fig = backlash_view(PLANTS[:2], [(approach(0), approach(1)), (approach(2), approach(3))], after=2.0)
    assert problems(fig) == []
    assert fig.axes[0].get_xlim()[0] > fig.axes[0].get_xlim()[1], "distance to the threshold decreases to the right"
    assert all(x > 0 for line in fig.axes[0].get_lines() for x in line.get_xdata()), "distances are positive"
    plt.close(fig)


@pytest.mark.parametrize("draw", ["draw_poles", "draw_gain_plane"])
def test_flutter_figures_of_the_docs_read_at_their_size(draw, tmp_path, monkeypatch):
    """The main job's two figures, drawn from the committed result (the gain plane on a coarser grid)."""
    from pathlib import Path

    import setups.flutter_figures as ff

    root = Path(__file__).resolve().parents[1]
    shutil.copy(root / "setups" / "flutter_damping.yaml", tmp_path / "run.yaml")
    shutil.copy(root / "setups" / "regress" / "flutter_damping.result.json", tmp_path / "result.json")
    drawn = []
    monkeypatch.setattr(ff, "GRID_POINTS", 9)
    monkeypatch.setattr(ff, "_save", lambda fig, path: drawn.append(fig) or path)
    getattr(ff, draw)(tmp_path, tmp_path)
    assert len(drawn) == 1 and problems(drawn[0]) == []
    plt.close(drawn[0])
