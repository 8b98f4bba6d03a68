"""The generated reference pages of the documentation site, and the MkDocs hook that keeps them true
(``hooks:`` in ``mkdocs.yml``).

``commands.md`` comes from the ``mops`` command line's own parsers (and the registered benchmarks and
models), ``criteria.md`` from the criteria of the run files ``setups/*.yaml``, ``solver-options.md``
from the option schemas of the registered min-max back-ends. They are committed in ``docs/`` (readable
without building the site); ``python docs/gen_reference.py`` writes them again after a change of the code
they come from. The hook stops ``mkdocs build`` when a committed page differs from what the code makes now,
and ``tests/test_docs_reference.py`` checks the same and what the pages hold, so they cannot drift.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import inspect
import io
import os
from collections.abc import Callable
from pathlib import Path

import yaml
from mkdocs.config.defaults import MkDocsConfig
from mkdocs.exceptions import PluginError

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
WIDTH = "100"   # help text wrapped at a fixed width, so that the page is the same on any terminal


def _help(call: Callable[[], object]) -> str:
    """The text a ``--help`` call prints (it exits through ``SystemExit``, which is caught)."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.suppress(SystemExit):
        call()
    return out.getvalue().rstrip() + "\n"


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in parser._actions:   # argparse keeps its sub-commands here; there is no public accessor
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def _benchmark_doc(main: Callable[..., object]) -> str:
    """A benchmark's docstring (the plug-in contract has no ``--help``: some benchmarks run on it), with its
    module's docstring where the function's refers to it."""
    doc = inspect.getdoc(main) or ""
    if "module docstring" in doc:
        doc += "\n\n" + (inspect.getdoc(inspect.getmodule(main)) or "")
    return doc + "\n"


def _block(title: str, text: str, level: str = "##") -> list[str]:
    return [f"{level} {title}", "", "```text", text.rstrip("\n"), "```", ""]


def commands_page() -> str:
    """The command reference: ``mops --help`` and the help of every sub-command, benchmark and model."""
    os.environ["COLUMNS"] = WIDTH
    from mops import arguments, cli, registry

    parser = arguments.parser()
    lines = ["# Command reference", "",
             "Generated from the command line's parsers (`python docs/gen_reference.py`). Exit codes: 0 success; 1 a step unmet (`mops run`), a regression found (`mops regress`)",
             "or an assessment not passed (`mops assess`); 2 bad input or a refused run; 130 / 143 stopped by",
             "SIGINT / SIGTERM. `--json` prints exactly one JSON line on stdout; progress goes to stderr.", ""]
    lines += _block("mops", parser.format_help())
    for name, sub in _subparsers(parser).items():
        if name in ("trim", "linearize", "bench"):
            continue
        lines += _block(f"mops {name}", sub.format_help())
    lines += _block("mops bench", _help(lambda: cli.main(["bench", "--help"])))
    for name in registry.names("benchmarks"):
        lines += _block(f"mops bench {name}", _benchmark_doc(registry.get("benchmarks", name)), "###")
    for kind in ("trim", "linearize"):
        lines += _block(f"mops {kind}", _help(lambda k=kind: cli.main([k, "--help"])))
        for model in registry.names("models"):
            lines += _block(f"mops {kind} {model}", _help(lambda k=kind, m=model: cli.main([k, m, "--help"])), "###")
    return "\n".join(lines)


def _summary(function: str) -> str:
    """The first line of a criterion function's docstring (``module:name``)."""
    module, name = function.split(":")
    doc = getattr(importlib.import_module(module), name).__doc__ or ""
    return doc.strip().splitlines()[0].rstrip(".") if doc.strip() else ""


def _scaling(c: dict) -> str:
    sides = [f"{side}: good {c[f'good_{side}']:g}, bad {c[f'bad_{side}']:g}"
             for side in ("low", "high") if f"good_{side}" in c]
    return "; ".join(sides) or "-"


def criteria_page() -> str:
    """The glossary: every criterion code of ``setups/*.yaml`` with its set-up, unit, scaling and source."""
    rows: dict[tuple[str, str], dict] = {}
    for path in sorted((ROOT / "setups").glob("*.yaml")):
        run = yaml.safe_load(path.read_text())
        for setup, body in (run.get("setups") or {}).items():
            for code, c in (body.get("criteria") or {}).items():
                row = rows.setdefault((code, setup), {"c": c, "files": []})
                row["files"].append(path.name)
    lines = ["# Criteria glossary", "",
             "Every criterion code of the run files in `setups/`, generated from them (`python",
             "docs/gen_reference.py`). Scaling as in [Concepts](concepts.md#scaling): a criterion meets its demand when its",
             "scaled value c^ is at most 1; the role shown is the set-up's default, which steps may change.",
             "Units are those the run file declares (`-`: dimensionless).", "",
             "| code | set-up | unit | scaling | role | what | analysis: function | run files |",
             "|---|---|---|---|---|---|---|---|"]
    for (code, setup), row in sorted(rows.items(), key=lambda kv: (kv[0][0].lower(), kv[0][1])):
        c = row["c"]
        what = (c.get("description") or _summary(c["function"])).replace("|", "\\|")
        lines.append(f"| `{code}` | {setup} | {c['unit']} | {_scaling(c)} | {c.get('role', 'objective')} | {what} "
                     f"| {c['analysis']}: `{c['function']}` | {', '.join(f'`{f}`' for f in row['files'])} |")
    return "\n".join(lines) + "\n"


def _option_rows(options: dict) -> list[str]:
    rows = ["| option | default | meaning |", "|---|---|---|"]
    rows += [f"| `{name}` | `{o.default!r}` | {o.doc.replace('|', chr(92) + '|')} |" for name, o in options.items()]
    return rows


def solver_options_page() -> str:
    """The options of every registered min-max back-end, from their option schemas."""
    from mops.solvers import COMMON_OPTIONS, solvers

    lines = ["# Solver options", "",
             "Generated from the option schemas of the registered back-ends (`python docs/gen_reference.py`)",
             "([solvers](solvers.md) says how they are used). A run file sets them under",
             "`steps[i].solver.options` (and `max_evals` beside `method`); `mops.solve_minmax` takes them as",
             "`options=`. An unknown option, or one of another back-end, is an error.", "",
             "## Every back-end", "", *_option_rows(COMMON_OPTIONS), ""]
    for name, solver in solvers().items():
        budget = inspect.getdoc(getattr(solver, "default_max_evals", None)) or "-"
        caps = solver.capabilities
        lines += [f"## `{name}`", "", f"Default `max_evals` for n free tunables: {' '.join(budget.split())}.".replace("..", "."),
                  f"Needs finite bounds: {caps.needs_finite_bounds}; handles equalities: {caps.handles_equalities};",
                  f"declared deterministic: {caps.deterministic}.", "", *_option_rows(dict(solver.options)), ""]
    return "\n".join(lines)


PAGES = {"commands.md": commands_page, "criteria.md": criteria_page, "solver-options.md": solver_options_page}


def stale_pages() -> list[str]:
    """The generated pages whose file in ``docs/`` differs from what the code makes now (or is missing)."""
    return [name for name, make in PAGES.items()
            if not (DOCS / name).exists() or (DOCS / name).read_text() != make()]


def write_pages() -> None:
    """Write every generated page into ``docs/``."""
    for name, make in PAGES.items():
        (DOCS / name).write_text(make())


def on_pre_build(config: MkDocsConfig) -> None:
    """MkDocs hook: refuse to build the site from generated pages the code no longer makes."""
    stale = stale_pages()
    if stale:
        raise PluginError(f"docs/{', docs/'.join(stale)} differ from what the code makes now: "
                          "run python docs/gen_reference.py and commit them")


if __name__ == "__main__":
    write_pages()
