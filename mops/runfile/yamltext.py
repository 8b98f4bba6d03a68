"""Run-file YAML text: parsed once (by libyaml where PyYAML has it) with a unique-key loader, line numbers
by key path, and errors located at ``file:line: key`` (also for entries an ``include:`` brought from another
file)."""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from mops.errors import MopsError

__all__ = ["ConfigError", "Lines", "UniqueKeyLoader", "located", "Source", "Origins", "key_path", "pydantic_path",
           "parse_yaml", "read_yaml"]


class ConfigError(MopsError, ValueError):
    """One or more problems in a run file; each line of the message names file, line and key."""

    def __init__(self, problems: Sequence[str]):
        self.problems = list(problems)
        super().__init__("\n".join(self.problems))

    def __reduce__(self):  # as a worker process sends it back (the default would split the message into letters)
        return type(self), (self.problems,)


class Lines:
    """Line numbers of YAML nodes by key path, from the composed document ``root`` (None: an empty text)."""

    def __init__(self, root: yaml.Node | None):
        self.root = root

    def line(self, path: Sequence[str | int]) -> int:
        """Line (1-based) of the deepest node of ``path`` that exists in the file."""
        node, line = self.root, 1
        for key in path:
            if node is None:
                break
            line = node.start_mark.line + 1
            if isinstance(node, yaml.MappingNode):
                nxt = None
                for k, v in node.value:
                    if k.value == str(key):
                        nxt, line = v, k.start_mark.line + 1
                        break
                node = nxt
            elif isinstance(node, yaml.SequenceNode) and isinstance(key, int) and key < len(node.value):
                node = node.value[key]
                line = node.start_mark.line + 1
            else:
                break
        return line


class _UniqueKeys(yaml.constructor.SafeConstructor):
    """Refuses a key given twice in one mapping (plain YAML keeps the last)."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict:
        seen: dict[Any, int] = {}
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f"key {key!r} given twice (first on line {seen[key]})", key_node.start_mark)
            seen[key] = key_node.start_mark.line + 1
        return super().construct_mapping(node, deep=deep)


class UniqueKeyLoader(_UniqueKeys, yaml.SafeLoader):
    """A safe loader (PyYAML's own parser) that refuses a key given twice in one mapping."""


# libyaml's parser where PyYAML was built with it (the wheels are): the set-up files parse in a tenth of the
# time (0.04 s instead of 0.41 s for all of setups/), to the same nodes, marks and data (tests/test_yaml_parsing.py)
_FastUniqueKeyLoader = (type("_FastUniqueKeyLoader", (_UniqueKeys, yaml.CSafeLoader), {})
                        if getattr(yaml, "__with_libyaml__", False) else None)


def _parse(text: str, loader: type) -> tuple[Any, Lines]:
    parser = loader(text)
    try:
        root = parser.get_single_node()
        return (None if root is None else parser.construct_document(root)), Lines(root)
    finally:
        parser.dispose()


def parse_yaml(text: str) -> tuple[Any, Lines]:
    """The data of a YAML text and its line index, from one parse (keys given twice refused).

    Raises
    ------
    yaml.YAMLError
        As PyYAML's own parser reports it (its message quotes the line, with a caret under the place).
    """
    if _FastUniqueKeyLoader is not None:
        try:
            return _parse(text, _FastUniqueKeyLoader)
        except yaml.YAMLError:
            pass  # reported by the parser below, whose message shows where
    return _parse(text, UniqueKeyLoader)


def located(path: Path, lines: Lines, found: Sequence[tuple[Sequence[str | int], str]],
             origins: Origins | None = None) -> list[str]:
    """``file:line: key: message`` for each (key path, message), sorted by file and line, duplicates
    dropped; ``origins`` sends the entries that came from included files to the file and line they
    were written on (under their key path there)."""
    origins = origins or Origins(path, lines)
    rows = sorted({(*origins.locate(loc), msg) for loc, msg in found},
                  key=lambda r: (r[0] != str(path), r[0], r[1], r[2], r[3]))
    return [f"{file}:{line}: {key}: {msg}" for file, line, key, msg in rows]


@dataclass(frozen=True)
class Source:
    """Where an entry of the merged run file was written: the file, its lines and the key path there."""

    path: Path
    lines: Lines
    prefix: tuple[str | int, ...]


class Origins:
    """Key paths of the merged run file -> (file, line, key path) where they were written."""

    def __init__(self, path: Path, lines: Lines):
        self.main = Source(path, lines, ())
        self.entries: dict[tuple[str, str], Source] = {}  # (section, name) -> where the entry came from

    def source(self, section: str, name: str) -> Source:
        """Where entry ``name`` of ``section`` was written (this file unless it was included)."""
        return self.entries.get((section, name), Source(self.main.path, self.main.lines, (section, name)))

    def locate(self, loc: Sequence[str | int]) -> tuple[str, int, str]:
        """(file, line, key path in that file) of the key path ``loc`` of the merged run file."""
        if len(loc) >= 2 and (loc[0], loc[1]) in self.entries:
            src = self.entries[(str(loc[0]), str(loc[1]))]
            where = [*src.prefix, *loc[2:]]
        else:
            src, where = self.main, list(loc)
        return str(src.path), src.lines.line(where), key_path(where)


def key_path(path: Sequence[str | int]) -> str:
    """A key path as written in messages: ``steps[2].solver.method``."""
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out or "(top level)"


def pydantic_path(loc: Sequence[Any]) -> list[str | int]:
    """A pydantic error location as a key path, its union-branch tags (``list[float]``, ``Linspace``) dropped."""
    return [p for p in loc
            if isinstance(p, int) or not re.match(r"^(list|dict|function-|tuple|Linspace|literal)", str(p))]



def read_yaml(path: Path) -> tuple[str, Any, Lines]:
    """The text, parsed data and line index of a run file (ConfigError naming file and line)."""
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise ConfigError([f"{path}: cannot read the run file: {exc.strerror or exc}"]) from None
    if b"\0" in raw:
        raise ConfigError([f"{path}: a binary file (it holds NUL bytes), not a YAML run file"])
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise ConfigError([f"{path}:{line}: not UTF-8 text (byte {exc.start}: {exc.reason}); save the run file "
                           f"as UTF-8"]) from None
    try:
        data, lines = parse_yaml(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = mark.line + 1 if mark else 1
        raise ConfigError([f"{path}:{line}: YAML syntax error: {exc}"]) from None
    if not isinstance(data, dict):
        raise ConfigError([f"{path}:1: the run file must be a mapping with keys run, tunables, ..."])
    return text, data, lines
