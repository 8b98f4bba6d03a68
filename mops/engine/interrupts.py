"""SIGINT and SIGTERM during a run: stop cleanly, keep what was committed, say how to resume.

While :func:`interruptible` is active, both signals raise :class:`~mops.errors.Interrupted` in the
main thread (the record commits each evaluation as it completes, so what was finished is kept and
the step is not marked done). NOMAD installs its own SIGINT handler while it runs (and leaves it
installed): there a SIGINT stops NOMAD after the current evaluation and the step returns with
NOMAD's stop reason "Ctrl-C". So SIGTERM is passed on as a SIGINT to this process (NOMAD stops the
same way, or, outside NOMAD, the handler here raises), and :meth:`Guard.check` turns a solver's
return after an interrupt into :class:`~mops.errors.Interrupted`.

A Ctrl-C sent to the whole process group also reaches the worker processes of a parallel batch:
they ignore both signals from their first task on (:func:`ignore_in_worker`), but one that is still
starting dies, and its batch fails. So the evaluations of a batch during which a signal came are not
recorded (:func:`signals_held`; inside NOMAD the signal is noted there and handed on to NOMAD's
handler after the batch): a resumed run computes them afresh, as an uninterrupted run did. A Dask
cluster the run started itself loses its workers and their nannies to the same Ctrl-C and would never
return the batch: the wait for a batch (:func:`abandon_on_signal`) is given up at the first signal.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import signal
import threading
from collections.abc import Iterator
from types import FrameType
from typing import Any

from mops.errors import Interrupted

__all__ = ["Guard", "interruptible", "signals_held", "batch_interrupted", "ignore_in_worker", "NOMAD_INTERRUPT",
           "BatchAbandoned", "abandon_on_signal"]

NOMAD_INTERRUPT = "Ctrl-C"  # NOMAD's stop reason after it caught SIGINT
_SIGNALS = (signal.SIGINT, signal.SIGTERM)
_python_sigint: int | None = None  # address of Python's C-level signal handler, once known


class BatchAbandoned(BaseException):
    """Raised in the wait for a parallel batch (:func:`abandon_on_signal`) when a SIGINT came inside
    NOMAD: the batch's results would not be recorded, and its workers may be gone."""


class _Abort(BaseException):
    """Carries an error of the run's own machinery (the record cannot be written) through the solvers'
    handlers of evaluation failures, which take every ``Exception``."""


class Guard:
    """The interrupt state of one run: ``received`` is the first signal number, or None; ``error`` an
    error that stopped the run from inside a solver (:meth:`abort`)."""

    def __init__(self) -> None:
        self.received: int | None = None
        self.error: BaseException | None = None
        self._saved: dict[int, Any] = {}

    def abort(self, error: BaseException) -> None:
        """Stop the solver because of ``error`` (raised again by :meth:`check` or :meth:`reraise`):
        inside NOMAD, whose callbacks swallow exceptions, by its own SIGINT handler; elsewhere by
        raising through the solver."""
        self.error = error
        foreign = _c_handler(signal.SIGINT)
        if foreign is not None and _python_sigint is not None and foreign != _python_sigint:
            _HANDLER_PTR(foreign)(signal.SIGINT)
            return
        raise _Abort from error

    @contextlib.contextmanager
    def reraise(self) -> Iterator[None]:
        """Around a solver run: an :meth:`abort` comes out as its error."""
        try:
            yield
        except _Abort:
            assert self.error is not None
            raise self.error from None

    def _handler(self, signum: int, frame: FrameType | None) -> None:
        if signum == signal.SIGINT and self.received is None and self._saved.get(signal.SIGINT) is signal.SIG_IGN:
            return  # started with SIGINT ignored (a background job): only a SIGTERM stops the run
        if self.received is None:
            self.received = signum
        if signum == signal.SIGTERM:
            os.kill(os.getpid(), signal.SIGINT)  # stops NOMAD if it runs; else comes back here as SIGINT
            return
        raise Interrupted(self.received)

    def holds(self) -> bool:
        """Whether a signal came, here or during a parallel batch, or the run aborted (then evaluations
        are not recorded)."""
        if self.received is None and _batch_signal is not None:
            self.received = _batch_signal
        return self.received is not None or self.error is not None

    def install(self) -> None:
        """(Re)install the handlers; again after each solver run (NOMAD leaves its own behind)."""
        global _batch_signal, _python_sigint
        if not self._saved:
            _batch_signal = None
        for s in _SIGNALS:
            previous = signal.signal(s, self._handler)
            self._saved.setdefault(s, previous)
        _python_sigint = _c_handler(signal.SIGINT)

    def restore(self) -> None:
        """Put back the handlers found at the first :meth:`install`."""
        for s, previous in self._saved.items():
            signal.signal(s, previous)
        self._saved.clear()

    def check(self, message: str = "") -> None:
        """Raise the error of an :meth:`abort`, or :class:`Interrupted` if a signal came or a solver's
        ``message`` says NOMAD stopped on SIGINT; reinstall the handlers."""
        self.install()
        if self.error is not None:
            raise self.error
        if not self.holds() and NOMAD_INTERRUPT in message:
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


_batch_signal: int | None = None  # a signal that came during a parallel batch (its results are not kept)
_HANDLER_PTR = ctypes.CFUNCTYPE(None, ctypes.c_int)


def _c_handler(signum: int) -> int | None:
    """The address of the C-level handler of ``signum`` now installed (``sigaction`` query), or None
    where libc cannot be asked. NOMAD's handler is invisible to :func:`signal.getsignal`."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
    except OSError:
        return None
    buf = ctypes.create_string_buffer(512)  # larger than any struct sigaction; the handler comes first
    if libc.sigaction(signum, None, buf) != 0:
        return None
    return ctypes.c_void_p.from_buffer(buf).value


_noted_in_batch = False
_abandonable = False  # inside abandon_on_signal: the first noted signal gives the batch up


@contextlib.contextmanager
def abandon_on_signal() -> Iterator[None]:
    """Around the wait for a parallel batch inside :func:`signals_held`: a SIGINT noted meanwhile raises
    :class:`BatchAbandoned` there (catch it around this block)."""
    global _abandonable
    _abandonable = True
    try:
        yield
    finally:
        _abandonable = False


def _note_batch_signal(signum: int, frame: FrameType | None) -> None:
    """The first SIGINT in a batch inside NOMAD is noted (the batch ends, NOMAD is told) and, while the batch
    is awaited (:func:`abandon_on_signal`), gives the wait up; a second one abandons a batch that does
    not return (its workers died) and ends the process at once: every
    evaluation was committed as it completed, and an exception cannot pass through NOMAD's callback
    (PyNomad swallows it, or crashes)."""
    global _batch_signal, _noted_in_batch, _abandonable
    if _batch_signal is None:
        _batch_signal = signum
    if _noted_in_batch:
        os.write(2, b"\nmops: interrupted by SIGINT, a parallel batch that did not return abandoned; the evaluations "
                    b"finished so far are kept; continue with mops run ... --resume\n")
        os._exit(128 + _batch_signal)
    _noted_in_batch = True
    if _abandonable:
        _abandonable = False
        raise BatchAbandoned


@contextlib.contextmanager
def signals_held() -> Iterator[None]:
    """A parallel batch: a SIGINT that comes meanwhile is noted (:func:`batch_interrupted`), so that
    the batch's results, which may hold failures of workers that the same Ctrl-C reached, are not
    recorded. Where a solver's own SIGINT handler (NOMAD's) is installed, the signal is noted here and
    handed to that handler once, at the end of the batch (the solver then stops as it would have)."""
    foreign = _c_handler(signal.SIGINT) if _python_sigint is not None else None
    if foreign is None or foreign == _python_sigint or threading.current_thread() is not threading.main_thread():
        yield
        return
    global _noted_in_batch
    before, _noted_in_batch = _batch_signal, False
    signal.signal(signal.SIGINT, _note_batch_signal)
    try:
        yield
    finally:
        libc = ctypes.CDLL(None)
        libc.signal.restype, libc.signal.argtypes = ctypes.c_void_p, [ctypes.c_int, ctypes.c_void_p]
        libc.signal(signal.SIGINT, foreign)  # the solver's handler back in place
        if before is None and _batch_signal is not None:
            _HANDLER_PTR(foreign)(signal.SIGINT)  # told of the interrupt (NOMAD ends the run on a second)


def batch_interrupted() -> int | None:
    """The signal that came during a parallel batch of this run, or None."""
    return _batch_signal


def ignore_in_worker() -> None:
    """In a worker process: ignore SIGINT and SIGTERM (the parent stops the run; a Ctrl-C sent to the
    process group must not kill an analysis half way). Called at the start of each remote task; a
    no-op outside the main thread (Dask runs tasks in threads of its worker processes)."""
    if threading.current_thread() is not threading.main_thread():
        return
    if signal.getsignal(signal.SIGINT) is not signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
