"""The landings a subset simulation flies, kept on disk so that an estimate resumes, and the limit state they
give."""

from __future__ import annotations

import os
from collections.abc import Iterator, Mapping, MutableMapping
from pathlib import Path
from typing import Any

import numpy as np

from mops.runfile import AssessQuantityConfig

__all__ = ["LandingRecord", "limit_state_of", "level_value", "failure_counts", "LANDED", "DIVERGED", "UNFINISHED"]

LANDED, DIVERGED, UNFINISHED = 0, 1, 2
"""Kinds of landing in the ``failed`` array of a standard-normal path (docs/assess.md): landed; failed beyond
every limit (diverged, did not trim: a boolean True is this kind); still in the air at the end of the duration,
its scalars what is known (a value, +-inf where the failure puts it beyond every value, e.g. x_td = +inf: a
landing in the air at the end is long, not short), NaN where unknown."""


def limit_state_of(q: AssessQuantityConfig, values: Mapping[str, np.ndarray], failed: np.ndarray,
            failed_beyond: bool = True) -> np.ndarray:
    """The limit state of quantity ``q`` [its unit]: limit - x (upper side) or x - limit (lower). A landing of
    kind :data:`DIVERGED` (or a non-finite x of a landed one) NaN (the estimator counts it as beyond the
    limit: conservative); one :data:`UNFINISHED` the margin of its known x (+-inf included), +inf where x is
    NaN (not a failure of this quantity: :func:`failure_counts` counts it). Not ``failed_beyond``: every
    failed landing +inf (within the limit)."""
    x = np.asarray(values[q.sample], dtype=float)
    kind = np.asarray(failed).astype(int)
    with np.errstate(invalid="ignore"):
        m = q.limit - x if q.side == "upper" else x - q.limit
    if not failed_beyond:
        return np.where((kind != LANDED) | ~np.isfinite(x), np.inf, m)
    unfinished = kind == UNFINISHED
    return np.where(unfinished, np.where(np.isnan(x), np.inf, m),
                    np.where((kind != LANDED) | ~np.isfinite(x), np.nan, m))


def level_value(q: AssessQuantityConfig, b: float) -> float:
    """The value of quantity ``q`` [its unit] at a subset level of threshold ``b`` on its limit state (limit - x
    for an upper limit, x - limit for a lower one: :func:`limit_state_of`)."""
    return q.limit - b if q.side == "upper" else q.limit + b


def failure_counts(q: AssessQuantityConfig, values: Mapping[str, np.ndarray], failed: np.ndarray) -> dict[str, int]:
    """Failed landings of a batch by kind for quantity ``q``: ``diverged``, ``unfinished`` (in the air at the
    end), of these ``unfinished_beyond`` (x beyond the limit, e.g. +inf past an upper one) and
    ``unfinished_unknown`` (x unknown: counted within the limit)."""
    kind = np.asarray(failed).astype(int)
    x = np.asarray(values[q.sample], dtype=float)
    unfinished = kind == UNFINISHED
    with np.errstate(invalid="ignore"):
        beyond = (x > q.limit) if q.side == "upper" else (x < q.limit)
    return {"diverged": int(np.sum(kind == DIVERGED)), "unfinished": int(np.sum(unfinished)),
            "unfinished_beyond": int(np.sum(unfinished & beyond)),
            "unfinished_unknown": int(np.sum(unfinished & np.isnan(x)))}



class LandingRecord(MutableMapping[str, np.ndarray]):
    """The estimator's record (batch key "level:step" -> limit-state values) kept as each batch's landing
    scalars and failed kinds (``.npz`` per batch, written whole or not at all) in ``folder``; level 0's
    batches in ``shared``, read by every quantity run with the same seed and N (the crude Monte Carlo
    level is the same landings for all). A batch is written from ``pending["batch"]``, the scalars the
    limit state last flew."""

    def __init__(self, folder: Path, shared: Path, q: AssessQuantityConfig, pending: dict[str, Any],
                 failed_beyond: bool = True):
        self.folder, self.shared, self.q, self.pending = folder, shared, q, pending
        self.failed_beyond = failed_beyond
        for f in (folder, shared):
            f.mkdir(parents=True, exist_ok=True)

    def path(self, key: str) -> Path:
        """The file of batch ``key``."""
        return (self.shared if key.startswith("0:") else self.folder) / f"{key.replace(':', '_')}.npz"

    def batch(self, key: str) -> tuple[dict[str, np.ndarray], np.ndarray]:
        """The landing scalars by name and failed kinds (:data:`LANDED` ...; booleans in older records) of
        batch ``key``."""
        path = self.path(key)
        if not path.exists():
            raise KeyError(key)
        with np.load(path) as z:
            return {k: z[k] for k in z.files if k != "__failed__"}, z["__failed__"]

    def __contains__(self, key: object) -> bool:
        return isinstance(key, str) and self.path(key).exists()

    def __getitem__(self, key: str) -> np.ndarray:
        values, failed = self.batch(key)
        return np.where(np.isnan(m := limit_state_of(self.q, values, failed, self.failed_beyond)), -np.inf, m)

    def __setitem__(self, key: str, value: np.ndarray) -> None:
        values, failed = self.pending.pop("batch")
        path = self.path(key)
        tmp = path.with_name(f".{path.stem}.tmp.npz")
        np.savez(tmp, __failed__=failed, **values)
        os.replace(tmp, path)

    def __delitem__(self, key: str) -> None:
        self.path(key).unlink()

    def __iter__(self) -> Iterator[str]:
        files = [*sorted(self.shared.glob("0_*.npz")), *sorted(self.folder.glob("*.npz"))]
        return (p.stem.replace("_", ":") for p in files if not p.name.startswith("."))

    def __len__(self) -> int:
        return sum(1 for _ in self)
