"""The memory of the subset assessment's estimates (docs/assess.md, "Workers"): what an estimate holds, and how
many run at once on local workers."""

from __future__ import annotations

import os

from mops.commands.assess.budget import SUBSET_P0

__all__ = ["estimate_bytes", "available_bytes", "at_once"]

ESTIMATE_VECTORS_PER_CHAIN = 3.0
"""Vectors of normals an estimate holds per chain at its peak: the chains' states, their candidates and the
level's lowest (:func:`criteria.rare.subset_simulation`); measured on 120 s landings (d = 66 021, 0.53 MB a
vector) at N = 44 450: the process at 10.5 GB at its peak, 2.7 GB of it before its estimate (3 x 2.35 GB
and 0.8 GB of the landings in flight)."""
ESTIMATE_PROCESS_BYTES = 1e9  # a worker's memory besides the chains' vectors (run, simulator, landings in flight)


def estimate_bytes(n: int, dimension: int, p0: float = SUBSET_P0) -> float:
    """Memory [bytes] a worker holds for an estimate at N = ``n`` of landings of ``dimension`` normals:
    :data:`ESTIMATE_VECTORS_PER_CHAIN` vectors per chain and :data:`ESTIMATE_PROCESS_BYTES` for the process."""
    return ESTIMATE_VECTORS_PER_CHAIN * p0 * n * dimension * 8 + ESTIMATE_PROCESS_BYTES


def available_bytes() -> float:
    """The memory [bytes] available to new processes now (Linux's MemAvailable; elsewhere the free pages)."""
    try:
        with open("/proc/meminfo") as f:
            return next(float(line.split()[1]) * 1024 for line in f if line.startswith("MemAvailable:"))
    except (OSError, StopIteration):
        return float(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))


def at_once(sizes: list[float], jobs: int, available: float) -> int:
    """How many estimates of the memory ``sizes`` [bytes] run at once on ``jobs`` local workers: at most
    ``jobs``, and fewer where the largest of them would together pass ``available`` [bytes]; at least one."""
    largest = sorted(sizes, reverse=True)
    k = min(jobs, len(sizes))
    while k > 1 and sum(largest[:k]) > available:
        k -= 1
    return k
