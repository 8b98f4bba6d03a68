"""The report's PNGs (matplotlib): ``scaled_criteria.png`` (worst-case scaled criteria per step with the line
at 1) and ``convergence.png`` (min-max value over the evaluations of each step, best feasible so far)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from mops.commands.explore import scaled_names, worst_case
from mops.commands.report.convergence import convergence_series
from mops.commands.report.files import save_png
from mops.commands.report.style import PNG_FONT_PT, PNG_WIDTH_IN, STEP_COLOURS
from mops.commands.report.tables import run_state
from mops.record.reader import RunFolder

__all__ = ["write_pngs"]

_FLOOR = 1e-3  # scaled values below are drawn at this value on the log axes



def _bottom(values: Sequence[float]) -> float:
    """Lower limit of a log axis: below the smallest value drawn (never below the floor) and below 1."""
    drawn = [v for v in values if np.isfinite(v) and v > 0]
    return min(1.0, max(_FLOOR, min(drawn, default=_FLOOR))) / 1.5


def _log_clip(values: np.ndarray, top: float) -> np.ndarray:
    return np.clip(np.where(np.isfinite(values), values, top), _FLOOR, top)


def write_pngs(folder: RunFolder, out: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    steps = folder.steps
    names = scaled_names(steps)
    note = run_state(folder)
    files = []
    fig, ax = plt.subplots(figsize=(max(PNG_WIDTH_IN, 0.5 * len(names) + 2.5), 5.0), layout="constrained")
    worst = [worst_case(s.criteria, scaled_only=names) for s in steps]
    top = 10.0 * max([1.0, *(v for w in worst for v in w.values() if np.isfinite(v) and v < 1e6)])
    for i, (s, w) in enumerate(zip(steps, worst, strict=True)):
        ax.plot(range(len(names)), _log_clip(np.array([w.get(n, np.nan) for n in names]), top), "o-",
                color=STEP_COLOURS[i % len(STEP_COLOURS)], label=f"step {s.name}", alpha=0.85)
    ax.axhline(1.0, color="r", lw=1.2, label="c^ = 1 (criterion just met)")
    ax.set_xticks(range(len(names)), names, rotation=60, ha="right", fontsize=PNG_FONT_PT)
    ax.tick_params(axis="y", labelsize=PNG_FONT_PT)
    ax.set_yscale("log")
    ax.set_ylim(_bottom([v for w in worst for v in w.values()]), top * 1.5)
    ax.set_ylabel(f"worst-case scaled value c^ [-] (clipped to {_FLOOR:g}..{top:g})")
    ax.grid(alpha=0.3, which="major")
    fig.legend(loc="outside right upper", fontsize=PNG_FONT_PT)
    ax.set_title(f"run {folder.name}: scaled criteria at each step's result" + (f"\n{note}" if note else ""),
                 fontsize=PNG_FONT_PT)
    files.append(out / "scaled_criteria.png")
    save_png(fig, files[-1])
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(PNG_WIDTH_IN, 5.0), layout="constrained")
    series = convergence_series(folder)
    finite = [v for _, _, mm, _ in series for v in mm if np.isfinite(v)]
    top = 10.0 * max([1.0, *np.quantile(finite, [0.9])]) if finite else 10.0
    for i, (name, k, mm, best) in enumerate(series):
        colour = STEP_COLOURS[i % len(STEP_COLOURS)]
        ax.plot(k, _log_clip(mm, top), ".", ms=3, color=colour, alpha=0.5, label=f"{name}: each evaluation")
        ax.step(k, np.where(np.isfinite(best), _log_clip(best, top), np.nan), where="post", color=colour, lw=1.6,
                label=f"{name}: best feasible so far")
    ax.axhline(1.0, color="r", lw=1, label="min-max value 1 (every objective met)")
    ax.set_yscale("log")
    ax.set_ylim(_bottom(finite), top * 1.5)
    ax.set_xlabel("evaluation within step [-]")
    ax.set_ylabel(f"min-max value (max scaled objective) [-]\n(clipped to {_FLOOR:g}..{top:.3g})")
    ax.grid(alpha=0.3)
    ax.tick_params(labelsize=PNG_FONT_PT)
    fig.legend(loc="outside lower center", ncol=2, fontsize=PNG_FONT_PT)
    ax.set_title(f"run {folder.name}: convergence" + (f"\n{note}" if note else ""), fontsize=PNG_FONT_PT)
    files.append(out / "convergence.png")
    save_png(fig, files[-1])
    plt.close(fig)
    return files
