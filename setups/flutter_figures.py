"""Report figures of the flutter damping run (docs/flutter.md): root loci, poles with Gamma, the gain
plane, step responses, the actuator study and the LMI comparison.

Each ``draw(run_dir, out_dir) -> list[Path]`` reads the run folder (:class:`mops.record.reader.RunFolder`) and writes PNGs (matplotlib, Agg) and, for the tables, Markdown files. The
tuned gains, the model cases and the criterion scalings (with that step's ``scalings:`` overrides)
are the last step's; the scalings are those of its set-up holding DAMP, SIGMA and OMEGA.
The run folder's contents and the gain-plane gridding (shared by two figures) are cached per run
folder and ``result.json`` state (modification time and content digest), so a re-run into the same
folder in one process is read afresh.
"""

from __future__ import annotations

import hashlib
import time
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import matplotlib
import yaml

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from criteria.linear import max_real_part, min_damping  # noqa: E402
from criteria.time import peak_abs  # noqa: E402
from models.flutter import (ACTUATORS, PARAMETERS, WING_STATES, divergence_speed, flutter_speed,  # noqa: E402
                            locked_aileron_matrix, plant, structural_matrices)
from mops.api import (Case, RunConfig, RunFolder, Scaling, StepConfig, effective, register_figure,  # noqa: E402
                      register_view)
from setups.flutter import (GAINS, alpha0_step, case_plant, closed_loop,  # noqa: E402
                            closed_loop_poles, gain_plane, gamma_values, retune)
from setups.flutter_lmi import regional_pole_placement  # noqa: E402
from setups.views import poles_view  # noqa: E402

__all__ = ["draw_root_locus", "draw_poles", "draw_gain_plane", "draw_step", "draw_actuators",
           "draw_comparison", "closed_loop_view"]

DIVE_SPEED = 250.0  # m/s EAS, U_D (docs/models/flutter.md)
GRID_POINTS = 61  # per axis of the gain plane
PLANE = ("k_theta", "k_thetadot")  # the invariance plane (two gains), the others held
REFINE_CELLS = 3  # half-width of the refined window, in coarse grid cells
RETUNE_EVALS = 250  # pattern-search budget per start and actuator
GAMMA = ("DAMP", "SIGMA", "OMEGA")  # the re-tune's objectives (scaled as in the run file)
_ZERO = dict.fromkeys(GAINS, 0.0)


@dataclass(frozen=True, eq=False)  # hashed by identity: a cache key of the studies on one loaded run
class _Run:
    tunables: dict[str, float]
    cases: list[Case]
    actuator: str
    scalings: dict[str, Scaling]
    bounds: list[tuple[float, float]]
    seconds: float  # wall time of all recorded evaluations


def _run(run_dir: Path) -> _Run:
    """The run in ``run_dir``, loaded once per state of its ``result.json`` (the last file a run writes)."""
    run_dir = Path(run_dir).resolve()
    result = run_dir / "result.json"
    return _load_run(run_dir, result.stat().st_mtime_ns, hashlib.sha256(result.read_bytes()).hexdigest())


@lru_cache(maxsize=8)
def _load_run(run_dir: Path, result_mtime_ns: int, result_sha256: str) -> _Run:
    """Load ``run_dir``; the ``result.json`` stamp arguments only key the cache."""
    # the recorded run file, validated by the engine's schema (not re-checked against today's code)
    folder = RunFolder(run_dir)
    cfg = folder.config
    cases = {e.name: e for name, c in cfg.cases.items() for e in c.expand(name)}
    last = folder.step()
    step = next(s for s in cfg.steps if s.name == last.name)
    name = _gamma_setup(cfg, step)
    crit = cfg.setups[name].criteria
    # the scalings as they held in the drawn step, the step's ``scalings:`` overrides applied
    scalings = {n: effective(step, f"{name}.{n}", crit[n]).scaling for n in GAMMA}
    actuator = cfg.analyses[crit["DAMP"].analysis].args.get("actuator", "robust_12hz")
    return _Run({g: last.values[g] for g in GAINS}, [cases[n] for n in last.cases],
                actuator, scalings, [(cfg.tunables[g].lower, cfg.tunables[g].upper) for g in GAINS], folder.seconds)


def _gamma_setup(cfg: RunConfig, step: StepConfig) -> str:
    """The name of the one set-up of ``step`` that holds the criteria :data:`GAMMA`."""
    names = [n for n in step.setups if set(GAMMA) <= set(cfg.setups[n].criteria)]
    if len(names) != 1:
        raise ValueError(f"step {step.name!r}: expected one set-up with criteria {', '.join(GAMMA)}, found {names}")
    return names[0]


def _systems(run: _Run, actuator: str | None = None) -> list:
    return [case_plant(c, actuator or run.actuator) for c in run.cases]


SHOWN_WIDTH_IN = 8.0
"""Width [in] of the figures shown in the docs and the README (poles, gain plane): at 100 dpi the 800 px
they are shown at, so their font sizes are the sizes a reader sees."""
STYLE = {"font.size": 10, "xtick.labelsize": 9, "ytick.labelsize": 9, "legend.fontsize": 9, "axes.titlesize": 10}


def _save(fig: plt.Figure, path: Path) -> Path:
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def _write_table(path: Path, header: list[str], rows: list[list[str]]) -> Path:
    """A markdown table; a ``|`` inside a cell is escaped, so that it stays one cell."""
    def line(cells: list[str]) -> str:
        return "| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |"

    lines = [line(header), "|" + "---|" * len(header)] + [line(r) for r in rows]
    path.write_text("\n".join(lines) + "\n")
    return path


def _gamma_boundary(ax: plt.Axes, run: _Run) -> None:
    """Draw the boundary of Gamma (damping sector, real-part line, circle, rad/s), each line in the legend."""
    zeta, sigma, omega = run.scalings["DAMP"].bad_low, run.scalings["SIGMA"].bad_high, run.scalings["OMEGA"].bad_high
    r = np.linspace(0, 40, 2)
    for sign in (1, -1):
        ax.plot(-r * zeta, sign * r * np.sqrt(1 - zeta**2), "k--", lw=0.8,
                label=f"Gamma: damping = {zeta:g}" if sign == 1 else None)
    ax.axvline(sigma, color="k", ls=":", lw=0.8, label=f"Gamma: Re s = {sigma:g} rad/s")
    phi = np.linspace(np.pi / 2, 3 * np.pi / 2, 200)
    ax.plot(omega * np.cos(phi), omega * np.sin(phi), "k-.", lw=0.8,
            label=f"Gamma: |s| = {omega:g} rad/s (oscillatory poles)")


# -- 1. open-loop root loci ---------------------------------------------------------------------------
@register_figure("flutter_root_locus")
def draw_root_locus(run_dir: Path, out_dir: Path) -> list[Path]:
    """Open-loop aeroelastic poles over 0..330 m/s (paper Fig. 4), flutter speed and 1.15 U_D."""
    run = _run(run_dir)
    speeds = np.arange(0.0, 331.0, 2.0)
    poles = np.array([np.linalg.eigvals(plant(u, actuator=run.actuator).A) for u in speeds])
    aero = [p[np.argsort(np.abs(p))[:4]] for p in poles]  # the 4 slowest: bending and torsion pairs
    upper = np.array([p[p.imag > 0][np.argsort(p[p.imag > 0].imag)] for p in aero])  # bending first
    crossing = flutter_speed(lambda u: plant(u, actuator=run.actuator).A, 0.0, 1000.0)
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2))
    for j, name in enumerate(("bending", "torsion")):
        axes[0].plot(upper[:, j].real, upper[:, j].imag, ".-", ms=2, label=name)
        axes[1].plot(speeds, -upper[:, j].real / np.abs(upper[:, j]), label=name)
        axes[2].plot(speeds, np.abs(upper[:, j]), label=name)
    axes[0].axvline(0, color="k", lw=0.6)
    axes[0].set(xlabel="Re s [rad/s]", ylabel="Im s [rad/s]", title=f"root loci, U = 0..330 m/s ({run.actuator})")
    axes[0].set_aspect("equal", adjustable="datalim")
    axes[1].set(xlabel="U [m/s EAS]", ylabel="damping [-]", title="damping")
    axes[2].set(xlabel="U [m/s EAS]", ylabel="|s| [rad/s]", title="frequency")
    for ax in axes[1:]:
        ax.axvline(crossing.speed, color="r", lw=0.8, label=f"U_F = {crossing.speed:.1f} m/s")
        ax.axvline(1.15 * DIVE_SPEED, color="k", ls="--", lw=0.8, label=f"1.15 U_D = {1.15 * DIVE_SPEED:.1f} m/s")
    axes[1].axhline(0, color="k", lw=0.6)
    for ax in axes:
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    return [_save(fig, Path(out_dir) / "flutter_root_locus.png"), _model_checks(Path(out_dir) / "flutter_checks.md")]


def _model_checks(path: Path) -> Path:
    """The section checks of docs/models/flutter.md, recomputed: coupled frequencies, flutter, divergence."""
    m, _, k = (np.array(x) for x in structural_matrices()(PARAMETERS.vector()))
    w = np.sqrt(np.sort(np.linalg.eigvals(np.linalg.solve(m, k)).real))
    locked = flutter_speed(lambda u: locked_aileron_matrix(u), 0.0, 1000.0)
    diverge = divergence_speed(lambda u: locked_aileron_matrix(u), 0.0, 1500.0)
    rows = [["coupled frequencies at U = 0 [rad/s]", f"{w[0]:.2f}, {w[1]:.2f}", "8.79, 18.89"],
            ["locked-aileron flutter [m/s], [rad/s]", f"{locked.speed:.1f}, {locked.frequency:.2f}", "272.4, 16.95"],
            ["locked-aileron divergence [m/s]", f"{diverge.speed:.0f}", "about 824"]]
    for name in ACTUATORS:
        f = flutter_speed(lambda u, n=name: plant(u, actuator=n).A, 0.0, 1000.0)
        rows.append([f"7-state flutter, {name} holding zero command [m/s]", f"{f.speed:.1f}",
                     "about 272.0" if name == "robust_12hz" else "-"])
    return _write_table(path, ["check (root-crossing search to 0.1 m/s)", "this model", "docs/models/flutter.md"], rows)


# -- 2. closed-loop poles with Gamma ---------------------------------------------------------------
@register_figure("flutter_poles")
def draw_poles(run_dir: Path, out_dir: Path) -> list[Path]:
    """Closed-loop poles of every case of the last step with the boundary of Gamma (paper Fig. 10c)."""
    run = _run(run_dir)
    systems = _systems(run)
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(1, 2, figsize=(SHOWN_WIDTH_IN, 6.6), layout="constrained", sharey=True)
        for ax, gains, title in ((axes[0], _ZERO, "open loop (zero gains)"), (axes[1], run.tunables, "closed loop (tuned)")):
            p = closed_loop_poles(np.array([gains[g] for g in GAINS]), systems)[0]
            mf = np.array([c.params["mass_factor"] for c in run.cases])
            for m in np.unique(mf):
                sel = p[mf == m].ravel()
                ax.plot(sel.real, sel.imag, "x", ms=4, label=f"mass factor {m:g}")
            _gamma_boundary(ax, run)
            outside = int(np.sum(np.abs(p) > 30))
            ax.set(xlim=(-30, 2), ylim=(-25, 25), xlabel="Re s [rad/s]")
            ax.set_aspect("equal")  # the |s| circle stays a circle
            ax.set_title(f"{title}\n{len(systems)} cases; {outside} actuator poles beyond |s| = 30")
            ax.grid(alpha=0.3)
        axes[0].set_ylabel("Im s [rad/s]")
        fig.legend(*axes[1].get_legend_handles_labels(), loc="outside lower center", ncol=2)
    return [_save(fig, Path(out_dir) / "flutter_poles.png")]


# -- 3. parameter-space view -------------------------------------------------------------------------
def _grid_level(run: _Run, xs: np.ndarray, ys: np.ndarray) -> dict:
    """One gridded window of the plane: worst criteria, the Gamma set and its best point."""
    x, y = PLANE
    g = gain_plane(run.tunables, _systems(run), x, xs, y, ys)
    s = run.scalings
    gamma = (g["DAMP"] >= s["DAMP"].bad_low) & (g["SIGMA"] <= s["SIGMA"].bad_high) & (g["OMEGA"] <= s["OMEGA"].bad_high)
    # best grid point: the grid's min-max, the smallest largest scaled criterion (run-file scalings;
    # they are monotonic, so the worst case value gives the worst scaled value)
    score = np.max([s[n](g[n]) for n in GAMMA], axis=0)
    iy, ix = np.unravel_index(np.argmin(score), score.shape)
    return {"xs": xs, "ys": ys, "g": g, "gamma": gamma,
            "best": {**run.tunables, x: float(xs[ix]), y: float(ys[iy])}}


@lru_cache(maxsize=8)
def _plane(run: _Run) -> tuple[dict, dict, float]:
    """Grid the plane over the tunable bounds, then refine around the coarse best point.

    The plane's two gains are free of the min-max result; the other two are held at it.
    Returns (coarse, fine, seconds).
    """
    start = time.perf_counter()
    (bx, by) = (run.bounds[GAINS.index(n)] for n in PLANE)
    coarse = _grid_level(run, np.linspace(*bx, GRID_POINTS), np.linspace(*by, GRID_POINTS))
    cx, cy = (coarse["best"][n] for n in PLANE)
    hx, hy = REFINE_CELLS * (bx[1] - bx[0]) / (GRID_POINTS - 1), REFINE_CELLS * (by[1] - by[0]) / (GRID_POINTS - 1)
    fine = _grid_level(run, np.linspace(max(bx[0], cx - hx), min(bx[1], cx + hx), GRID_POINTS),
                       np.linspace(max(by[0], cy - hy), min(by[1], cy + hy), GRID_POINTS))
    return coarse, fine, time.perf_counter() - start


def _draw_plane(ax: plt.Axes, level: dict, run: _Run, title: str) -> None:
    x, y = PLANE
    g, xs, ys = level["g"], level["xs"], level["ys"]
    ax.contourf(xs, ys, (g["SIGMA"] < 0).astype(float), levels=[0.5, 1.5], colors=["#d8e8f8"])
    if level["gamma"].any():
        ax.contourf(xs, ys, level["gamma"].astype(float), levels=[0.5, 1.5], colors=["#5a9a5a"])
    ax.contour(xs, ys, g["DAMP"], levels=[run.scalings["DAMP"].bad_low], colors="g", linewidths=0.8)
    ax.contour(xs, ys, g["SIGMA"], levels=[run.scalings["SIGMA"].bad_high, 0.0], colors=["b", "k"], linewidths=0.8)
    ax.contour(xs, ys, g["OMEGA"], levels=[run.scalings["OMEGA"].bad_high], colors="m", linewidths=0.8)
    ax.plot(run.tunables[x], run.tunables[y], "r+", ms=14, mew=2)
    ax.plot(level["best"][x], level["best"][y], "kx", ms=9)
    ax.set(xlabel=f"{x} [rad/rad]", ylabel=f"{y} [rad s/rad]", xlim=(xs[0], xs[-1]), ylim=(ys[0], ys[-1]))
    ax.set_title(title)


def _gain_plane_key(run: _Run) -> list:
    """Legend entries of the gain-plane figure: the regions, the boundary lines (run's Gamma values), the points."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    s = run.scalings
    return [Patch(color="#d8e8f8", label=f"all {len(run.cases)} cases stable"),
            Patch(color="#5a9a5a", label="all cases Gamma-stable"),
            Line2D([], [], color="g", lw=0.8, label=f"worst DAMP = {s['DAMP'].bad_low:g}"),
            Line2D([], [], color="b", lw=0.8, label=f"worst SIGMA = {s['SIGMA'].bad_high:g} rad/s"),
            Line2D([], [], color="k", lw=0.8, label="worst SIGMA = 0 rad/s (stability)"),
            Line2D([], [], color="m", lw=0.8, label=f"worst OMEGA = {s['OMEGA'].bad_high:g} rad/s"),
            Line2D([], [], color="r", marker="+", ms=10, mew=2, ls="", label="min-max tuned"),
            Line2D([], [], color="k", marker="x", ms=8, ls="", label="best grid point")]


@register_figure("flutter_gain_plane")
def draw_gain_plane(run_dir: Path, out_dir: Path) -> list[Path]:
    """Gains for which every case is Gamma-stable in the (k_theta, k_thetadot) plane (paper Fig. 10b)."""
    run = _run(run_dir)
    coarse, fine, _ = _plane(run)
    held = ", ".join(f"{n} = {run.tunables[n]:.4g}" for n in GAINS if n not in PLANE)
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(1, 2, figsize=(SHOWN_WIDTH_IN, 5.2), layout="constrained")
        _draw_plane(axes[0], coarse, run, f"tunable bounds, {GRID_POINTS} x {GRID_POINTS} grid")
        _draw_plane(axes[1], fine, run, f"refined around the coarse best point,\n{GRID_POINTS} x {GRID_POINTS} grid")
        fig.legend(handles=_gain_plane_key(run), loc="outside lower center", ncol=2)
        fig.suptitle(f"worst case over {len(run.cases)} cases in the ({', '.join(PLANE)}) plane\nheld at the tuned design: {held}")
    return [_save(fig, Path(out_dir) / "flutter_gain_plane.png")]


# -- 4. alpha0 step at the flutter speed -----------------------------------------------------------
@register_figure("flutter_step")
def draw_step(run_dir: Path, out_dir: Path) -> list[Path]:
    """1 deg alpha0 step at t = 1 s at the open-loop flutter speed, open vs closed (paper Fig. 11)."""
    run = _run(run_dir)
    u_f = flutter_speed(lambda u: plant(u, actuator=run.actuator).A, 0.0, 1000.0).speed
    case = Case("flutter_speed", {"eas": u_f, "mass_factor": 1.0})
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.2), sharey=True)
    for ax, gains, title in ((axes[0], _ZERO, "open loop"), (axes[1], run.tunables, "closed loop (tuned)")):
        r = alpha0_step(gains, case, actuator=run.actuator, t_step=1.0, t_end=6.0, dt=0.005)
        ax.plot(r.t, 10 * r["h"], label="bending h [0.1 m]")
        ax.plot(r.t, np.rad2deg(r["theta"]), label="torsion theta [deg]")
        ax.plot(r.t, np.rad2deg(r["zeta"]), label="aileron zeta [deg]")
        ax.set(xlabel="t [s]", ylabel="response [0.1 m, deg]", title=f"{title}, U = U_F = {u_f:.1f} m/s, 1 deg alpha0 step")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    return [_save(fig, Path(out_dir) / "flutter_step.png")]


# -- 5. actuator study ----------------------------------------------------------------------------
def _dzmax(gains: dict[str, float], run: _Run, actuator: str) -> float:
    """Peak aileron rate [rad/s] after a 1 deg alpha0 step, worst over the run's cases."""
    return max(peak_abs(alpha0_step(gains, c, actuator=actuator), "zeta_dot") for c in run.cases)


def _actuator_study(run: _Run) -> list[dict]:
    """Per actuator: worst Gamma values with the tuned gains held, and after a min-max re-tune."""
    tuned = [run.tunables[g] for g in GAINS]
    rows = []
    for name, objectives_of in [*((a, GAMMA) for a in ACTUATORS), ("conventional_3hz", ("DAMP",))]:
        systems = _systems(run, name)
        held = gamma_values(closed_loop_poles(np.array(tuned), systems)[0])
        start = time.perf_counter()
        starts = [tuned] if held["DAMP"].min() > 0 else [tuned, [0.0] * len(GAINS)]  # zero too if unstable
        k = retune(systems, run.scalings, run.bounds, starts, RETUNE_EVALS, "pattern", objectives_of)
        seconds = time.perf_counter() - start
        g = gamma_values(closed_loop_poles(k, systems)[0])
        gains = dict(zip(GAINS, map(float, k)))
        label = name if objectives_of == GAMMA else f"{name}, DAMP only"
        rows.append({"actuator": label, "held_DAMP": float(held["DAMP"].min()), "held_SIGMA": float(held["SIGMA"].max()),
                     "DAMP": float(g["DAMP"].min()), "SIGMA": float(g["SIGMA"].max()), "OMEGA": float(g["OMEGA"].max()),
                     "gains": gains, "DZmax": _dzmax(gains, run, name), "seconds": seconds})
    return rows


@register_figure("flutter_actuators")
def draw_actuators(run_dir: Path, out_dir: Path) -> list[Path]:
    """Worst damping vs actuator with the gains held (paper Fig. 12) and re-tuned per actuator."""
    run = _run(run_dir)
    rows = _actuator_study(run)
    fig, axes = plt.subplots(1, 2, figsize=(15, 5.0), layout="constrained")
    names = [r["actuator"] for r in rows]
    pos = np.arange(len(rows))
    axes[0].bar(pos - 0.2, [r["held_DAMP"] for r in rows], 0.4, label=f"gains held (tuned for {run.actuator})")
    axes[0].bar(pos + 0.2, [r["DAMP"] for r in rows], 0.4, label="re-tuned per actuator (min-max)")
    axes[0].axhline(run.scalings["DAMP"].bad_low, color="k", ls="--", lw=0.8,
                    label=f"Gamma: damping = {run.scalings['DAMP'].bad_low:g}")
    axes[0].axhline(0, color="k", lw=0.6, label="damping 0 (stability)")
    axes[0].set_xticks(pos, names, rotation=20, fontsize=7)
    axes[0].set(ylabel="worst DAMP over all cases [-]", title=f"actuator study ({len(run.cases)} cases)")
    axes[0].legend(fontsize=8)
    u = np.linspace(200.0, 330.0, 27)
    for name in ACTUATORS:
        p = np.concatenate([np.linalg.eigvals(closed_loop(run.tunables, Case("u", {"eas": v, "mass_factor": 1.0}), name).A) for v in u])
        p = p[np.abs(p) < 30]
        axes[1].plot(p.real, p.imag, ".", ms=3, label=name)
    _gamma_boundary(axes[1], run)
    axes[1].set(xlim=(-15, 4), ylim=(0, 25), xlabel="Re s [rad/s]", ylabel="Im s [rad/s]",
                title="closed loop with the tuned gains held, 200..330 m/s, nominal mass")
    axes[1].set_aspect("equal")
    axes[1].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0))
    for ax in axes:
        ax.grid(alpha=0.3)
    header = ["actuator", "DAMP held", "SIGMA held [rad/s]", "DAMP re-tuned", "SIGMA re-tuned [rad/s]",
              "OMEGA re-tuned [rad/s]", *(f"{g}" for g in GAINS), "DZmax re-tuned [rad/s]", "re-tune [s]"]
    table = [[r["actuator"], f"{r['held_DAMP']:.3f}", f"{r['held_SIGMA']:.3f}", f"{r['DAMP']:.3f}",
              f"{r['SIGMA']:.3f}", f"{r['OMEGA']:.2f}", *(f"{r['gains'][g]:.4g}" for g in GAINS),
              f"{r['DZmax']:.3f}", f"{r['seconds']:.1f}"] for r in rows]
    md = _write_table(Path(out_dir) / "flutter_actuators.md", header, table)
    by_name = {r["actuator"]: r for r in rows}
    gamma, damp_only = by_name["conventional_3hz"], by_name["conventional_3hz, DAMP only"]
    with md.open("a") as f:
        f.write(f"\nConventional 3 Hz loop. Paper: with the gains held it leaves the range unstable. Here, "
                f"held: worst DAMP {gamma['held_DAMP']:.3f}, SIGMA {gamma['held_SIGMA']:.3f} rad/s "
                f"({'unstable' if gamma['held_SIGMA'] >= 0 else 'stable'}). Re-tuned on the Gamma objectives: "
                f"DAMP {gamma['DAMP']:.3f}, SIGMA {gamma['SIGMA']:.3f} rad/s, OMEGA {gamma['OMEGA']:.2f} rad/s "
                f"({'Gamma met' if _meets(gamma, run) else 'Gamma not met'}, "
                f"{'stable' if gamma['SIGMA'] < 0 else 'unstable'}). Re-tuned on DAMP alone: "
                f"DAMP {damp_only['DAMP']:.3f} with SIGMA {damp_only['SIGMA']:.3f} rad/s and a peak aileron rate "
                f"of {damp_only['DZmax']:.2f} rad/s.\n")
    return [_save(fig, Path(out_dir) / "flutter_actuators.png"), md]


def _meets(row: dict, run: _Run) -> bool:
    s = run.scalings
    return row["DAMP"] >= s["DAMP"].bad_low and row["SIGMA"] <= s["SIGMA"].bad_high and row["OMEGA"] <= s["OMEGA"].bad_high


# -- 6. comparison table ---------------------------------------------------------------------------
def _row(label: str, gains: dict[str, float] | None, run: _Run, seconds: float, status: str = "") -> list[str]:
    if gains is None:
        return [label, status, "-", "-", "-", f"{seconds:.2f}"]
    loops = [closed_loop(gains, c, run.actuator) for c in run.cases]
    damp = min(min_damping(s) for s in loops)
    sigma_aero = max(max_real_part(s, states=WING_STATES, participation=0.5) for s in loops)
    k = np.array([gains[g] for g in GAINS])
    return [label, f"{damp:.3f}", f"{sigma_aero:.3f}", f"{np.linalg.norm(k):.3f}",
            f"{_dzmax(gains, run, run.actuator):.3f}", f"{seconds:.2f}"]


@register_figure("flutter_comparison")
def draw_comparison(run_dir: Path, out_dir: Path) -> list[Path]:
    """Min-max vs LMI regional pole placement vs best grid point, same cases and region."""
    run = _run(run_dir)
    _, fine, grid_seconds = _plane(run)
    systems = _systems(run)
    sigma, zeta = run.scalings["SIGMA"].bad_high, run.scalings["DAMP"].bad_low
    rows = [_row("min-max (this run)", run.tunables, run, run.seconds)]
    for model, label in (("full", "LMI, 7-state plant, P = blkdiag(P_wing, P_act)"),
                         ("simplified", "LMI on the simplified plant (ideal actuator), verified on 7-state")):
        d = regional_pole_placement(systems, plant=model, sigma_max=sigma, zeta_min=zeta)
        gains = None if d.gains is None else dict(zip(GAINS, map(float, d.gains)))
        failed = d.status if d.status.startswith("solver error") else f"infeasible ({d.status})"
        rows.append(_row(label, gains, run, d.seconds, failed))
    rows.append(_row(f"best point of the two-level {GRID_POINTS}x{GRID_POINTS} grid in ({', '.join(PLANE)})",
                     fine["best"], run, grid_seconds))
    header = ["design", "worst DAMP (all 7 poles)", "max Re aeroelastic poles [rad/s]",
              "gain norm (2-norm of k) [SI]", "peak aileron rate DZmax [rad/s]",
              "time to compute [s] (min-max: recorded evaluation time)"]
    md = _write_table(Path(out_dir) / "flutter_comparison.md", header, rows)
    fig, ax = plt.subplots(figsize=(14, 1.2 + 0.5 * len(rows)))
    ax.axis("off")
    short = ["design", "worst DAMP\n(all 7 poles)", "max Re aeroelastic\npoles [rad/s]", "gain norm\n(2-norm of k) [SI]",
             "peak aileron rate\nDZmax [rad/s]", "time to\ncompute [s]"]
    tab = ax.table(cellText=rows, colLabels=short, loc="center", cellLoc="center",
                   colWidths=[0.36, 0.18, 0.12, 0.1, 0.12, 0.1])
    tab.auto_set_font_size(False)
    tab.set_fontsize(8)
    tab.scale(1.0, 2.2)
    ax.set_title(f"same {len(run.cases)} cases, Gamma: zeta >= {zeta}, Re <= {sigma} rad/s; aeroelastic poles: modes "
                 f"with >= 50 % wing-state participation; min-max time: recorded evaluation time", fontsize=8)
    fig.tight_layout()
    return [_save(fig, Path(out_dir) / "flutter_comparison.png"), md]


@register_view(closed_loop)
def closed_loop_view(result: object, *, ax: plt.Axes | None = None) -> plt.Figure:
    """View of the analysis :func:`setups.flutter.closed_loop`: its poles with the region Gamma of the
    repository's run file ``setups/flutter_damping.yaml`` (DAMP, SIGMA, OMEGA bad values)."""
    crit = RunConfig.model_validate(yaml.safe_load((Path(__file__).parent / "flutter_damping.yaml").read_text())) \
        .setups["flutter"].criteria
    region = (crit["DAMP"].bad_low, crit["SIGMA"].bad_high, crit["OMEGA"].bad_high)
    return poles_view(result, ax=ax, region=region)

