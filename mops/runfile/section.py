"""The base of every run-file section model: unknown keys refused, values frozen."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict

__all__ = ["Section"]


class Section(BaseModel):
    """A section of the run file: unknown keys refused (named in the error), values frozen."""

    model_config = ConfigDict(extra="forbid", frozen=True)
