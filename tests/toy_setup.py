"""A toy set-up for engine tests: analyses on a point (a, b, c) and simple criteria.

Imported by run files in the tests as ``modules: [toy_setup]`` (``tests/`` is on ``sys.path``).
"""

from __future__ import annotations

import os
import time
from collections import Counter

import numpy as np

from mops.api import analysis, per_pair, register_figure

CALLS: Counter[str] = Counter()


def point(tunables, case, *, fail_above=None, nan_above=None, sleep_s=0.0):
    """The point itself, scaled by the case parameter ``k``; raises where a > ``fail_above``."""
    CALLS["point"] += 1
    if sleep_s:
        time.sleep(sleep_s)
    a = tunables["a"]
    if fail_above is not None and a > fail_above:
        raise RuntimeError(f"toy analysis fails at a = {a}")
    k = case.params.get("k", 1.0)
    out = {"a": a, "b": tunables["b"], "c": tunables.get("c", 0.0), "k": k, "pid": os.getpid()}
    if nan_above is not None and a > nan_above:
        out["a"] = float("nan")
    return out


BATCH_SIZES: list[int] = []  # pairs per call of the batched toy analysis


@analysis(batched=True)
def points(points, cases, *, fail_k=None, raise_all=False, payload=0):
    """The batched form of :func:`point`: a failing pair is returned as its exception (case k = fail_k),
    ``raise_all`` raises for the whole call; ``payload`` adds a float64 array of that many entries."""
    BATCH_SIZES.append(len(points))
    if raise_all:
        raise RuntimeError("toy batch fails as a whole")
    out = []
    for p, c in zip(points, cases, strict=True):
        res = RuntimeError(f"pair fails at k = {fail_k}") if c.params.get("k") == fail_k else point(p, c)
        if payload and isinstance(res, dict):
            res["payload"] = np.zeros(payload)
        out.append(res)
    return out


point_pairs = per_pair(point)  # the one-pair analysis in the batched form


def other(tunables, case):
    """A second analysis, to count calls separately."""
    CALLS["other"] += 1
    return {"s": tunables["a"] + tunables["b"]}


def sq_dist(res, *, a0=0.0, b0=0.0, c0=0.0):
    """k ((a - a0)^2 + (b - b0)^2 + (c - c0)^2)."""
    return res["k"] * ((res["a"] - a0) ** 2 + (res["b"] - b0) ** 2 + (res["c"] - c0) ** 2)


def coord(res, *, name):
    """One coordinate of the result."""
    return res[name]


def fails_below(res, *, name, limit):
    """The coordinate ``name``; raises where it is below ``limit`` (a criterion failing near the optimum)."""
    if res[name] < limit:
        raise ValueError(f"{name} = {res[name]} below {limit}")
    return res[name]


def samples(tunables, case, *, n=8, fail_all_above=None):
    """A Monte Carlo sample set of ``n`` values around a; every sample fails where a > ``fail_all_above``."""
    import numpy as np

    from criteria.types import SampleSet

    a = tunables["a"]
    failed = np.full(n, fail_all_above is not None and a > fail_all_above)
    return SampleSet({"x": a + 0.1 * np.arange(n)}, failed=failed)


def unit_db(res):
    """A criterion declaring its unit."""
    return 1.0


unit_db.unit = "dB"


@register_figure("toy_tunables")
def _draw_tunables(run_dir, out_dir):
    """A report figure plug-in: writes the final tunables as text (to test the figure registry)."""
    import json

    result = json.loads((run_dir / "result.json").read_text())
    path = out_dir / "toy_tunables.txt"
    path.write_text(json.dumps(result["steps"][-1]["tunables"]))
    return [path]

