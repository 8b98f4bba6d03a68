"""mops: multi-objective min-max tuning of control laws over model cases.

The public surface is :mod:`mops.api`: the analysis declaration, cases and scaling, running and reading
runs, the registry, the solver protocol, the errors. Its names are offered here too (``mops.analysis``,
``mops.run``, ``mops.solve_minmax``, ``mops.MinmaxResult``, ...), imported on first use, so that
``import mops`` and the import of any one module of the engine stay light.
"""

from __future__ import annotations

from importlib.util import find_spec
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from mops.api import *  # noqa: F403 - the names offered below, for static tools


def __getattr__(name: str) -> Any:
    """A name of :mod:`mops.api` (``__all__``: all of them), imported on first use (PEP 562)."""
    if (name.startswith("_") and name != "__all__") or find_spec(f"{__name__}.{name}") is not None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")  # a sub-module: the import system's
    from mops import api

    public = getattr(api, "__all__", ())   # () while mops.api is itself being imported
    if name == "__all__":
        return list(public)
    if name not in public:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(api, name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__getattr__("__all__")})
