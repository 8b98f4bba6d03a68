"""The ``mops`` command line.

``mops run FILE.yaml [--out DIR] [--resume] [--force] [--jobs N] [--backend loky|dask --scheduler ADDR] [--json]``
``mops report RUN_DIR``
``mops trim MODEL [model options] [--json]`` and ``mops linearize MODEL [model options] [--json]``
``mops bench NAME [--json] [bench options]``
``mops schema`` (the JSON Schema of run files) and ``mops plugins`` (what is registered).

Human progress goes to stderr; ``--json`` prints exactly one JSON line on stdout.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sqlite3
import sys
from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np

from mops import registry

__all__ = ["main"]


def _json_default(o: Any) -> Any:
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, np.generic):
        return o.item()
    raise TypeError(f"not JSON-serialisable: {type(o).__name__}")


def _emit(data: dict[str, Any], as_json: bool) -> None:
    if as_json:
        sys.stdout.write(json.dumps(data, default=_json_default, separators=(",", ":")) + "\n")
    else:
        for k, v in data.items():
            if isinstance(v, (list, dict)) and len(json.dumps(v, default=_json_default)) > 100:
                v = json.dumps(v, default=_json_default)[:100] + " ..."
            print(f"{k:>24}: {v}")


@contextlib.contextmanager
def _stdout_to_stderr() -> Iterator[None]:
    """Send everything written to file descriptor 1 (solver libraries included) to stderr."""
    sys.stdout.flush()
    saved = os.dup(1)
    os.dup2(2, 1)
    try:
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)


def _cmd_run(a: argparse.Namespace) -> int:
    from mops.runner import run

    with _stdout_to_stderr() if a.json else contextlib.nullcontext():
        result = run(a.file, a.out, resume=a.resume, force=a.force, jobs=a.jobs, backend=a.backend,
                     scheduler=a.scheduler, report=not a.no_report)
    summary = {"run": result["run"], "steps": [{k: s[k] for k in ("name", "solver", "minmax", "feasible", "nfev",
                                                                   "success", "message")}
                                              for s in result["steps"]],
               "tunables": result["steps"][-1]["tunables"]}
    if a.json:
        _emit(summary, True)
    else:
        for s in result["steps"]:
            mm = "-" if s["minmax"] is None else f"{s['minmax']:.4g}"
            print(f"step {s['name']:<16} {s['solver']:<8} min-max {mm}  "
                  f"{'feasible' if s['feasible'] else 'INFEASIBLE'}  {s['nfev']} evaluations  ({s['message']})")
        for k, v in summary["tunables"].items():
            print(f"  {k} = {v:.6g}")
    return 0


def _cmd_report(a: argparse.Namespace) -> int:
    from mops.report import write_report

    files = write_report(a.run_dir)
    if a.json:
        _emit({"files": [str(f) for f in files]}, True)
    else:
        print("\n".join(str(f) for f in files))
    return 0


def _model_cmd(kind: str, argv: Sequence[str]) -> int:
    p = argparse.ArgumentParser(prog=f"mops {kind}", description=f"{kind} a registered model; "
                                f"mops {kind} MODEL --help lists the model's options", add_help=False)
    p.add_argument("model", help=f"model name (known: {', '.join(registry.names('models')) or 'none'})")
    if not argv or argv[0] in ("-h", "--help"):
        p.print_help()
        return 0 if argv else 2
    first, rest = p.parse_known_args(argv)
    plugin = registry.get("models", first.model)
    mp = argparse.ArgumentParser(prog=f"mops {kind} {first.model}")
    mp.add_argument("--json", action="store_true", help="print one JSON line on stdout")
    plugin.add_arguments(mp)
    args = mp.parse_args(rest)
    _emit(getattr(plugin, kind)(args), args.json)
    return 0


def _bench_cmd(argv: Sequence[str]) -> int:
    p = argparse.ArgumentParser(prog="mops bench", description="run a registered benchmark; "
                                "mops bench NAME --help lists its options", add_help=False)
    p.add_argument("name", help=f"benchmark (known: {', '.join(registry.names('benchmarks'))})")
    p.add_argument("--json", action="store_true", help="print the figures as one JSON line on stdout")
    if not argv or argv[0] in ("-h", "--help"):
        p.print_help()
        return 0 if argv else 2
    a, rest = p.parse_known_args(argv)
    figures = registry.get("benchmarks", a.name)(list(rest))
    _emit(figures, a.json)
    return 0


def _jobs(text: str) -> int:
    n = int(text)
    if n < 1 and n != -1:
        raise argparse.ArgumentTypeError(f"--jobs must be at least 1, or -1 for all cores; got {n}")
    return n


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="mops", description="multi-objective min-max tuning of control laws")
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run a YAML run file into a run folder")
    r.add_argument("file")
    r.add_argument("--out", help="run folder (default runs/<run name>)")
    r.add_argument("--resume", action="store_true", help="continue a killed run from its record")
    r.add_argument("--force", action="store_true", help="resume despite a changed run file, or start afresh over a record")
    r.add_argument("--jobs", type=_jobs, default=1, help="parallel jobs for expensive analyses (-1: all cores)")
    r.add_argument("--backend", choices=["loky", "dask"], default="loky")
    r.add_argument("--scheduler", help="dask scheduler address (default: a local cluster)")
    r.add_argument("--no-report", action="store_true", help="skip writing report/")
    r.add_argument("--json", action="store_true", help="print a one-line JSON summary on stdout")
    rp = sub.add_parser("report", help="(re)write the report of a run folder")
    rp.add_argument("run_dir")
    rp.add_argument("--json", action="store_true")
    sub.add_parser("trim", help="trim a registered model (mops trim MODEL --help)", add_help=False)
    sub.add_parser("linearize", help="linearise a registered model (mops linearize MODEL --help)", add_help=False)
    sub.add_parser("bench", help="run a benchmark (mops bench NAME [--json])", add_help=False)
    sub.add_parser("schema", help="print the JSON Schema of run files")
    sub.add_parser("plugins", help="list registered models, benchmarks, figures and solvers")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``mops`` console script; returns the exit code."""
    argv = list(sys.argv[1:] if argv is None else argv)
    from mops.config import ConfigError
    from mops.recorder import RecordMismatch
    from mops.runner import RunFolderExists

    try:
        if argv and argv[0] in ("trim", "linearize"):
            try:
                return _model_cmd(argv[0], argv[1:])
            except ValueError as exc:  # a model's bad input (unknown parameter, trim that cannot balance)
                print(f"mops {argv[0]}: {exc}", file=sys.stderr)
                return 2
        if argv and argv[0] == "bench":
            return _bench_cmd(argv[1:])
        a = _parser().parse_args(argv)
        if a.command == "run":
            return _cmd_run(a)
        if a.command == "report":
            return _cmd_report(a)
        if a.command == "schema":
            from mops.config import json_schema

            print(json.dumps(json_schema(), indent=1))
            return 0
        for kind in registry.KINDS:
            print(f"{kind}: {', '.join(registry.names(kind)) or '-'}")
        return 0
    except (ConfigError, RecordMismatch, RunFolderExists, registry.UnknownPlugin) as exc:
        print(f"mops: {exc}", file=sys.stderr)
        return 2
    except (ValueError, OSError, sqlite3.Error) as exc:
        if os.environ.get("MOPS_DEBUG"):
            raise
        print(f"mops: {type(exc).__name__}: {exc}\n(set MOPS_DEBUG=1 for the traceback)", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
