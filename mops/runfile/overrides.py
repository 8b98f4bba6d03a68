"""``mops run FILE --set KEY=VALUE``: one value of a run file changed from the command line, without editing
the file (e.g. more starts for one step: ``--set steps.flare_100.solver.options.starts=4``).

KEY is a dotted path into the run file as its includes merge it; an entry of ``steps`` is named by the
step's ``name`` (or its index). VALUE is YAML (``4``, ``0.5``, ``pattern``, ``[a, b]``, ``{n: 100}``).
Mappings missing on the way are created; the changed file is validated as a whole, as if written so."""

from __future__ import annotations

import copy
from collections.abc import Sequence
from typing import Any

import yaml

from mops.runfile.yamltext import ConfigError, key_path, parse_yaml

__all__ = ["apply_overrides", "parse_override"]


def parse_override(text: str) -> tuple[list[str], Any]:
    """(key path, value) of one ``KEY=VALUE``; ConfigError naming the option when it is malformed."""
    key, sep, value = text.partition("=")
    parts = key.strip().split(".")
    if not sep or not all(p.strip() for p in parts):
        raise ConfigError([f"--set {text}: expected KEY=VALUE with a dotted KEY, e.g. "
                           f"steps.flare_100.solver.options.starts=4"])
    try:
        parsed, _ = parse_yaml(value)
    except yaml.YAMLError as exc:
        raise ConfigError([f"--set {text}: the value is not YAML: {exc}"]) from None
    return [p.strip() for p in parts], parsed


def apply_overrides(data: dict[str, Any], overrides: Sequence[str]) -> tuple[dict[str, Any], list[str]]:
    """``data`` (a merged run file's mapping, not changed) with every override applied in order, and the
    key path each one set as validation messages write it (``steps[6].solver.options.starts``)."""
    out = copy.deepcopy(data)
    paths = []
    for text in overrides:
        parts, value = parse_override(text)
        node: Any = out
        where: list[str | int] = []
        for i, part in enumerate(parts):
            last = i == len(parts) - 1
            if isinstance(node, list):
                index = _list_index(node, part, text, where)
                where.append(index)
                if last:
                    node[index] = value
                else:
                    node = node[index]
            elif isinstance(node, dict):
                where.append(part)
                if last:
                    node[part] = value
                else:
                    node = node.setdefault(part, {})
            else:
                raise ConfigError([f"--set {text}: {key_path(where)} is a {type(node).__name__}, not a mapping "
                                   f"or list, so it has no {part!r}"])
        paths.append(key_path(where))
    return out, paths


def _list_index(items: list, part: str, text: str, where: Sequence[str | int]) -> int:
    """The index of entry ``part`` of a list: an entry whose ``name`` is ``part``, or an index."""
    names = [e.get("name") for e in items if isinstance(e, dict)]
    if part in names:
        return names.index(part)
    if part.lstrip("-").isdigit() and -len(items) <= int(part) < len(items):
        return int(part) % len(items)
    known = ", ".join(str(n) for n in names if n is not None) or f"indices 0 to {len(items) - 1}"
    raise ConfigError([f"--set {text}: {key_path(where)} has no entry {part!r} ({known})"])
