"""The engine's own errors: one base class, :class:`MopsError`, and the exit codes of ``mops run``.

Config, record, registry and solver errors derive from :class:`MopsError` (and, where a caller may
already catch them so, from the matching built-in type). Model errors keep their own classes in
``models/``; plug-ins declare the error types the command line reports as bad input through
:func:`mops.registry.register_error`.

Exit codes of the ``mops`` command (README, "Exit codes"):

* 0 - every step ended feasible with no failed criterion;
* 1 - the run completed, but a step ended infeasible (unless marked ``must_meet: false``) or with failed
  criteria (the last line says which);
* 2 - bad input or a refused run: run file, command line, run folder, record, plug-in, start point;
* 130 / 143 - interrupted by SIGINT / SIGTERM (evaluations so far kept; ``--resume`` continues).
"""

from __future__ import annotations

__all__ = [
    "MopsError",
    "RunFolderError",
    "RunFolderLocked",
    "NameNotFound",
    "NoSuchStep",
    "NotARunFolder",
    "StartPointFailure",
    "Interrupted",
    "EXIT_OK",
    "EXIT_UNMET",
    "EXIT_ERROR",
]

EXIT_OK = 0
EXIT_UNMET = 1
EXIT_ERROR = 2


class MopsError(Exception):
    """Base class of the engine's own errors (the CLI prints them in one line, exit code 2)."""


class RunFolderError(MopsError):
    """The run folder cannot be used: it holds another run, or the file system refused (``--out``)."""


class RunFolderLocked(RunFolderError):
    """Another live process holds the run folder's lock."""


class NameNotFound(MopsError, KeyError):
    """A lookup by name found nothing (a ``KeyError`` too); shown as its message is written, unquoted."""

    def __str__(self) -> str:  # KeyError quotes its argument
        return str(self.args[0]) if self.args else ""


class NoSuchStep(NameNotFound):
    """A step the run folder has not completed was asked for."""


class NotARunFolder(MopsError, FileNotFoundError):
    """A folder that does not exist, or holds neither ``result.json`` nor ``history.sqlite`` (a
    ``FileNotFoundError`` too)."""


class StartPointFailure(MopsError):
    """An analysis or criterion failed on every case at a step's start point: nothing to optimise from.

    ``detail`` carries the first failure's text with its traceback (printed by the CLI).
    """

    def __init__(self, message: str, detail: str):
        super().__init__(message)
        self.detail = detail

    def __reduce__(self):  # as a worker process sends it back
        return type(self), (str(self), self.detail)


class Interrupted(BaseException):
    """SIGINT or SIGTERM received during a run; ``signum`` is the signal. A ``BaseException`` (like
    ``KeyboardInterrupt``) so that the engine's handlers of analysis failures do not take it."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum

    @property
    def exit_code(self) -> int:
        """128 + the signal number: 130 for SIGINT, 143 for SIGTERM."""
        return 128 + self.signum
