"""Report figures of the lateral SCA run (thesis Ch. 5): parallel coordinates of the
controllers (thesis Fig. 5.9), simulations over the cases, loop frequency responses at the breaks,
closed-loop poles with the damping line, and each controller's worst damping on a fresh grid of
tolerance corners and as found by a search of the tolerance box.

Each ``draw(run_dir, out_dir) -> list[Path]`` reads the run folder through :class:`mops.record.reader.RunFolder`
and recomputes the analyses at every step's result (one controller per step) for every case.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from criteria.linear import eigenvalues  # noqa: E402
from criteria.loops import loop_gain_matrices  # noqa: E402
from mops.api import RunFolder, load_run, register_figure, register_view  # noqa: E402
from setups.sca_lateral import (  # noqa: E402
    LOOP_BREAKS, fresh_corner_damping, linear, linear_worst, simulation, worst_damping)

__all__ = ["case_criteria", "axis_labels", "parallel_panels", "parallel_coordinates_view", "draw_parallel", "draw_simulations", "draw_loops", "draw_poles", "draw_fresh_damping"]

DAMPING_LINE = 0.4  # the damp criterion's bad value (setups/sca_lateral.yaml)
_PANELS = {"roll": ("phi", "psi_dot"), "heading": ("psi", "phi"), "crosswind": ("phi", "dR")}


def _controllers(run_dir: Path) -> tuple[list[tuple[str, dict]], dict]:
    """(step name, tunables) of every completed step and the run's cases by name."""
    folder = RunFolder(run_dir)
    return [(s.name, s.values) for s in folder.steps], load_run(folder.path / "run.yaml").cases


def _save(fig: plt.Figure, path: Path) -> Path:
    """Write ``fig`` as a PNG at 110 dpi, close it, return its path."""
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def case_criteria(folder: RunFolder) -> tuple[list[str], list[str], dict[str, np.ndarray]]:
    """(criterion names, case names, step name -> scaled values c^ [-] (criteria x cases)) of every
    completed step's design re-evaluated with the last step's criteria on every case of the run (so a
    step tuned on fewer cases, controller 1, is shown on all of them)."""
    cases = list(folder.config.cases)
    last = len(folder.config.steps) - 1
    table: dict[str, np.ndarray] = {}
    names: list[str] = []
    for step in folder.steps:
        crit = folder.evaluate(step.values, step=last, cases=cases).criteria
        names = list(dict.fromkeys(c.key for c in crit))
        scaled = {(c.key, c.case): c.scaled for c in crit}
        table[step.name] = np.array([[scaled[(n, k)] for k in cases] for n in names])
    return names, cases, table


SHOWN_WIDTH_IN = 8.0
"""Width [in] of the parallel-coordinates figure: at 100 dpi the 800 px it is shown at in the docs, so its
font sizes are the sizes a reader sees."""
STYLE = {"font.size": 10, "xtick.labelsize": 9, "ytick.labelsize": 9, "legend.fontsize": 9, "axes.titlesize": 10}


def axis_labels(names: list[str]) -> list[str]:
    """Criterion axis labels: the code alone where every criterion is of one set-up, else ``setup.code``."""
    return [n.split(".")[-1] for n in names] if len({n.split(".")[0] for n in names}) == 1 else list(names)


def parallel_panels(names: list[str], cases: list[str], table: dict[str, np.ndarray], *, clip: float = 3.0,
                    ax=None) -> plt.Figure:
    """Parallel coordinates (thesis Fig. 5.9): one panel per case and one of the max over cases, one axis per
    criterion, one colour per step (``table``: step name -> scaled values c^ [-], criteria x cases), values
    clipped at ``clip`` and marked with a triangle where clipped, the line c^ = 1 (satisfactory below); the
    legend above the panels. ``ax``: a sequence of len(cases) + 1 axes."""
    panels = [*cases, "max over cases"]
    with plt.rc_context(STYLE):
        if ax is None:
            _, ax = plt.subplots(len(panels), 1, figsize=(SHOWN_WIDTH_IN, 1.7 * len(panels) + 1.2), sharex=True,
                                 layout="constrained")
        fig = ax[0].figure
        x = np.arange(len(names))
        for k, (step, values) in enumerate(table.items()):
            for a, j in zip(ax, range(len(panels))):
                y = values[:, j] if j < len(cases) else values.max(axis=1)
                a.plot(x, np.minimum(y, clip), "-o", color=f"C{k}", lw=1.2, ms=3, label=step if j == 0 else None)
                over = y > clip
                a.plot(x[over], np.full(over.sum(), clip), "^", color=f"C{k}", ms=6)
        for a, panel in zip(ax, panels):
            a.axhline(1.0, color="k", lw=0.8)
            a.set(ylabel="c^ [-]", ylim=(0.0, clip * 1.08), yticks=np.arange(0.0, clip + 0.5, 1.0))
            a.set_title(panel if panel == "max over cases" else f"case {panel}", loc="left")
            a.grid(alpha=0.3)
        ax[-1].set_xticks(x, axis_labels(names), rotation=90)
        fig.legend(loc="outside upper center", ncol=len(table) + 1,
                   handles=[*ax[0].get_legend_handles_labels()[0], plt.Line2D([], [], color="k", lw=0.8)],
                   labels=[*table, "c^ = 1"])
    return fig


@register_view(RunFolder)
def parallel_coordinates_view(folder: RunFolder, *, ax=None, clip: float = 3.0):
    """Parallel coordinates of the steps' designs (:func:`parallel_panels` of :func:`case_criteria`)."""
    names, cases, table = case_criteria(folder)
    return parallel_panels(names, cases, table, clip=clip, ax=ax)


@register_figure("sca_parallel")
def draw_parallel(run_dir: Path, out_dir: Path) -> list[Path]:
    """Parallel coordinates of the three controllers over every (criterion, case) and the max over cases
    (thesis Fig. 5.9), with a markdown table of the worst case per criterion and controller."""
    folder = RunFolder(run_dir)
    names, cases, table = case_criteria(folder)
    fig = parallel_coordinates_view(folder)
    rows = ["| criterion | " + " | ".join(table) + " |", "|---|" + "---|" * len(table)]
    rows += [f"| {label} | " + " | ".join(f"{v[i].max():.2f} ({cases[int(np.argmax(v[i]))]})"
                                                    for v in table.values()) + " |" for i, label in enumerate(axis_labels(names))]
    table_path = Path(out_dir) / "sca_parallel.md"
    table_path.write_text("Worst scaled value c^ over the cases (and its case) per controller.\n\n"
                          + "\n".join(rows) + "\n")
    fig.savefig(Path(out_dir) / "sca_parallel.png", dpi=100)
    plt.close(fig)
    return [Path(out_dir) / "sca_parallel.png", table_path]


@register_figure("sca_simulations")
def draw_simulations(run_dir: Path, out_dir: Path) -> list[Path]:
    """The three simulations of Table 5.1 for every controller (colour) and case (line style) [deg]."""
    steps, cases = _controllers(Path(run_dir))
    files = []
    for sim, signals in _PANELS.items():
        fig, axes = plt.subplots(1, 2, figsize=(11, 4))
        for k, (step, tunables) in enumerate(steps):
            for j, case in enumerate(cases.values()):
                r = simulation(tunables, case, sim)
                for ax, name in zip(axes, signals):
                    ax.plot(r.t, np.degrees(r[name]), color=f"C{k}", ls=("-", "--", ":", "-.")[j % 4], lw=1,
                            label=f"{step} {case.name}" if ax is axes[0] else None)
        for ax, name in zip(axes, signals):
            ax.set(xlabel="t [s]", ylabel=f"{name} [deg{'/s' if name.endswith('_dot') else ''}]", title=f"{sim}: {name}")
            ax.grid(True)
        axes[0].legend(fontsize=6)
        files.append(_save(fig, Path(out_dir) / f"sca_sim_{sim}.png"))
    return files


@register_figure("sca_loops")
def draw_loops(run_dir: Path, out_dir: Path) -> list[Path]:
    """Bode magnitude and phase of the loop gains at the four breaks of Table 5.1, last controller, all cases."""
    steps, cases = _controllers(Path(run_dir))
    tunables = steps[-1][1]
    w = np.logspace(-2, 2, 400)
    fig, axes = plt.subplots(2, len(LOOP_BREAKS), figsize=(14, 6), sharex=True)
    for j, case in enumerate(cases.values()):
        loop = linear(tunables, case)
        for i, brk in enumerate(LOOP_BREAKS.values()):
            A, b, c, d = loop_gain_matrices(loop, brk)
            L = np.array([c @ np.linalg.solve(1j * wk * np.eye(len(A)) - A, b) + d for wk in w])
            axes[0, i].semilogx(w, 20 * np.log10(np.abs(L)), color=f"C{j}", lw=1, label=case.name)
            axes[1, i].semilogx(w, np.degrees(np.unwrap(np.angle(L))), color=f"C{j}", lw=1)
            axes[0, i].set_title(f"L at {brk}")
    for i in range(len(LOOP_BREAKS)):
        axes[0, i].axhline(0.0, color="k", lw=0.5)
        axes[1, i].axhline(-180.0, color="k", lw=0.5)
        axes[1, i].set_xlabel("w [rad/s]")
    axes[0, 0].set_ylabel("|L| [dB]")
    axes[1, 0].set_ylabel("phase [deg]")
    axes[0, 0].legend(fontsize=6)
    return [_save(fig, Path(out_dir) / "sca_loops.png")]


@register_figure("sca_poles")
def draw_poles(run_dir: Path, out_dir: Path) -> list[Path]:
    """Closed-loop poles of every controller (colour) and case (marker), with the damping line."""
    steps, cases = _controllers(Path(run_dir))
    fig, ax = plt.subplots(figsize=(7, 6))
    for k, (step, tunables) in enumerate(steps):
        for j, case in enumerate(cases.values()):
            lam = eigenvalues(linear(tunables, case))
            lam = lam[np.abs(lam) < 6.0]
            ax.plot(lam.real, lam.imag, "ox+^"[j % 4], color=f"C{k}", ms=4, ls="",
                    label=f"{step} {case.name}")
    y = np.linspace(0.0, 6.0, 2)
    slope = np.sqrt(1 - DAMPING_LINE**2) / DAMPING_LINE
    for sign in (1, -1):
        ax.plot(-y / slope, sign * y, "k--", lw=0.8)
    ax.set(xlabel="real [1/s]", ylabel="imag [rad/s]", title=f"closed-loop poles, damping line {DAMPING_LINE}")
    ax.set_aspect("equal", adjustable="datalim")  # the damping line at its true angle
    ax.grid(True)
    ax.legend(fontsize=6)
    return [_save(fig, Path(out_dir) / "sca_poles.png")]


@register_figure("sca_fresh_damping")
def draw_fresh_damping(run_dir: Path, out_dir: Path) -> list[Path]:
    """Markdown table: each controller's worst lateral damping [-] on 64 random corners of the 14 lateral
    tolerances (seeded; not the tuning cases) and as found by the search of
    :func:`setups.sca_lateral.worst_damping` (the 512 corners of the 9 tolerances most influential on its
    damping, then NOMAD in the box of all 14), and every controller at the first controller's worst point."""
    steps, _ = _controllers(Path(run_dir))
    base = {"mass": 120000.0}
    searched = {step: worst_damping(tunables, base=base) for step, tunables in steps}
    first = steps[0][0]
    n_corners = 2 ** len(searched[first]["chosen"])
    rows = [f"| controller | 64 fresh corners | search: worst of {n_corners} corners | search: refined in the box "
            f"| at {first}'s worst point |", "|---|---|---|---|---|"]
    for step, tunables in steps:
        fresh, _ = fresh_corner_damping(tunables, n=64, base=base)
        at_first = linear_worst(tunables, searched[first]["params"], ("damp",))[2]
        rows.append(f"| {step} | {fresh:.3f} | {searched[step]['corner_damping']:.3f} "
                    f"| {searched[step]['damping']:.3f} | {at_first:.3f} |")
    point = ", ".join(f"{k.removeprefix('tol_')} {v:.3g}" for k, v in searched[first]["params"].items()
                      if k != "mass")
    path = Path(out_dir) / "sca_fresh_damping.md"
    path.write_text(f"Worst lateral damping [-] per controller (bad value {DAMPING_LINE}: below it the damp "
                    f"criterion is violated). {first}'s worst point found by the search (tolerance factors, "
                    f"120 t): {point}.\n\n" + "\n".join(rows) + "\n")
    return [path]
