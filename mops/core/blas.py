"""One BLAS thread while the engine evaluates: the same last bits on any host (docs/testing.md).

A multithreaded OpenBLAS splits its work by its thread count, so the last bits of a result depend on the
cores of the host and on ``OPENBLAS_NUM_THREADS`` (``setups/example.yaml``'s optimum moved by 3e-9 between
one and two threads: analyses and SLSQP alike); the engine's parallel level is its own (jobs, workers,
batches). threadpoolctl finds the loaded BLAS libraries; finding them took 2.5 ms a call (a scan of every
loaded library), a fifth of a toy run that enters the limit once per batch, so the libraries found are kept
until the process loads or unloads a shared object (counted by glibc's ``dl_iterate_phdr``, 0.03 ms;
elsewhere they are found anew at every call).
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import functools
from typing import Any

from threadpoolctl import ThreadpoolController

__all__ = ["single_threaded_blas"]

_Visit = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p)


@functools.cache
def _iterate_loaded() -> Any:
    """glibc's ``dl_iterate_phdr``, None where the C library has none."""
    try:
        return ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6").dl_iterate_phdr
    except (OSError, AttributeError):
        return None


def _loaded_objects() -> int | None:
    """How many shared objects this process has loaded now; None where that cannot be counted."""
    iterate = _iterate_loaded()
    if iterate is None:
        return None
    count = 0

    def visit(info: Any, size: int, data: Any) -> int:
        nonlocal count
        count += 1
        return 0

    iterate(_Visit(visit), None)
    return count


_found: tuple[int | None, ThreadpoolController | None] = (None, None)


def _controller() -> ThreadpoolController:
    """threadpoolctl's view of the loaded libraries, found again only when the loaded objects changed."""
    global _found
    loaded = _loaded_objects()
    if loaded is None or _found[1] is None or loaded != _found[0]:
        _found = (loaded, ThreadpoolController())
    return _found[1]


def single_threaded_blas() -> contextlib.AbstractContextManager[Any]:
    """One thread for every BLAS library loaded in this process, while the context lasts (the module doc).

    A library is limited when the context starts: the evaluator enters it per batch (libraries an analysis
    loads late included), ``mops.commands.runner.run`` for the whole run.
    """
    return _controller().limit(limits=1, user_api="blas")
