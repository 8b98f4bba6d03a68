"""Exploring a run: select recorded evaluations by ranges, replay one, and draw its analysis results.

The axes of a run (thesis Sec. 6.4, parallel coordinates) are its tunables (physical values, in their
units) and the worst-case scaled value c^ of each ``setup.criterion`` (max over cases, dimensionless).
:func:`select` keeps the recorded evaluations inside ranges on these axes; :func:`replay` re-runs one
evaluation's analyses through :meth:`mops.record.reader.RunFolder.evaluate`; :func:`draw` and
:func:`side_by_side` draw analysis results with the views set-ups register
(:func:`mops.registry.register_view`): this module imports nothing from ``criteria``, ``models`` or
``setups``.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import fnmatch

import numpy as np

from mops import registry
from mops.record.reader import Criterion, RecordedEvaluation, Reevaluation, RunFolder, Step

__all__ = ["worst_case", "scaled_names", "axes", "axis_groups", "axis_table", "select", "replay", "view_for", "draw",
           "side_by_side"]


def worst_case(criteria: Iterable[Criterion], *, scaled_only: Sequence[str] | None = None) -> dict[str, float]:
    """Max over cases of the scaled value of each ``setup.criterion``.

    Parameters
    ----------
    criteria
        Criteria of one step result or one recorded evaluation.
    scaled_only
        Keep only criteria whose ``setup.criterion`` name is in it (e.g. those with good/bad values).

    Returns
    -------
    dict
        Worst-case scaled value (dimensionless) by ``setup.criterion``.
    """
    out: dict[str, float] = {}
    for c in criteria:
        if scaled_only is not None and c.key not in scaled_only:
            continue
        out[c.key] = max(out.get(c.key, -np.inf), c.scaled)
    return out


def scaled_names(steps: Sequence[Step]) -> list[str]:
    """``setup.criterion`` names whose scaled value means something: those with good/bad values and
    the objectives and inequalities (unscaled passive and equality numbers are left out).

    Parameters
    ----------
    steps
        Completed steps (their criteria decide).

    Returns
    -------
    list of str
        The names, in the order the steps list them.
    """
    return list(dict.fromkeys(c.key for s in steps for c in s.criteria
                              if c.scaling or c.role in ("objective", "inequality")))


def _folder(run: RunFolder | str | Path) -> RunFolder:
    return run if isinstance(run, RunFolder) else RunFolder(run)


def axes(run: RunFolder | str | Path) -> list[str]:
    """The axes of a run: its tunables (run-file order), then its scaled criteria.

    A half-finished run takes the criteria of its recorded evaluations where no step has completed.

    Parameters
    ----------
    run
        The run folder (or its path).

    Returns
    -------
    list of str
        Tunable names, then ``setup.criterion`` names.
    """
    folder = _folder(run)
    tunables = list(folder.config.tunables)
    names = scaled_names(folder.steps)
    layouts = {e.step_index: e for e in folder.evaluations}  # one criteria layout per step
    recorded = [c.key for e in layouts.values() for c in e.criteria
                if c.scaling or c.role in ("objective", "inequality")]
    return tunables + list(dict.fromkeys([*names, *recorded]))


def axis_groups(run: RunFolder | str | Path, groups: Mapping[str, Sequence[str]]) -> list[tuple[str, list[str]]]:
    """The scaled-criterion axes of a run grouped and ordered as thesis Fig. 6.12 (by set-up: SCA, TECS, ...).

    Parameters
    ----------
    run
        The run folder (or its path).
    groups
        Label -> shell patterns over ``setup.criterion`` (``"tecs.*"``, ``"flare.XTDnom"``), in display
        order; a criterion joins the first group with a matching pattern.

    Returns
    -------
    list of (label, names)
        The groups in the given order with their criteria (in the run's order), empty groups left out,
        and the criteria no pattern matches last under ``"other"``.
    """
    tunables = set(_folder(run).config.tunables)
    names = [n for n in axes(run) if n not in tunables]
    placed: dict[str, list[str]] = {label: [] for label in groups}
    placed["other"] = []
    for name in names:
        label = next((g for g, pats in groups.items() if any(fnmatch.fnmatchcase(name, p) for p in pats)), "other")
        placed[label].append(name)
    return [(label, members) for label, members in placed.items() if members]


def _row(names: Sequence[str], tunables: Mapping[str, float], criteria: Iterable[Criterion]) -> list[float]:
    worst = worst_case(criteria)
    return [float(tunables[n]) if n in tunables else worst.get(n, np.nan) for n in names]


def axis_table(run: RunFolder | str | Path, evaluations: Sequence[RecordedEvaluation] | None = None,
               names: Sequence[str] | None = None) -> np.ndarray:
    """The values of evaluations on the axes: one row per evaluation, one column per axis.

    Parameters
    ----------
    run
        The run folder (or its path).
    evaluations
        Recorded evaluations; default every one of the run.
    names
        The axes (see :func:`axes`); default all.

    Returns
    -------
    numpy.ndarray
        Tunables in their units, criteria as worst-case scaled values [-]; NaN where an evaluation's
        step has no such criterion.
    """
    folder = _folder(run)
    evaluations = folder.evaluations if evaluations is None else evaluations
    names = axes(folder) if names is None else names
    rows = [_row(names, e.tunables, e.criteria) for e in evaluations]
    return np.array(rows, dtype=float).reshape(len(evaluations), len(names))


def select(run: RunFolder | str | Path, ranges: Mapping[str, tuple[float, float]],
           step: int | str | None = None) -> list[RecordedEvaluation]:
    """The recorded evaluations inside every range (bounds included).

    Parameters
    ----------
    run
        The run folder (or its path); a half-finished run gives its evaluations so far.
    ranges
        ``{axis: (low, high)}``: a tunable name (physical value, its unit) or a ``setup.criterion``
        (worst-case scaled value, dimensionless). An evaluation whose step lacks a criterion is outside.
    step
        Keep only the evaluations of this step (index in the run file, or name); default all.

    Returns
    -------
    list of RecordedEvaluation
        In the order they were recorded.
    """
    folder = _folder(run)
    known = axes(folder)
    unknown = [n for n in ranges if n not in known]
    if unknown:
        raise KeyError(f"no axes {', '.join(unknown)} in run {folder.name!r} (axes: {', '.join(known)})")
    evaluations = [e for e in folder.evaluations
                   if step is None or step == (e.step_index if isinstance(step, int) else e.step)]
    names = list(ranges)
    table = axis_table(folder, evaluations, names)
    lo = np.array([ranges[n][0] for n in names], dtype=float)
    hi = np.array([ranges[n][1] for n in names], dtype=float)
    inside = np.all((table >= lo) & (table <= hi), axis=1)
    return [e for e, keep in zip(evaluations, inside, strict=True) if keep]


def replay(run: RunFolder | str | Path, evaluation: RecordedEvaluation,
           cases: Sequence[str] | None = None) -> Reevaluation:
    """Re-run the analyses of a recorded evaluation (its step and tunables) without optimising.

    Parameters
    ----------
    run
        The run folder (or its path); the run's modules are imported.
    evaluation
        A recorded evaluation of that run (from ``RunFolder.evaluations`` or :func:`select`).
    cases
        Case or family names in place of the step's active cases; default the step's.

    Returns
    -------
    Reevaluation
        The analysis results per (analysis, case) and the raw and scaled criteria; on the step's
        cases the criteria equal the recorded ones (the analyses are deterministic).
    """
    return _folder(run).evaluate(evaluation.tunables, step=evaluation.step_index, cases=cases)


def view_for(result: Any, analysis_function: str | None = None) -> Callable[..., Any]:
    """The registered view of a result: the one for its analysis function, else for its type (or a base).

    Parameters
    ----------
    result
        An analysis result.
    analysis_function
        The analysis's ``module:name`` as the run file writes it.

    Returns
    -------
    callable
        ``view(result, *, ax=None) -> Figure`` (``registry.UnknownPlugin`` if none is registered).
    """
    known = registry.names("views")
    candidates = ([analysis_function] if analysis_function else []) + \
        [f"{t.__module__}:{t.__qualname__}" for t in type(result).__mro__]
    for name in candidates:
        if name in known:
            return registry.get("views", name)
    raise registry.UnknownPlugin(f"no view registered for {' or '.join(candidates[:-1])} "
                                 f"(known: {', '.join(known) or 'none'}); import the set-up's views "
                                 f"(e.g. setups.views)")


def _function(folder: RunFolder, analysis: str) -> str:
    return folder.config.analyses[analysis].function


def draw(run: RunFolder | str | Path, replayed: Reevaluation, analysis: str, case: str, *, ax: Any = None) -> Any:
    """Draw one analysis result of a replay with its registered view.

    Parameters
    ----------
    run
        The run folder the replay came from (its run file names the analysis function).
    replayed
        A :func:`replay` (or ``RunFolder.evaluate``) outcome.
    analysis, case
        The analysis name of the run file and the case name.
    ax : matplotlib.axes.Axes, optional
        Where to draw; default a new figure.

    Returns
    -------
    matplotlib.figure.Figure
    """
    folder = _folder(run)
    result = replayed.results[(analysis, case)]
    return view_for(result, _function(folder, analysis))(result, ax=ax)


def side_by_side(run: RunFolder | str | Path, designs: Mapping[str, Reevaluation], analysis: str, case: str,
                 *, width: float = 5.0, height: float = 3.8) -> Any:
    """One column per design: the same analysis result drawn by its view, titled with the design's label.

    Parameters
    ----------
    run
        The run folder.
    designs
        Label (e.g. ``"evaluation 17"``, ``"step robust"``) to replay.
    analysis, case
        The analysis name and case name.
    width, height
        Size of one column, inches.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(width * len(designs), height), layout="constrained")
    for ax, (label, replayed) in zip(fig.subplots(1, len(designs), squeeze=False)[0], designs.items(), strict=True):
        draw(run, replayed, analysis, case, ax=ax)
        ax.set_title(f"{label}: minmax {replayed.minmax:.4g}\n{analysis} on {case}", fontsize=9)
    return fig
