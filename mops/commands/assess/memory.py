"""The memory of the subset assessment's estimates (docs/assess.md, "Workers"): what an estimate holds, how
many run at once on local workers, and the refusal of an estimate that no worker's memory holds."""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any, TextIO

from mops.commands.assess.budget import SUBSET_P0
from mops.commands.assess.folder import AssessError, say
from mops.engine.parallel import Parallelism

__all__ = ["estimate_bytes", "available_bytes", "at_once", "jobs_for", "refuse_on_dask", "dask_worker_bytes",
           "refuse_beyond"]

Wave = Sequence[tuple[str, int, int]]
"""The estimates of a wave: (quantity, N, landings besides level 0)."""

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


def dask_worker_bytes(client: Any) -> float | None:
    """The smallest memory limit [bytes] of the workers of the Dask ``client`` (their nannies restart a worker
    near it; an estimate may go to any worker), None where no worker has one."""
    limits = [float(w["memory_limit"]) for w in client.scheduler_info().get("workers", {}).values()
              if w.get("memory_limit")]
    return min(limits) if limits else None


def refuse_beyond(wave: Wave, sizes: Sequence[float], available: float, where: str) -> None:
    """An :class:`AssessError` before anything is flown where an estimate of ``wave`` (quantity, N, budget)
    would hold more than ``available`` [bytes] (``sizes``: :func:`estimate_bytes`; ``where``: the memory it
    is, e.g. "available on this machine"): it would run out of memory hours in. Refused, not skipped, so that
    the answer does not depend on the machine; what is flown is recorded, and a run with more memory resumes."""
    over = [(name, n, size) for (name, n, _), size in zip(wave, sizes, strict=True) if size > available]
    if over:
        said = ", ".join(f"{name} at N = {n} about {size / 1e9:.1f} GB" for name, n, size in over)
        raise AssessError(f"the next estimates do not fit in the memory {where} ({available / 1e9:.1f} GB): {said}. "
                          "Free memory or give a smaller --max-landings; the landings flown so far are recorded "
                          "and a run with the same seed resumes from them")


def jobs_for(wave: Wave, dimension: int, parallel: Parallelism, stream: TextIO | None) -> int:
    """The workers the estimates of ``wave`` (landings of ``dimension`` normals) run on: 1 (in this process)
    for one estimate or one job; on loky at most as many as the memory available holds (:func:`at_once`, said
    on ``stream`` when fewer than asked). Refused (:func:`refuse_beyond`) where one does not fit in this
    machine's memory and runs here or on loky; on Dask the workers' limit decides (:func:`refuse_on_dask`)."""
    jobs = 1 if len(wave) <= 1 else parallel.jobs
    if parallel.backend == "dask" and jobs != 1:
        return jobs
    sizes = [estimate_bytes(n, dimension) for _, n, _ in wave]
    available = available_bytes()
    refuse_beyond(wave, sizes, available, "available on this machine")
    if jobs == 1:
        return 1
    from joblib import effective_n_jobs

    wanted = min(effective_n_jobs(jobs), len(wave))
    jobs = at_once(sizes, wanted, available)
    if jobs < wanted:
        say(stream, f"{jobs} estimate(s) at once, not {wanted}: the largest of this wave hold about "
                    f"{max(sizes) / 1e9:.1f} GB each, {available / 1e9:.1f} GB available")
    return jobs


def refuse_on_dask(wave: Wave, dimension: int, client: Any) -> None:
    """:func:`refuse_beyond` at the smallest memory limit of the Dask ``client``'s workers, if they have one."""
    limit = dask_worker_bytes(client)
    if limit is not None:
        refuse_beyond(wave, [estimate_bytes(n, dimension) for _, n, _ in wave], limit, "limit of a Dask worker")
