"""Model cases: named parameter sets of the plant (thesis: p_k known, p_u uncertain, p_e environment)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

__all__ = ["Case"]


@dataclass(frozen=True)
class Case:
    """One model case: ``name`` (e.g. ``family[gain=0.5,delay_s=0.0]``) and its parameter values."""

    name: str
    params: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "params", MappingProxyType(dict(sorted(self.params.items()))))

    def __reduce__(self):  # mappingproxy does not pickle: rebuild from a plain dict
        return (Case, (self.name, dict(self.params)))
