"""An analysis for the Dask test whose first call kills its worker process (guarded by a marker file)."""

from __future__ import annotations

import os
from pathlib import Path


def point_or_die(tunables, case, *, marker: str):
    """The point (a, b); the very first call anywhere creates ``marker`` and exits its process."""
    path = Path(marker)
    if marker and not path.exists():
        path.write_text("died once\n")
        os._exit(1)
    return {"a": tunables["a"], "b": tunables["b"], "c": 0.0, "k": 1.0}
