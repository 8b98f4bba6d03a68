"""The ``mops`` command line.

``mops run FILE.yaml [--out DIR] [--resume] [--force] [--jobs N] [--backend loky|dask --scheduler ADDR]
[--live-report-every S | --no-live-report] [--perturb-starts REL [--perturb-seed K]] [--set KEY=VALUE ...] [--json]``
``mops report RUN_DIR``
``mops trim MODEL [model options] [--json]`` and ``mops linearize MODEL [model options] [--json]``
``mops bench NAME [--json] [bench options]``
``mops regress SUITE.yaml [--update] [--junit FILE] [--json] [--jobs N]`` (criteria at tuned designs against a baseline)
``mops worst RUN_DIR [--step NAME] --parameters PATTERN... [--corners | --search N] [--max-corners N]
[--jobs N] [--json]``
``mops assess RUN_DIR [--landings N] [--seed S] [--allow-tuning-seed] [--json]`` (certification
assessment; exit code 1 when the design does not pass)
``mops schema`` (the JSON Schema of run files) and ``mops plugins`` (what is registered).

Human progress goes to stderr; ``--json`` prints exactly one JSON line on stdout. Exit codes
(:mod:`mops.errors`): 0 done and every step met; 1 done, but a step ended infeasible (unless marked
``must_meet: false``) or with failed criteria (the last line says which); 2 bad input or a refused run;
130/143 interrupted by SIGINT/SIGTERM (the last line says how to resume).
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

from mops import arguments, registry
from mops.core.memory import keep_large_blocks
from mops.errors import EXIT_ERROR, EXIT_OK, EXIT_UNMET, Interrupted, StartPointFailure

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
    from mops.commands.runner import run, unmet

    with _stdout_to_stderr() if a.json else contextlib.nullcontext():
        result = run(a.file, a.out, resume=a.resume, force=a.force, jobs=a.jobs, backend=a.backend,
                     scheduler=a.scheduler, report=not a.no_report,
                     live_report_every=None if a.no_live_report else a.live_report_every,
                     perturb_starts=a.perturb_starts, perturb_seed=a.perturb_seed, overrides=a.overrides)
    summary = {"run": result["run"], "steps": [{**{k: s[k] for k in ("name", "solver", "minmax", "feasible", "nfev",
                                                                      "success", "message")},
                                                "must_meet": s.get("must_meet", True)}
                                              for s in result["steps"]],
               "tunables": result["steps"][-1]["tunables"], "unmet": unmet(result)}
    if a.json:
        _emit(summary, True)
    else:
        for s in result["steps"]:
            mm = "-" if s["minmax"] is None else f"{s['minmax']:.4g}"
            state = ("FAILED" if s.get("failed_criteria") else "feasible" if s["feasible"] else
                     "INFEASIBLE" + ("" if s.get("must_meet", True) else " (must_meet: false)"))
            print(f"step {s['name']:<16} {s['solver']:<8} min-max {mm}  {state}  {s['nfev']} evaluations  "
                  f"({s['message']})")
        for k, v in summary["tunables"].items():
            print(f"  {k} = {v:.6g}")
    sys.stdout.flush()
    if summary["unmet"]:
        print("mops: not met: " + "; ".join(summary["unmet"]), file=sys.stderr)
        return EXIT_UNMET
    return EXIT_OK


def _cmd_report(a: argparse.Namespace) -> int:
    from mops.commands.report.write import write_report

    files = write_report(a.run_dir)
    if a.json:
        _emit({"files": [str(f) for f in files]}, True)
    else:
        print("\n".join(str(f) for f in files))
    return 0


def _cmd_plugins(a: argparse.Namespace) -> int:
    failed = registry.import_declared_modules()  # the set-ups' figures and views register on import
    listing = {kind: registry.sources(kind) for kind in registry.KINDS}
    for module, error in failed.items():
        print(f"mops plugins: {module} did not import: {error}", file=sys.stderr)
    if a.json:
        _emit(listing | {"not_imported": failed}, True)
        return 0
    for kind, found in listing.items():
        print(f"{kind}:" + ("" if found else " -"))
        for name, source in found.items():
            print(f"  {name:<28} {source}")
    return 0


def _cmd_regress(a: argparse.Namespace) -> int:
    from mops.commands.regress import regress
    from mops.commands.regress_report import changes_table, summary_line, write_junit

    with _stdout_to_stderr() if a.json else contextlib.nullcontext():
        outcome = regress(a.suite, update=a.update, jobs=a.jobs, stream=sys.stderr)
    if a.junit:
        write_junit(outcome, a.junit)
    if a.json:
        _emit(outcome.summary(), True)
    else:
        for line in [changes_table(outcome), *(f"baseline written: {p}" for p in outcome.updated)]:
            if line:
                print(line.rstrip("\n"))
        print(summary_line(outcome))
    return 0 if outcome.passed else 1


def _cmd_worst(a: argparse.Namespace) -> int:
    from mops.runfile import load_run
    from mops.record.reader import RunFolder
    from mops.commands.worst import case_entry, find_worst, select, uncertain_box

    folder = RunFolder(a.run_dir)
    done = folder.step(a.step)
    loaded = load_run(folder.path / "run.yaml")
    box = select(uncertain_box(loaded.config), a.parameters)
    base = loaded.cases[loaded.case_names(loaded.config.steps[done.index].cases)[0]].params
    with _stdout_to_stderr() if a.json else contextlib.nullcontext():
        worst = find_worst(lambda cases: folder.evaluate(done.values, done.name, list(cases), cases,
                                                          {"jobs": a.jobs}), done.name,
                           base, box, method="search" if a.search else "corners", budget=a.search or 1,
                           max_corners=a.max_corners)
    if a.json:
        _emit(worst.summary(), True)
        return 0
    print(f"step {worst.step}: {worst.evaluated} cases evaluated at its tuned design")
    for key, w in worst.per_criterion.items():
        raw = "-" if w["value"] is None else f"{w['value']:.6g}"
        print(f"  {key:<24} worst at {', '.join(f'{k}={v:.6g}' for k, v in w['case'].items())}: "
              f"raw {raw}  scaled {w['scaled']:.4g}  (demand {w['demand']:.4g})")
    print(f"overall worst: {worst.criterion} scaled {worst.scaled:.4g}, violation {worst.violation:+.4g}"
          f" ({'violates its demand' if worst.violation > done.feas_tol else 'no demand violated'}); as a case:")
    print("  " + case_entry(f"{worst.step}_worst", worst.params))
    return 0


def _cmd_robust(a: argparse.Namespace) -> int:
    from pathlib import Path

    from mops.commands.robust import draw, robust, table

    with _stdout_to_stderr() if a.json else contextlib.nullcontext():
        outcome = robust(a.run_dir, a.step, a.parameters)
        files = draw(outcome, Path(a.run_dir) / "report")
    if a.json:
        _emit(outcome.summary(), True)
        return 0
    print(table(outcome))
    print("\n".join(f"figure: {f}" for f in files))
    return 0


def _cmd_assess(a: argparse.Namespace) -> int:
    from mops.commands.assess.files import write, write_subset
    from mops.commands.assess.normal import assess
    from mops.commands.assess.subset import assess_subset

    with _stdout_to_stderr() if a.json else contextlib.nullcontext():
        if a.method == "subset":
            outcome = assess_subset(a.run_dir, target_cov=a.target_cov, max_landings=a.max_landings, seed=a.seed,
                                    allow_tuning_seed=a.allow_tuning_seed, landings=a.landings,
                                    failed_landings=a.failed_landings, first_landings=a.first_landings,
                                    quantities=a.quantities, jobs=a.jobs, backend=a.backend, scheduler=a.scheduler)
            files = write_subset(outcome, a.run_dir)
        else:
            outcome = assess(a.run_dir, landings=a.landings, seed=a.seed, allow_tuning_seed=a.allow_tuning_seed)
            files = write(outcome, a.run_dir)
    if a.json:
        _emit(outcome.summary, True)
    else:
        print((files[0]).read_text().rstrip("\n"))
        print(f"written: {files[0].parent}/ ({len(files)} files)")
    return EXIT_OK if outcome.passed else EXIT_UNMET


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


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``mops`` console script; returns the exit code.

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments after ``mops``; default ``sys.argv[1:]``.

    Returns
    -------
    int
        The exit code (module doc): 0 success; 1 a step unmet (``run``) or a regression found
        (``regress``); 2 bad input; 130/143 interrupted.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    keep_large_blocks()  # every command may fly landings: large arrays from the heap (mops.core.memory)
    try:
        if argv and argv[0] in ("trim", "linearize"):
            try:
                return _model_cmd(argv[0], argv[1:])
            # a model's bad input (unknown parameter, trim that cannot balance)
            except (ValueError, *registry.error_types()) as exc:
                print(f"mops {argv[0]}: {exc}", file=sys.stderr)
                return 2
        if argv and argv[0] == "bench":
            return _bench_cmd(argv[1:])
        command_line = arguments.parser()
        a = command_line.parse_args(argv)
        if getattr(a, "scheduler", None) is not None and a.backend != "dask":  # run and assess
            command_line.error("--scheduler needs --backend dask")
        if a.command == "run":
            return _cmd_run(a)
        if a.command == "assess":
            if a.method != "subset" and (a.jobs != 1 or a.backend != "loky" or a.scheduler is not None
                                         or a.first_landings is not None or a.quantities is not None):
                command_line.error("--jobs, --backend, --scheduler, --first-landings and --quantities apply to "
                                   "--method subset "
                                   "(the normal model's landings fly in one batch on the simulator's threads)")
            return _cmd_assess(a)
        if a.command == "report":
            return _cmd_report(a)
        if a.command == "regress":
            return _cmd_regress(a)
        if a.command == "worst":
            return _cmd_worst(a)
        if a.command == "robust":
            return _cmd_robust(a)
        if a.command == "schema":
            from mops.runfile import json_schema

            print(json.dumps(json_schema(), indent=1))
            return 0
        return _cmd_plugins(a)
    except Interrupted as exc:
        name = "SIGINT" if exc.exit_code == 130 else "SIGTERM" if exc.exit_code == 143 else f"signal {exc.signum}"
        hint = getattr(exc, "resume_hint", None)
        print(f"mops: interrupted by {name}; the evaluations finished so far are kept"
              + (f"; continue with: {hint}" if hint else ""), file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print("mops: interrupted by SIGINT", file=sys.stderr)
        return 130
    except StartPointFailure as exc:
        print(f"{exc.detail.rstrip()}\nmops: {exc}", file=sys.stderr)
        return EXIT_ERROR
    except registry.error_types() as exc:
        print(f"mops: {exc}", file=sys.stderr)
        return EXIT_ERROR
    except (ValueError, OSError, sqlite3.Error) as exc:
        if os.environ.get("MOPS_DEBUG"):
            raise
        print(f"mops: {type(exc).__name__}: {exc}\n(set MOPS_DEBUG=1 for the traceback)", file=sys.stderr)
        return EXIT_ERROR


if __name__ == "__main__":
    sys.exit(main())
