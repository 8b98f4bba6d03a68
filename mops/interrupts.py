"""SIGINT and SIGTERM during a run: stop cleanly, keep what was committed, say how to resume.

While :func:`interruptible` is active, both signals raise :class:`~mops.errors.Interrupted` in the
main thread (the record commits each evaluation as it completes, so what was finished is kept and
the step is not marked done). NOMAD installs its own SIGINT handler while it runs (and leaves it
installed): there a SIGINT stops NOMAD after the current evaluation and the step returns with
NOMAD's stop reason "Ctrl-C". So SIGTERM is passed on as a SIGINT to this process (NOMAD stops the
same way, or, outside NOMAD, the handler here raises), and :meth:`Guard.check` turns a solver's
return after an interrupt into :class:`~mops.errors.Interrupted`.
"""

from __future__ import annotations

import contextlib
import os
import signal
import threading
from collections.abc import Iterator
from types import FrameType
from typing import Any

from mops.errors import Interrupted

__all__ = ["Guard", "interruptible", "NOMAD_INTERRUPT"]

NOMAD_INTERRUPT = "Ctrl-C"  # NOMAD's stop reason after it caught SIGINT
_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Guard:
    """The interrupt state of one run: ``received`` is the first signal number, or None."""

    def __init__(self) -> None:
        self.received: int | None = None
        self._saved: dict[int, Any] = {}

    def _handler(self, signum: int, frame: FrameType | None) -> None:
        if self.received is None:
            self.received = signum
        if signum == signal.SIGTERM:
            os.kill(os.getpid(), signal.SIGINT)  # stops NOMAD if it runs; else comes back here as SIGINT
            return
        raise Interrupted(self.received)

    def install(self) -> None:
        """(Re)install the handlers; again after each solver run (NOMAD leaves its own behind)."""
        for s in _SIGNALS:
            previous = signal.signal(s, self._handler)
            self._saved.setdefault(s, previous)

    def restore(self) -> None:
        """Put back the handlers found at the first :meth:`install`."""
        for s, previous in self._saved.items():
            signal.signal(s, previous)
        self._saved.clear()

    def check(self, message: str = "") -> None:
        """Raise :class:`Interrupted` if a signal came, or if a solver's ``message`` says NOMAD
        stopped on SIGINT; reinstall the handlers."""
        self.install()
        if self.received is None and NOMAD_INTERRUPT in message:
            self.received = signal.SIGINT
        if self.received is not None:
            raise Interrupted(self.received)


@contextlib.contextmanager
def interruptible() -> Iterator[Guard]:
    """Handle SIGINT and SIGTERM as :class:`Interrupted` inside the block (main thread only; elsewhere
    the block runs with the handlers as they are)."""
    guard = Guard()
    if threading.current_thread() is not threading.main_thread():
        yield guard
        return
    guard.install()
    try:
        yield guard
    finally:
        guard.restore()
