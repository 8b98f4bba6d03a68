"""Report files written atomically: a reader (a browser refreshing the live report) sees the old file or
the new one, never half of one."""

from __future__ import annotations

import io
import os
from pathlib import Path
from typing import Any

from mops.commands.report.style import PNG_DPI

__all__ = ["atomic_write", "save_png"]


def atomic_write(path: Path, data: str | bytes) -> Path:
    """Write ``path`` through a temporary file in the same folder and a rename: a reader (a browser
    refreshing the live report) sees the old file or the new one, never half of one."""
    tmp = path.with_name(f".{path.name}.tmp")
    if isinstance(data, bytes):
        tmp.write_bytes(data)
    else:
        tmp.write_text(data)
    os.replace(tmp, path)
    return path


def save_png(fig: Any, path: Path) -> None:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=PNG_DPI)
    atomic_write(path, buf.getvalue())
