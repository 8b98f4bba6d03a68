"""Batched analyses: the form ``f(points, cases, **args) -> list[result]`` and the thread budget.

A batched analysis is called once per evaluation batch with aligned lists: ``points[k]`` (tunable
name -> physical value) and ``cases[k]`` (a :class:`~mops.core.cases.Case`) form pair k, and the returned
list holds one result per pair; an exception object in that list fails its pair only, an exception
raised fails every pair of the call. The function declares the form with
``@analysis(batched=True, ...)`` (:mod:`mops.core.analysis`); :func:`per_pair` turns a one-pair analysis
``f(tunables, case, **args)`` into it.

:func:`analysis_threads` tells an analysis how many threads it may use: all cores in-process, one in
a parallel worker (the engine's processes are then the parallel level: no oversubscription).
"""

from __future__ import annotations

import inspect
import os
from collections.abc import Callable, Mapping, Sequence
from functools import wraps
from typing import Any

from mops.core.analysis import analysis, declaration_of
from mops.core.cases import Case

__all__ = ["per_pair", "analysis_threads", "worker_threads"]

_worker_threads: int | None = None  # set in a parallel worker: the threads an analysis may use there


def per_pair(fn: Callable[..., Any]) -> Callable[..., list[Any]]:
    """The batched form of a one-pair analysis ``fn(tunables, case, **args)``: called pair by pair, an
    exception of one pair returned in its place. Keeps ``fn``'s declaration (cost class, tunables) and its
    ``case_parameters``."""

    @wraps(fn)
    def each(points: Sequence[Mapping[str, float]], cases: Sequence[Case], **args: Any) -> list[Any]:
        out: list[Any] = []
        for p, c in zip(points, cases, strict=True):
            try:
                out.append(fn(dict(p), c, **args))
            except Exception as exc:  # noqa: BLE001 - returned: fails this pair only
                out.append(exc)
        return out

    # the batched signature, with fn's own further arguments (so that a run file's args are checked)
    rest = list(inspect.signature(fn).parameters.values())[2:]
    pair = [inspect.Parameter(n, inspect.Parameter.POSITIONAL_OR_KEYWORD) for n in ("points", "cases")]
    each.__signature__ = inspect.signature(fn).replace(parameters=pair + rest,  # type: ignore[attr-defined]
                                                       return_annotation=list)
    d = declaration_of(fn)
    return analysis(batched=True, cost=d.cost, tunables=d.tunables)(each)


def analysis_threads() -> int:
    """Threads an analysis may use in this process: 1 in a parallel worker, else the usable cores."""
    if _worker_threads is not None:
        return _worker_threads
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


def worker_threads(n: int | None) -> None:
    """Set the thread budget of this process (the engine calls it in its workers with 1; None resets)."""
    global _worker_threads
    _worker_threads = n
