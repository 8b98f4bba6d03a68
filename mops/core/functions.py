"""Functions named in a run file as ``"package.module:name"``: the lookup, and import failures located."""

from __future__ import annotations

import importlib
import traceback
from collections.abc import Callable
from typing import Any

__all__ = ["resolve_function", "import_failure"]


def resolve_function(spec: str) -> Callable[..., Any]:
    """Import ``"package.module:name"`` and return the callable (ValueError with a clear message).

    Parameters
    ----------
    spec : str
        ``"package.module:name"``.

    Returns
    -------
    callable
        The function.
    """
    if ":" not in spec:
        raise ValueError(f"function {spec!r} must be written as 'module:name'")
    mod_name, _, attr = spec.partition(":")
    try:
        module = importlib.import_module(mod_name)
    except Exception as exc:  # noqa: BLE001 - a module that raises on import is named with file and line
        raise ValueError(f"{import_failure(mod_name, exc)} (function {spec!r})") from None
    fn = getattr(module, attr, None)
    if fn is None or not callable(fn):
        raise ValueError(f"module {mod_name!r} has no function {attr!r}")
    return fn


def import_failure(mod: str, exc: BaseException) -> str:
    """``cannot import module ...`` with the file and line where the import of ``mod`` failed with ``exc``."""
    if isinstance(exc, SyntaxError) and exc.filename:
        where = f"{exc.filename}:{exc.lineno}"
    else:
        frames = traceback.extract_tb(exc.__traceback__)
        inside = [f for f in frames if "importlib" not in f.filename and not f.filename.startswith("<frozen")]
        where = f"{inside[-1].filename}:{inside[-1].lineno}" if inside else ""
    return f"cannot import module {mod!r}: {type(exc).__name__}: {exc}" + (f" (at {where})" if where else "")
