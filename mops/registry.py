"""Plug-in registry: how `models` and `setups` contribute to the engine without `mops` importing them.

Six kinds of plug-in. Models, benchmarks, solvers and robust analyses are found in two ways:

* entry points declared in a distribution's ``pyproject.toml`` (groups ``mops.models``,
  ``mops.benchmarks``, ``mops.solvers``, ``mops.robust``); they are loaded lazily, on first use of
  their name;
* registration on import: a module named in a run file's ``modules:`` (or imported by the user)
  calls :func:`register_model`, :func:`register_benchmark` or :func:`register_solver` (or uses them as
  decorators).

Report figures and views are registered in one way only, by the decorators :func:`register_figure` and
:func:`register_view` on their definitions, when their module is imported. A package announces the
modules that register them in entry-point group ``mops.modules``: :func:`import_declared_modules` imports
them, ``mops plugins`` lists what they register, and :func:`get` looks there for a name it does not know
yet. Registering again a function of the same module and qualified name (its module imported anew)
replaces it; another object under a taken name is an error.

Protocols (plain callables, no base classes):

``model``
    an object (module or instance) with ``add_arguments(parser: argparse.ArgumentParser) -> None``,
    ``trim(args: argparse.Namespace) -> dict`` and ``linearize(args: argparse.Namespace) -> dict``;
    used by ``mops trim MODEL`` and ``mops linearize MODEL``. Returned dicts must be JSON-able.
``benchmark``
    ``main(argv: list[str]) -> dict``: runs the benchmark (progress and tables on stderr) and returns
    its figures; ``mops bench NAME [--json] [ARGS...]`` prints them (one JSON line with ``--json``).
``figure``
    ``draw(run_dir: pathlib.Path, out_dir: pathlib.Path) -> list[pathlib.Path]``: reads a run folder
    (``result.json``, ``history.sqlite``, ``run.yaml``) and writes report files into ``out_dir``;
    a run file lists the figures its report draws under ``report: {figures: [NAME, ...]}``.
``view``
    ``view(result, *, ax=None) -> matplotlib.figure.Figure``: draws one analysis result (into ``ax``
    where given); registered with :func:`register_view` for an analysis function or a result type,
    under the name ``module:qualname`` of that function or type (the run file's ``function:`` form).
``solver``
    a min-max back-end object (protocol in :mod:`mops.solvers.base`: ``name``, ``options``,
    ``capabilities``, ``solve``), selected by ``solve_minmax(method=NAME)`` and a run file's
    ``solver: {method: NAME}``; the built-in ``sqp`` and ``pattern`` register on import of
    :mod:`mops.solvers`.

Plug-ins also declare the exception types that mean bad input to them (a model's unknown parameter, a
trim that cannot balance) with :func:`register_error` (or entry points in group ``mops.errors``):
the command line reports those in one line with exit code 2, as it does the engine's own
:class:`mops.errors.MopsError`.
"""

from __future__ import annotations

import functools
import sys
from collections.abc import Callable
from importlib import metadata
from typing import Any, TypeVar

from mops.errors import MopsError, NameNotFound

__all__ = [
    "KINDS",
    "register_model",
    "register_benchmark",
    "register_figure",
    "register_view",
    "register_solver",
    "get",
    "names",
    "UnknownPlugin",
    "register_error",
    "error_types",
    "import_declared_modules",
    "sources",
]

KINDS = ("models", "benchmarks", "figures", "views", "solvers", "robust")  # robust: see mops.commands.robust
_DECORATED = ("figures", "views")  # kinds registered by decorator on import only (no entry-point group of their own)
_registered: dict[str, dict[str, Any]] = {kind: {} for kind in KINDS}
F = TypeVar("F")


class UnknownPlugin(NameNotFound):
    """Raised when a plug-in name is neither registered nor declared as an entry point."""


def _qualified(obj: Any) -> tuple[str | None, str | None]:
    return getattr(obj, "__module__", None), getattr(obj, "__qualname__", None)


def _register(kind: str, name: str, obj: Any) -> None:
    known = _registered[kind].get(name)
    if known is not None and known is not obj and (None in _qualified(obj) or _qualified(known) != _qualified(obj)):
        raise ValueError(f"{kind[:-1]} {name!r} is registered twice")
    _registered[kind][name] = obj


def _decorator_or_call(kind: str, name: str, obj: F | None) -> F | Callable[[F], F]:
    if obj is not None:
        _register(kind, name, obj)
        return obj

    def deco(o: F) -> F:
        _register(kind, name, o)
        return o

    return deco


def register_model(name: str, obj: Any = None) -> Any:
    """Register a model plug-in (see module docstring); usable as a decorator.

    Parameters
    ----------
    name : str
        The model's name (``mops trim NAME``).
    obj : object, optional
        The plug-in; omitted: return a decorator.

    Returns
    -------
    object
        ``obj`` (or the decorator).
    """
    return _decorator_or_call("models", name, obj)


def register_benchmark(name: str, obj: Callable[[list[str]], dict] | None = None) -> Any:
    """Register a benchmark ``main(argv) -> dict``; usable as a decorator.

    Parameters
    ----------
    name : str
        The benchmark's name (``mops bench NAME``).
    obj : callable, optional
        ``main(argv) -> dict``; omitted: return a decorator.

    Returns
    -------
    object
        ``obj`` (or the decorator).
    """
    return _decorator_or_call("benchmarks", name, obj)


def register_figure(name: str) -> Callable[[F], F]:
    """Decorator: register the report figure it decorates, ``draw(run_dir, out_dir) -> list[Path]``.

    Parameters
    ----------
    name : str
        The figure's name (``report: {figures: [NAME]}``).

    Returns
    -------
    callable
        The decorator; it returns the function unchanged.
    """
    def deco(draw: F) -> F:
        _register("figures", name, draw)
        return draw

    return deco


def register_view(target: type | Callable[..., Any]) -> Callable[[F], F]:
    """Decorator: register the view it decorates, ``view(result, *, ax=None) -> Figure``, of an analysis's results.

    Parameters
    ----------
    target : type or callable
        The result type (subclasses included) or the analysis function whose results the view draws;
        registered under the name ``module:qualname``.

    Returns
    -------
    callable
        The decorator; it returns the view unchanged.
    """
    def deco(view: F) -> F:
        _register("views", f"{target.__module__}:{target.__qualname__}", view)
        return view

    return deco


_errors: list[type[BaseException]] = []


def register_error(exc_type: type[Exception]) -> type[Exception]:
    """Declare ``exc_type`` a plug-in's bad-input error (reported by the CLI in one line); usable as
    a class decorator."""
    if not (isinstance(exc_type, type) and issubclass(exc_type, Exception)):
        raise TypeError(f"register_error takes an exception class, got {exc_type!r}")
    if exc_type not in _errors:
        _errors.append(exc_type)
    return exc_type


def error_types() -> tuple[type[BaseException], ...]:
    """The engine's :class:`MopsError` and every error type plug-ins declared (registered or as
    entry points of group ``mops.errors``; an entry point that does not load is left out)."""
    found: list[type[BaseException]] = [MopsError, *_errors]
    for ep in _declared("mops.errors"):
        try:
            obj = ep.load()
        except Exception:  # noqa: BLE001 - a broken plug-in must not hide the error being reported
            continue
        if isinstance(obj, type) and issubclass(obj, Exception):
            found.append(obj)
    return tuple(dict.fromkeys(found))


def register_solver(name: str, obj: Any = None) -> Any:
    """Register a min-max solver back-end (see :mod:`mops.solvers.base`); usable as a decorator."""
    return _decorator_or_call("solvers", name, obj)


def _declared(group: str) -> tuple[metadata.EntryPoint, ...]:
    """The entry points of ``group`` of the distributions on the current ``sys.path``."""
    return _declared_on(group, tuple(sys.path))


@functools.lru_cache(maxsize=64)
def _declared_on(group: str, path: tuple[str, ...]) -> tuple[metadata.EntryPoint, ...]:
    """:func:`_declared` once per ``sys.path``: reading every installed distribution's metadata took 10 ms a
    call, 60 % of a toy run's time, which asks for the entry points some 20 times."""
    return tuple(metadata.entry_points(group=group))


def _entry_points(kind: str) -> dict[str, metadata.EntryPoint]:
    if kind in _DECORATED:
        return {}
    return {ep.name: ep for ep in _declared(f"mops.{kind}")}


def names(kind: str) -> list[str]:
    """All known plug-in names of a kind (registered and declared), sorted.

    Parameters
    ----------
    kind : {"models", "benchmarks", "figures", "views", "solvers", "robust"}
        The plug-in kind.

    Returns
    -------
    list of str
        The names, sorted.
    """
    if kind not in KINDS:
        raise ValueError(f"unknown plug-in kind {kind!r}; expected one of {KINDS}")
    return sorted(set(_registered[kind]) | set(_entry_points(kind)))


def get(kind: str, name: str) -> Any:
    """The plug-in ``name`` of ``kind``, loading its entry point on first use.

    Parameters
    ----------
    kind : {"models", "benchmarks", "figures", "views", "solvers", "robust"}
        The plug-in kind.
    name : str
        The plug-in's name.

    Returns
    -------
    object
        The plug-in (``UnknownPlugin`` if neither registered nor declared).
    """
    if kind not in KINDS:
        raise ValueError(f"unknown plug-in kind {kind!r}; expected one of {KINDS}")
    eps = _entry_points(kind)
    if name not in _registered[kind] and name not in eps:
        import_declared_modules()
    if name in _registered[kind]:
        return _registered[kind][name]
    if name not in eps:
        known = ", ".join(names(kind)) or "none"
        raise UnknownPlugin(f"no {kind[:-1]} named {name!r} (known: {known})")
    obj = eps[name].load()
    _registered[kind][name] = obj
    return obj


def import_declared_modules() -> dict[str, str]:
    """Import the modules declared in entry-point group ``mops.modules`` (they register plug-ins on import).

    Returns
    -------
    dict of str to str
        Module -> error text, for each declared module that did not import (the others registered).
    """
    failed: dict[str, str] = {}
    for ep in _declared("mops.modules"):
        try:
            ep.load()
        except Exception as exc:  # noqa: BLE001 - one broken module must not hide the others
            failed[ep.value] = f"{type(exc).__name__}: {exc}"
    return failed


def sources(kind: str) -> dict[str, str]:
    """Where each known plug-in of a kind comes from: its entry point (``module:attribute``) or, registered
    on import, the module of the registered object.

    Parameters
    ----------
    kind : {"models", "benchmarks", "figures", "views", "solvers", "robust"}
        The plug-in kind.

    Returns
    -------
    dict of str to str
        Name -> source, sorted by name.
    """
    eps = _entry_points(kind)
    return {n: eps[n].value if n in eps else getattr(_registered[kind][n], "__module__", None)
            or type(_registered[kind][n]).__module__ for n in names(kind)}
