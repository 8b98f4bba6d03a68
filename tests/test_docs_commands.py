"""Every command the docs show in a code block is one the real command line accepts: `mops` commands
parse with its parsers (benchmarks and models by their registered names), `python -m` modules exist,
pip extras are declared; the short ones run."""

import contextlib
import importlib.util
import io
import re
import shlex
import tomllib
from pathlib import Path

import pytest

from mops import arguments, cli, registry

ROOT = Path(__file__).resolve().parents[1]
PAGES = sorted([ROOT / "README.md", *(ROOT / "docs").rglob("*.md")])
FENCE = re.compile(r"^```(\w*)\s*$")
SHELL = {"", "bash", "sh", "shell", "console"}
COMMAND = re.compile(r"^(?:\$ )?((?:mops|python) .*)$")
SHORT = {("schema",), ("plugins",), ("--version",)}   # documented commands cheap enough to run here


def commands(text: str) -> list[tuple[int, str]]:
    """The commands of a page's shell code blocks (fenced or indented), as (line, command)."""
    found, fence = [], None
    for n, line in enumerate(text.splitlines(), 1):
        m = FENCE.match(line.strip())
        if m:
            fence = None if fence is not None else m.group(1)
            continue
        if fence is not None and fence not in SHELL:
            continue
        if fence is None and not line.startswith("    "):
            continue
        c = COMMAND.match(line.strip())
        if c:
            command = re.sub(r"\s+#.*$", "", c.group(1)).strip()
            found += [(n, part.strip()) for part in command.split("&&")]
    return found


def _extras() -> set[str]:
    return set(tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"])


def _strict(parser: cli.argparse.ArgumentParser) -> cli.argparse.ArgumentParser:
    """The parser and its sub-parsers without abbreviated options (the docs spell options in full)."""
    parser.allow_abbrev = False
    for action in parser._actions:
        if isinstance(action, cli.argparse._SubParsersAction):
            for sub in action.choices.values():
                _strict(sub)
    return parser


def _synopsis_problem(argv: list[str], command: str) -> str | None:
    """A usage synopsis (``[--opt X]``, ``a|b``): the sub-command and every option it names exist."""
    if argv[1] == "bench":
        unknown = [n for n in argv[2].split("|") if n not in registry.names("benchmarks")]
        return f"unknown benchmarks {unknown}" if unknown else None
    subs = {a.dest: a for a in arguments.parser()._actions if isinstance(a, cli.argparse._SubParsersAction)}
    sub = subs["command"].choices.get(argv[1])
    if sub is None:
        return f"unknown command {argv[1]}"
    options = {o for a in sub._actions for o in a.option_strings}
    unknown = [o for o in re.findall(r"--[\w-]+", command) if o not in options]
    return f"unknown options {unknown}" if unknown else None


def problem(command: str) -> str | None:
    """Why ``command`` would not run as written (None: it parses)."""
    argv = shlex.split(command)
    if argv[0] == "mops" and re.search(r"\[|\|", command):
        return _synopsis_problem(argv, command)
    if argv[0] == "python":
        if argv[1:3] == ["-m", "pip"]:
            wanted = {e for a in argv for e in re.findall(r"\[([\w,]+)\]", a) for e in e.split(",")}
            return f"unknown extra {sorted(wanted - _extras())}" if wanted - _extras() else None
        if argv[1] == "-m":
            return None if importlib.util.find_spec(argv[2]) else f"no module {argv[2]}"
        return None if (ROOT / argv[1]).is_file() else f"no file {argv[1]}"
    args = argv[1:]
    if args and args[0] == "bench":
        name = next((a for a in args[1:] if not a.startswith("-")), None)
        return None if name in registry.names("benchmarks") else f"unknown benchmark {name}"
    if args and args[0] in ("trim", "linearize"):
        if len(args) < 2 or args[1] not in registry.names("models"):
            return f"unknown model {args[1:2]}"
        parser = cli.argparse.ArgumentParser(prog=f"mops {args[0]} {args[1]}", allow_abbrev=False)
        parser.add_argument("--json", action="store_true")
        registry.get("models", args[1]).add_arguments(parser)
        rest = args[2:]
    else:
        parser, rest = _strict(arguments.parser()), args
    err = io.StringIO()
    try:
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            parser.parse_args(rest)
    except SystemExit as exc:
        return None if exc.code == 0 else err.getvalue().strip().splitlines()[-1]
    return None


DOCUMENTED = [(p.relative_to(ROOT).as_posix(), n, c) for p in PAGES for n, c in commands(p.read_text())]


def test_the_docs_show_commands():
    pages = {p for p, _, _ in DOCUMENTED}
    assert {"README.md", "docs/getting-started.md", "docs/flutter.md", "docs/sca.md"} <= pages


@pytest.mark.parametrize("page, line, command", DOCUMENTED, ids=[f"{p}:{n}" for p, n, _ in DOCUMENTED])
def test_documented_command_parses(page, line, command):
    assert problem(command) is None, f"{page}:{line}: `{command}`: {problem(command)}"


@pytest.mark.parametrize("command", ["mops runn setups/example.yaml", "mops run setups/example.yaml --outt x",
                                     "mops bench simm --json", "mops trim rcam --airspeeed 70",
                                     "mops worst runs/x --parameter gain", "mops assess RUN_DIR [--landing N]",
                                     "python -m setups.no_such_module",
                                     'python -m pip install -e ".[tests]"'])
def test_the_check_finds_a_misspelt_command(command):
    assert problem(command) is not None


def test_the_checker_reads_fenced_and_indented_blocks_only():
    text = ("Run `mops nosuch` inline.\n\n```bash\nmops run FILE.yaml --out b  # comment\n```\n\n"
            "```yaml\nmops: not a command\n```\n\n    mops report b && mops schema\n")
    assert commands(text) == [(4, "mops run FILE.yaml --out b"), (11, "mops report b"), (11, "mops schema")]


@pytest.mark.parametrize("argv", sorted(SHORT))
def test_short_documented_commands_run(argv):
    documented = {tuple(shlex.split(c)[1:]) for _, _, c in DOCUMENTED}
    assert argv in documented, f"mops {' '.join(argv)} is cheap to run but not shown in the docs"
    out = io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.suppress(SystemExit):
        code = cli.main(list(argv))
        assert code == 0
    assert out.getvalue().strip()
