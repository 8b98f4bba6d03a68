"""Seeded mutation-testing sample over the modules of docs/testing.md, and its score per module.

Periodic job, not part of CI (needs the ``mutation`` extra). From the repository root, with no
PYTHONPATH set (mutmut runs the tests against its mutated copy in ``mutants/``)::

    nice -n 19 python tests/mutation_sample.py run      # generate, sample, run (tens of minutes)
    python tests/mutation_sample.py score               # the table of docs/testing.md

The sample: for each module group, ``PER_GROUP`` mutants drawn with ``numpy.random.default_rng(SEED)``
from the group's mutants (all of them when it has fewer). Equivalent mutants (no behaviour changes)
are listed in ``EQUIVALENT`` with the reason and left out of the score.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

SEED = 17
PER_GROUP = 70
MUTANTS = Path("mutants")
GROUPS = {  # group -> (meta files under mutants/, optional function-name filter)
    "criteria/": (["criteria/*.py"], None),
    "models/environment/": (["models/environment/*.py"], None),
    "models/rcam/aerodynamics.py": (["models/rcam/aerodynamics.py"], None),
    "models/landing.py (touchdown)": (["models/landing.py"], ("ǁ_touchdown__", "ǁresult__")),
    "mops/recorder.py": (["mops/recorder.py"], None),
    "mops/scaling.py": (["mops/scaling.py"], None),
}
DETECTED = {1, 3, 36, 37, -24, 24, 152, 255, -11, -9}  # killed, timeout, type check, crash (mutmut codes)
EQUIVALENT: dict[str, str] = {
    # name -> why the mutant cannot change behaviour (filled from the survivors' review)
}


def group_mutants() -> dict[str, dict[str, int | None]]:
    """Exit code by mutant name, per group (None: not run)."""
    out = {}
    for group, (patterns, functions) in GROUPS.items():
        codes: dict[str, int | None] = {}
        for pattern in patterns:
            for meta in sorted(MUTANTS.glob(pattern + ".meta")):
                codes.update(json.loads(meta.read_text())["exit_code_by_key"])
        if functions:
            codes = {k: v for k, v in codes.items() if any(f in k for f in functions)}
        out[group] = codes
    return out


def sample() -> dict[str, list[str]]:
    """The seeded sample of mutant names per group."""
    rng = np.random.default_rng(SEED)
    picked = {}
    for group, codes in group_mutants().items():
        names = sorted(codes)
        k = min(PER_GROUP, len(names))
        picked[group] = sorted(rng.choice(names, size=k, replace=False).tolist()) if k else []
    return picked


def run() -> None:
    """Generate the mutants (a first ``mutmut run`` of one mutant does it), then run the sample."""
    if not MUTANTS.exists():
        subprocess.run(["mutmut", "run", "--max-children", "2", "mops.scaling.x_smooth_side__mutmut_1"], check=False)
    names = [n for group in sample().values() for n in group]
    subprocess.run(["mutmut", "run", "--max-children", "2", *names], check=False)


def score() -> None:
    """Print the score table (markdown) of the sample and the surviving mutants."""
    codes = group_mutants()
    print("| module | sampled | killed | survived | equivalent | score (non-equivalent) |")
    print("|---|---|---|---|---|---|")
    survivors = []
    for group, names in sample().items():
        res = {n: codes[group][n] for n in names}
        equivalent = [n for n in names if n in EQUIVALENT]
        live = {n: c for n, c in res.items() if n not in EQUIVALENT}
        killed = sum(c in DETECTED for c in live.values())
        not_run = [n for n, c in live.items() if c is None]
        survivors += [n for n, c in live.items() if c not in DETECTED and c is not None]
        denominator = len(live) - len(not_run)
        pct = f"{100 * killed / denominator:.0f} %" if denominator else "-"
        print(f"| {group} | {len(names)} | {killed} | {denominator - killed} | {len(equivalent)} | {pct} |"
              + (f" ({len(not_run)} not run)" if not_run else ""))
    print("\nsurvivors:", *survivors, sep="\n  ")


if __name__ == "__main__":
    {"run": run, "score": score}[sys.argv[1] if len(sys.argv) > 1 else "score"]()
