"""Where parallel work runs: joblib's loky processes on this machine, or a Dask cluster through joblib's dask
backend (``--jobs``, ``--backend``, ``--scheduler`` of ``mops run``, ``mops worst`` and ``mops assess``)."""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

from mops.errors import MopsError

__all__ = ["Parallelism", "dask_client"]


def dask_client(scheduler: str | None, timeout: float | None = None) -> Any:
    """A Dask client of the cluster at ``scheduler`` (waiting at most ``timeout`` [s] for it to answer; None:
    Dask's default), or of a local cluster of processes if None. Without the dask extra a :class:`MopsError`."""
    try:
        from distributed import Client
    except ImportError:
        raise MopsError("the dask backend needs the dask extra: pip install -e '.[dask]'") from None
    if not scheduler:
        return Client(processes=True, dashboard_address=None)
    return Client(scheduler) if timeout is None else Client(scheduler, timeout=timeout)


@dataclass(frozen=True)
class Parallelism:
    """``jobs`` workers (-1: all cores) of ``backend`` (``"loky"`` or ``"dask"``, the cluster at
    ``scheduler`` or a local one)."""

    jobs: int = 1
    backend: str = "loky"
    scheduler: str | None = None

    def __post_init__(self) -> None:
        if self.backend not in ("loky", "dask"):
            raise ValueError(f"backend 'loky' or 'dask', not {self.backend!r}")
        if self.scheduler is not None and self.backend != "dask":
            raise MopsError(f"--scheduler {self.scheduler} needs --backend dask (the backend is {self.backend})")

    @property
    def joblib_backend(self) -> str | None:
        """The ``backend`` argument of ``joblib.Parallel`` (None under the dask context)."""
        return None if self.backend == "dask" else self.backend

    @contextlib.contextmanager
    def context(self) -> Iterator[Any]:
        """Where ``joblib.Parallel(backend=self.joblib_backend)`` runs: a Dask client held for the block (and
        given to it; None on loky)."""
        if self.backend != "dask":
            yield None
            return
        from joblib import parallel_config

        client = dask_client(self.scheduler)
        try:
            with parallel_config(backend="dask"):
                yield client
        finally:
            client.close()
