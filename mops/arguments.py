"""The arguments of the ``mops`` command line (:mod:`mops.cli` dispatches them): the parser of every
sub-command, with its help text (the docs' command reference is made from it)."""

from __future__ import annotations

import argparse
from importlib import metadata

__all__ = ["parser", "jobs", "version"]

RUN_DIR_HELP = "a run folder: the --out of mops run (its run.yaml and history.sqlite)"


def jobs(text: str) -> int:
    """``--jobs``: at least 1, or -1 for all cores."""
    n = int(text)
    if n < 1 and n != -1:
        raise argparse.ArgumentTypeError(f"--jobs must be at least 1, or -1 for all cores; got {n}")
    return n


def version() -> str:
    """The installed distribution's version (``pip install -e .`` records it from pyproject.toml)."""
    try:
        return metadata.version("mops-flightcontrol")
    except metadata.PackageNotFoundError:
        return "unknown (not installed)"


def parser() -> argparse.ArgumentParser:
    """The ``mops`` parser: one sub-command each (``trim``, ``linearize`` and ``bench`` parse their own rest)."""
    p = argparse.ArgumentParser(prog="mops", description="multi-objective min-max tuning of control laws")
    p.add_argument("--version", action="version", version=f"mops {version()}")
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run a YAML run file into a run folder")
    r.add_argument("file")
    r.add_argument("--out", help="run folder (default runs/<run name>)")
    r.add_argument("--resume", action="store_true", help="continue a killed run from its record")
    r.add_argument("--force", action="store_true", help="with --resume: re-run the steps a changed run file "
                   "changed; alone: start afresh (the previous record is kept in generations/)")
    r.add_argument("--jobs", type=jobs, default=1, help="parallel jobs for expensive analyses (-1: all cores)")
    r.add_argument("--backend", choices=["loky", "dask"], default="loky")
    r.add_argument("--scheduler", help="dask scheduler address, with --backend dask (default: a local cluster)")
    r.add_argument("--no-report", action="store_true", help="skip writing report/")
    r.add_argument("--live-report-every", type=float, default=10.0, metavar="S",
                   help="rewrite report/ from the record at most every S seconds while the run goes (default 10)")
    r.add_argument("--no-live-report", action="store_true", help="write report/ only at the end")
    r.add_argument("--perturb-starts", type=float, metavar="REL",
                   help="multiply every start value by (1 + REL u), u uniform in [-1, 1], clipped into its bounds")
    r.add_argument("--perturb-seed", type=int, metavar="K", help="seed of the draws of --perturb-starts (default 0)")
    r.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="overrides",
                   help="change one value of the run file, e.g. steps.flare_100.solver.options.starts=4 (a step by "
                        "its name; VALUE is YAML; repeatable; recorded in run.yaml and result.json)")
    r.add_argument("--json", action="store_true", help="print a one-line JSON summary on stdout")
    rp = sub.add_parser("report", help="(re)write the report of a run folder")
    rp.add_argument("run_dir", help=RUN_DIR_HELP)
    rp.add_argument("--json", action="store_true")
    rg = sub.add_parser("regress", help="re-evaluate tuned designs of a suite and compare with its baselines")
    rg.add_argument("suite", help="the suite file (YAML)")
    rg.add_argument("--update", action="store_true", help="rewrite the baselines with the current numbers")
    rg.add_argument("--junit", metavar="FILE", help="write JUnit XML, one test case per (design, criterion, case)")
    rg.add_argument("--json", action="store_true",
                    help="print one JSON line: suite, checked, changed, new_violations, pass")
    rg.add_argument("--jobs", type=jobs, default=1, metavar="N",
                    help="entries re-evaluated at once, in worker processes (-1: all cores); the same numbers as one")
    w = sub.add_parser("worst", help="the worst case of a step's tuned design over the uncertain box")
    w.add_argument("run_dir", help=RUN_DIR_HELP)
    w.add_argument("--step", help="the step (default: the last completed)")
    w.add_argument("--parameters", nargs="+", required=True, metavar="PATTERN",
                   help="uncertain parameters (names or shell patterns of the run file's uncertain box)")
    how = w.add_mutually_exclusive_group()
    how.add_argument("--corners", action="store_true", help="corners only (the default)")
    how.add_argument("--search", type=int, metavar="N", help="then refine the worst corner by NOMAD, N evaluations")
    w.add_argument("--max-corners", type=int, default=64, help="corners drawn above 10 parameters (seeded)")
    w.add_argument("--jobs", type=jobs, default=1,
                   help="parallel jobs for the cases of expensive analyses (-1: all cores)")
    w.add_argument("--json", action="store_true",
                   help="print one JSON line: step, evaluated, worst, worst_scaled, per_criterion")
    rb = sub.add_parser("robust",
                        help="guaranteed and found worst values of a step's criteria over the uncertain box (mu)")
    rb.add_argument("run_dir", help=RUN_DIR_HELP)
    rb.add_argument("--step", help="the step (default: the last completed)")
    rb.add_argument("--parameters", nargs="+", metavar="PATTERN", help="uncertain parameters (default: the whole box)")
    rb.add_argument("--json", action="store_true", help="print one JSON line: step, criteria (name, found, "
                    "guaranteed, frequency), seconds")
    ass = sub.add_parser("assess", help="the certification assessment of a run's final design (its assessment: block)")
    ass.add_argument("run_dir", help=RUN_DIR_HELP)
    ass.add_argument("--landings", type=int, help="Monte Carlo landings (default the block's, 2000)")
    ass.add_argument("--seed", type=int, help="Monte Carlo seed (default the block's; a tuning seed is refused)")
    ass.add_argument("--allow-tuning-seed", action="store_true", help="accept a seed the run tuned with")
    ass.add_argument("--method", choices=["subset"],
                     help="subset: P(beyond each limit) by subset simulation, the normal model beside "
                          "(docs/rare-events.md)")
    ass.add_argument("--target-cov", type=float, default=0.3, help="--method subset: CoV aimed at (default 0.3)")
    ass.add_argument("--max-landings", type=int, default=60_000,
                     help="--method subset: most landings of all quantities (default 60000)")
    ass.add_argument("--failed-landings", choices=["beyond", "within"], default="beyond",
                     help="--method subset: a failed landing counts as beyond every limit (default) or within")
    ass.add_argument("--first-landings", type=int,
                     help="--method subset: a level 0 of this many crude landings (a multiple of 500) shared by every "
                          "estimate, which seeds its chains with its lowest (default: each estimate's own N)")
    ass.add_argument("--quantities", nargs="+", metavar="QUANTITY",
                     help="--method subset: estimate only these of the block's quantities (default all; the verdict "
                          "and pass then speak of these)")
    ass.add_argument("--jobs", type=jobs, default=1,
                     help="--method subset: quantities estimated at once on this many workers (-1: all cores); "
                          "the numbers do not depend on it")
    ass.add_argument("--backend", choices=["loky", "dask"], default="loky", help="--method subset: the workers' kind")
    ass.add_argument("--scheduler", help="--method subset: dask scheduler address, with --backend dask (default: a "
                                         "local cluster); its workers must see the run folder")
    ass.add_argument("--json", action="store_true",
                     help="print one JSON line: landings, seed, failed, lim_<quantity>..., p_<probability>..., pass; "
                          "with --method subset landings_total and per quantity p_, cov_, p95_, verdict_... "
                          "(docs/assess.md)")
    sub.add_parser("trim", help="trim a registered model (mops trim MODEL --help)", add_help=False)
    sub.add_parser("linearize", help="linearise a registered model (mops linearize MODEL --help)", add_help=False)
    sub.add_parser("bench", help="run a benchmark (mops bench NAME [--json])", add_help=False)
    sub.add_parser("schema", help="print the JSON Schema of run files")
    plug = sub.add_parser("plugins", help="list every plug-in kind with what is registered and where it comes from")
    plug.add_argument("--json", action="store_true", help="print one JSON line: kind -> {name: source}")
    return p
