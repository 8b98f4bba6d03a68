"""The run folder an assessment reads: its run file's ``assessment:`` block and its last completed step; the
assessment's error and progress lines."""

from __future__ import annotations

from pathlib import Path
from typing import TextIO

from mops.errors import MopsError
from mops.record.reader import RunFolder
from mops.runfile import AssessmentConfig, LoadedRun

__all__ = ["AssessError", "assessed", "say"]


class AssessError(MopsError, ValueError):
    """The assessment cannot run: no ``assessment:`` block, the run's own seed, no completed step."""


def assessed(run_dir: str | Path) -> tuple[RunFolder, LoadedRun, AssessmentConfig]:
    """The run folder, its run file as the run ran (:meth:`RunFolder.load`: the held values its steps recorded)
    and its ``assessment:`` block; AssessError where it has no block or no completed step."""
    folder = RunFolder(run_dir)
    loaded = folder.load()
    block = loaded.config.assessment
    if block is None:
        raise AssessError(f"{folder.path / 'run.yaml'} declares no assessment: block (docs/assess.md)")
    if not folder.steps:
        raise AssessError(f"{folder.path}: no completed step, no design to assess")
    return folder, loaded, block


def say(stream: TextIO | None, text: str) -> None:
    if stream is not None:
        print(f"assess: {text}", file=stream, flush=True)
