"""``hold:``: the tunables a run takes from other runs' recorded results, read when the run file loads.

A set-up's ``hold:`` entries hold in every step the set-up takes part in, a step's own after them (a later
entry wins for a name two entries give). A held name that is also a tunable of the run is refused: the
run's own value would reach the analyses instead. A result file is read once per load; its SHA-256 goes
with the values (:class:`mops.core.held.HeldSource`).
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

from mops.core.held import Held, HeldSource
from mops.runfile.schema import HoldConfig, RunConfig

__all__ = ["LAST", "held_per_step", "absolute_holds"]

LAST = "last"
"""``step:`` value naming the last recorded step of a result file."""

Problem = tuple[list, str]


class _Unreadable(ValueError):
    """A held result file that cannot be read, or has no such step; ``key`` is the hold entry's key at fault."""

    def __init__(self, key: str, message: str):
        self.key = key
        super().__init__(message)


def _read(path: Path, step: str) -> tuple[dict[str, float], HeldSource]:
    """The tunables of step ``step`` of the result file ``path`` and the source they came from."""
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise _Unreadable("from", f"cannot read the held result file {path}: {exc.strerror or exc}") from None
    try:
        steps = json.loads(raw)["steps"]
        names = [s["name"] for s in steps]
    except (ValueError, KeyError, TypeError):
        raise _Unreadable("from", f"{path} is not a result file of mops run (JSON with steps and their "
                                  "names)") from None
    if not steps:
        raise _Unreadable("from", f"{path} records no step")
    if step != LAST and step not in names:
        raise _Unreadable("step", f"{path} has no step {step!r} (its steps: {', '.join(names)}; or last)")
    chosen = steps[-1] if step == LAST else steps[names.index(step)]
    try:
        values = {str(k): float(v) for k, v in chosen["tunables"].items()}
    except (KeyError, AttributeError, TypeError, ValueError):
        raise _Unreadable("from", f"step {chosen['name']!r} of {path} records no tunables by name") from None
    return values, HeldSource(str(path), chosen["name"], hashlib.sha256(raw).hexdigest(), tuple(values))


def _entries(cfg: RunConfig, index: int) -> Iterator[tuple[list, HoldConfig]]:
    """(key path, entry) of every hold entry of step ``index``: its set-ups' in step order, then its own."""
    step = cfg.steps[index]
    for sname in dict.fromkeys(s for s in step.setups if s in cfg.setups):  # unknown ones: checks.py
        for j, entry in enumerate(cfg.setups[sname].hold):
            yield ["setups", sname, "hold", j], entry
    for j, entry in enumerate(step.hold):
        yield ["steps", index, "hold", j], entry


def held_per_step(cfg: RunConfig, folder: Path) -> tuple[list[Held], list[Problem]]:
    """The held tunables of each step of ``cfg`` (paths relative to ``folder``, the run file's) and the
    problems found: unreadable files, missing steps, held names that are tunables of the run."""
    read: dict[tuple[Path, str], tuple[dict[str, float], HeldSource] | _Unreadable] = {}
    held: list[Held] = []
    problems: list[Problem] = []
    reported: set[tuple[str, ...]] = set()
    for index in range(len(cfg.steps)):
        values: dict[str, float] = {}
        sources: dict[tuple[str, str], HeldSource] = {}
        for where, entry in _entries(cfg, index):
            path = (folder / entry.source).resolve()
            if (path, entry.step) not in read:
                try:
                    read[(path, entry.step)] = _read(path, entry.step)
                except _Unreadable as exc:
                    read[(path, entry.step)] = exc
            got = read[(path, entry.step)]
            if isinstance(got, _Unreadable):
                if tuple(map(str, where)) not in reported:
                    reported.add(tuple(map(str, where)))
                    problems.append(([*where, got.key], str(got)))
                continue
            file_values, source = got
            problems += _run_tunables(cfg, index, where, file_values, source, reported)
            values.update(file_values)
            sources[(source.path, source.step)] = source
        held.append(Held(values, tuple(sources.values())))
    return held, problems


def _run_tunables(cfg: RunConfig, index: int, where: list, values: Mapping[str, float], source: HeldSource,
                  reported: set[tuple[str, ...]]) -> list[Problem]:
    """The problem of a hold entry (at ``where``) that holds tunables of the run, once per entry."""
    step = cfg.steps[index]
    freed = {t for s in step.setups if s in cfg.setups for t in cfg.setups[s].tunables}
    both = [n for n in values if n in cfg.tunables]
    if not both or tuple(map(str, where)) in reported:
        return []
    reported.add(tuple(map(str, where)))
    free = [n for n in both if n in freed]
    held = f"{source.path} (step {source.step!r}) holds"
    if free:
        return [(where, f"{held} {', '.join(free)}, which step {step.name!r} frees: a tunable is held or tuned, "
                        "not both")]
    return [(where, f"{held} {', '.join(both)}, tunables of this run: the run's values, not the held ones, "
                    "would reach the analyses (hold only names the run does not declare under tunables:)")]


def absolute_holds(data: Mapping[str, Any], folder: Path) -> dict[str, Any]:
    """The merged run-file mapping with every ``hold:`` entry's ``from`` resolved against ``folder`` (what a
    run folder's ``run.yaml`` records, readable from anywhere)."""

    def entries(holds: Any) -> Any:
        if not isinstance(holds, list):
            return holds
        return [{**h, "from": str((folder / h["from"]).resolve())} if isinstance(h, dict) and isinstance(
            h.get("from"), str) else h for h in holds]

    out = dict(data)
    if isinstance(data.get("setups"), dict):
        out["setups"] = {n: {**s, "hold": entries(s["hold"])} if isinstance(s, dict) and "hold" in s else s
                         for n, s in data["setups"].items()}
    if isinstance(data.get("steps"), list):
        out["steps"] = [{**s, "hold": entries(s["hold"])} if isinstance(s, dict) and "hold" in s else s
                        for s in data["steps"]]
    return out
