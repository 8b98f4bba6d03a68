"""Seeded mutation-testing sample over the modules of docs/testing.md, and its score per module.

Periodic job, not part of CI (needs the ``mutation`` extra). From the repository root, with no
PYTHONPATH set (mutmut runs the tests against its mutated copy in ``mutants/``)::

    nice -n 19 python tests/mutation_sample.py run      # generate, sample, run (tens of minutes)
    nice -n 19 python tests/mutation_sample.py recheck  # survivors again, against whole test files
    python tests/mutation_sample.py score               # the table of docs/testing.md

``recheck``: mutmut runs, per mutant, only the tests that called the mutated function in its stats
run, in-process. That misses tests served by a module-scoped fixture computed in an earlier test,
code run in a subprocess (``mops run`` in the resume tests) and code run at import (parameter
tables). So every survivor is run once more in a fresh pytest process over its group's test files
(``RECHECK_FILES``); the outcome is kept in ``mutants/recheck.json``.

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
RECHECK_FILES = {
    "criteria/": ["tests/test_criteria_*.py", "tests/test_lti.py"],
    "models/environment/": ["tests/test_dryden_independent.py", "tests/test_env_*.py", "tests/test_landing_touchdown.py"],
    "models/rcam/aerodynamics.py": ["tests/test_rcam_aero_independent.py", "tests/test_rcam_aircraft.py",
                                    "tests/test_rcam_trim*.py"],
    "models/landing.py (touchdown)": ["tests/test_landing_touchdown.py"],
    "mops/recorder.py": ["tests/test_recorder_values.py", "tests/test_engine.py", "tests/test_resume.py"],
    "mops/scaling.py": ["tests/test_scaling.py", "tests/test_engine.py", "tests/test_config.py"],
}
RECHECK = MUTANTS / "recheck.json"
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
        subprocess.run(["mutmut", "run", "--max-children", "2", "mops.scaling.xǁScalingǁ__post_init____mutmut_1"], check=False)
    names = [n for group in sample().values() for n in group]
    subprocess.run(["mutmut", "run", "--max-children", "2", *names], check=False)


def recheck() -> None:
    """Run every sampled survivor in a fresh pytest over its group's test files (see the module doc)."""
    import glob
    import os

    codes = group_mutants()
    done = json.loads(RECHECK.read_text()) if RECHECK.exists() else {}
    for group, names in sample().items():
        files = sorted({f for pattern in RECHECK_FILES[group] for f in glob.glob(pattern)})
        for name in names:
            if codes[group][name] in DETECTED or codes[group][name] is None or name in done:
                continue
            env = {**os.environ, "MUTANT_UNDER_TEST": name}
            res = subprocess.run([sys.executable, "-m", "pytest", "-q", "-x", *files],
                                 cwd=MUTANTS, env=env, capture_output=True, text=True, check=False)
            done[name] = res.returncode
            RECHECK.write_text(json.dumps(done, indent=1))
            print(name, "killed" if res.returncode else "survived", flush=True)


def score() -> None:
    """Print the score table (markdown) of the sample and the surviving mutants."""
    codes = group_mutants()
    again = json.loads(RECHECK.read_text()) if RECHECK.exists() else {}
    for group in codes.values():
        group.update({n: 1 for n, c in again.items() if n in group and c not in (0, 5)})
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
    {"run": run, "recheck": recheck, "score": score}[sys.argv[1] if len(sys.argv) > 1 else "score"]()
