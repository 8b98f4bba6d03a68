"""Parallel coordinates of each step's result over the worst-case scaled criteria grouped by set-up (thesis
Fig. 6.12): plotly, and a PNG sized for a page 800 px wide."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from mops.commands.explore import axis_groups, worst_case
from mops.commands.report.files import save_png
from mops.commands.report.style import PNG_FONT_PT, PNG_WIDTH_IN, STEP_COLOURS
from mops.commands.report.tables import run_state
from mops.record.reader import RunFolder

__all__ = ["grouped_parallel_coordinates", "grouped_parallel_png"]

_GROUPED_TOP = 3.0  # scaled values above are drawn at the top of the grouped axes (thesis Fig. 6.12 style)
_AXES_PER_ROW = 36  # criterion axes per row of the grouped PNG: labels of PNG_FONT_PT side by side


def _grouped_values(folder: RunFolder, groups: Mapping[str, Sequence[str]]
                    ) -> tuple[list[tuple[str, list[str]]], list[str], np.ndarray]:
    """(groups with their criteria, the criteria in axis order, worst-case scaled values: one row per step)."""
    grouped = axis_groups(folder, groups)
    names = [n for _, members in grouped for n in members]
    values = np.array([[worst_case(s.criteria).get(n, np.nan) for n in names] for s in folder.steps],
                      dtype=float).reshape(-1, len(names))
    return grouped, names, values


def grouped_parallel_coordinates(folder: RunFolder, groups: Mapping[str, Sequence[str]]) -> Any:
    """Plotly parallel coordinates of each step's result over the worst-case scaled criteria, the axes
    grouped and ordered by :func:`mops.commands.explore.axis_groups` (labels ``GROUP: criterion``), as thesis
    Fig. 6.12: one line per step, the reference line at c^ = 1; values above 3 drawn at 3, a step
    without the criterion just below 0 ("not in step")."""
    import plotly.graph_objects as go

    grouped, names, values = _grouped_values(folder, groups)
    group_of = {n: label for label, members in grouped for n in members}
    rows = np.vstack([values, np.ones((1, len(names)))])
    absent = -0.15
    dims = [{"label": f"{group_of[n]}: {n.split('.', 1)[1]}", "range": [absent, _GROUPED_TOP],
             "values": np.where(np.isfinite(rows[:, j]), np.minimum(rows[:, j], _GROUPED_TOP), absent),
             "tickvals": [absent, 0.0, 1.0, 2.0, _GROUPED_TOP], "ticktext": ["not in step", "0", "1", "2", ">= 3"]}
            for j, n in enumerate(names)]
    steps = folder.steps
    palette = [*[STEP_COLOURS[i % len(STEP_COLOURS)] for i in range(len(steps))], "#d62728"]
    k = len(palette)
    fig = go.Figure(go.Parcoords(
        line={"color": np.arange(k, dtype=float),
              "colorscale": [[(i + e) / k, c] for i, c in enumerate(palette) for e in (0, 1)],
              "cmin": -0.5, "cmax": k - 0.5, "showscale": True,
              "colorbar": {"tickvals": list(range(k)), "ticktext": [*(f"step {s.name}" for s in steps), "c^ = 1"]}},
        dimensions=dims, labelangle=-45, labelside="bottom"))
    fig.update_layout(title=f"Run {folder.name}: worst-case scaled criteria at each step's result, grouped by set-up "
                      f"({', '.join(label for label, _ in grouped)})", margin={"b": 160, "t": 80},
                      width=max(900, 28 * len(names) + 300))
    return fig


def _criterion_labels(names: Sequence[str]) -> list[str]:
    """Axis labels of ``setup.criterion`` names: the criterion code alone where no other set-up has that code,
    else ``setup.code``."""
    codes = [n.split(".", 1)[1] for n in names]
    return [c if codes.count(c) == 1 else n for n, c in zip(names, codes, strict=True)]


def _rows_of_groups(grouped: Sequence[tuple[str, list[str]]], width: int) -> list[list[tuple[str, list[str]]]]:
    """The groups packed in order into rows of at most ``width`` axes (a larger group fills a row alone)."""
    rows: list[list[tuple[str, list[str]]]] = [[]]
    for group in grouped:
        if rows[-1] and sum(len(m) for _, m in rows[-1]) + len(group[1]) > width:
            rows.append([])
        rows[-1].append(group)
    return rows


def grouped_parallel_png(folder: RunFolder, groups: Mapping[str, Sequence[str]], path: Path) -> Path:
    """The grouped parallel coordinates of :func:`grouped_parallel_coordinates` as a PNG (matplotlib), sized
    for a page 800 px wide: the groups in rows of at most ``_AXES_PER_ROW`` axes, each group's name above its
    axes, a line per step with a marker (one colour per step), c^ = 1 in red, the legend below the rows."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    grouped, names, values = _grouped_values(folder, groups)
    label_of = dict(zip(names, _criterion_labels(names), strict=True))
    column = {n: j for j, n in enumerate(names)}
    rows = _rows_of_groups(grouped, _AXES_PER_ROW)
    width = max(_AXES_PER_ROW, *(sum(len(m) for _, m in row) for row in rows))
    fig, axs = plt.subplots(len(rows), 1, figsize=(PNG_WIDTH_IN, 3.3 * len(rows) + 0.9), layout="constrained",
                            squeeze=False)
    for ax, row in zip(axs[:, 0], rows, strict=True):
        members = [n for _, m in row for n in m]
        x = np.arange(len(members))
        cols = [column[n] for n in members]
        for i, (s, line) in enumerate(zip(folder.steps, values[:, cols], strict=True)):
            ax.plot(x, np.minimum(line, _GROUPED_TOP), "-", marker="os^vD*"[i % 6], ms=4, lw=1.1,
                    color=STEP_COLOURS[i % len(STEP_COLOURS)], label=f"step {s.name}")
        ax.axhline(1.0, color="#d62728", lw=1.0, label="c^ = 1 (criterion just met)")
        start = 0
        for label, group in row:
            if start:
                ax.axvline(start - 0.5, color="k", lw=0.8)
            ax.text(start + (len(group) - 1) / 2, 1.02, label, transform=ax.get_xaxis_transform(), ha="center",
                    va="bottom", fontsize=PNG_FONT_PT, fontweight="bold")
            start += len(group)
        ax.set_xticks(x, [label_of[n] for n in members], rotation=90, fontsize=PNG_FONT_PT)
        ax.tick_params(axis="y", labelsize=PNG_FONT_PT)
        ax.set_xlim(-0.7, width - 0.3)
        ax.set_ylim(0.0, _GROUPED_TOP * 1.05)
        ax.set_ylabel("worst-case c^ [-]", fontsize=PNG_FONT_PT)
        ax.grid(alpha=0.3, axis="y")
    handles, labels = axs[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=3, fontsize=PNG_FONT_PT, frameon=False)
    note = run_state(folder)
    fig.suptitle(f"run {folder.name}: each step's result (thesis Fig. 6.12 layout; c^ >= {_GROUPED_TOP:g} drawn "
                 f"at {_GROUPED_TOP:g})" + (f"; {note}" if note else ""), fontsize=PNG_FONT_PT + 1)
    save_png(fig, path)
    plt.close(fig)
    return path
