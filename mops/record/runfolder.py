"""The run folder: one process at a time (a lock), and nothing destroyed (numbered generations).

A run folder holds the record of one run: ``run.yaml``, ``run.sha256``, ``history.sqlite`` (with its
WAL files), ``result.json`` and ``report/``. Rules (README, "Resume and force"):

* ``mops run`` into a folder with a record is refused unless ``--resume`` or ``--force``;
* a record of another run (another ``run:`` name) is refused, even with ``--force``;
* ``--force`` without ``--resume`` moves the record into ``generations/<n>/`` (n = 1, 2, ...) and
  starts afresh; ``--resume --force`` with a changed run file copies the record into a generation and
  continues the live one (steps whose definition changed are re-run, see :mod:`mops.commands.runner`);
* the lock file ``run.lock`` is held (``flock``) for the whole run: a second process is refused at
  once, naming the holder; the operating system releases the lock of a dead process, so the next run
  takes it over.
"""

from __future__ import annotations

import fcntl
import os
import shutil
import sqlite3
from pathlib import Path
from typing import IO

from mops.errors import RunFolderError, RunFolderLocked

__all__ = ["LockedRunFolder", "RunFolderExists", "RecordMismatch", "RECORD_FILES", "read_meta"]

# what a generation keeps: the record of one run, WAL files with their database
RECORD_FILES = ("history.sqlite", "history.sqlite-wal", "history.sqlite-shm", "result.json", "report",
                "run.yaml", "run.sha256")
LOCK = "run.lock"
GENERATIONS = "generations"


class RunFolderExists(RunFolderError, FileExistsError):
    """The output folder already holds a record and neither resume nor force was asked for."""


class RecordMismatch(RunFolderError):
    """The record belongs to another version of the run file and ``force`` was not given, or it was
    written with another record schema."""


def read_meta(db_path: Path) -> dict[str, str]:
    """The ``meta`` table of a record (empty if the file has none); RunFolderError if unreadable."""
    try:
        db = sqlite3.connect(f"file:{db_path}?mode=ro", uri=True)
        try:
            return dict(db.execute("SELECT key, value FROM meta"))
        finally:
            db.close()
    except sqlite3.OperationalError as exc:
        if "no such table" in str(exc):
            return {}
        raise RunFolderError(f"{db_path}: cannot read the run record: {exc}") from None
    except sqlite3.DatabaseError as exc:
        raise RunFolderError(f"{db_path}: not a run record: {exc}") from None


class LockedRunFolder:
    """The folder ``out`` of one run, locked from :meth:`open` to :meth:`close`.

    ``option`` names the folder in messages (``--out`` on the command line).
    """

    def __init__(self, out: Path, option: str = "--out"):
        self.out = Path(out)
        self.option = option
        self._lock: IO[str] | None = None

    def _os_error(self, exc: OSError, doing: str) -> RunFolderError:
        return RunFolderError(f"{self.option} {self.out}: cannot {doing}: {exc.strerror or exc}")

    def open(self) -> None:
        """Create the folder if needed and take its lock (RunFolderLocked if a live process holds it)."""
        try:
            self.out.mkdir(parents=True, exist_ok=True)
            handle = open(self.out / LOCK, "a+")  # noqa: SIM115 - held open for the whole run
        except OSError as exc:
            raise self._os_error(exc, "create the run folder") from None
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.seek(0)
            holder = handle.read().strip() or "another process"
            handle.close()
            raise RunFolderLocked(f"{self.out} is in use by {holder}; wait for it to end or use another "
                                  f"{self.option}") from None
        handle.seek(0)
        handle.truncate()
        handle.write(f"process {os.getpid()} on {os.uname().nodename}\n")
        handle.flush()
        self._lock = handle

    def close(self) -> None:
        """Release the lock (the lock file stays; the next run takes it over)."""
        if self._lock is not None:
            fcntl.flock(self._lock, fcntl.LOCK_UN)
            self._lock.close()
            self._lock = None

    def __enter__(self) -> LockedRunFolder:
        self.open()
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @property
    def history(self) -> Path:
        """The record's database."""
        return self.out / "history.sqlite"

    def has_record(self) -> bool:
        """Whether any file of a record is in the folder."""
        return any((self.out / name).exists() for name in RECORD_FILES)

    def generations(self) -> list[Path]:
        """The kept generations, oldest first."""
        root = self.out / GENERATIONS
        found = [p for p in root.iterdir() if p.is_dir() and p.name.isdigit()] if root.is_dir() else []
        return sorted(found, key=lambda p: int(p.name))

    def _new_generation(self) -> Path:
        have = self.generations()
        path = self.out / GENERATIONS / str(int(have[-1].name) + 1 if have else 1)
        path.mkdir(parents=True)
        return path

    def prepare(self, run: str, content: str, schema: str, *, resume: bool, force: bool) -> str:
        """Check the record against the run to start and make room for it.

        Returns what happens to the record: ``"new"`` (no record, or moved aside by ``force``),
        ``"same"`` (resume of the same run file) or ``"changed"`` (forced resume of a changed one,
        the old state copied into a generation first). ``content`` is the hash of the run file's
        parsed content (:func:`mops.record.recorder.content_hash`).
        """
        meta = read_meta(self.history) if self.history.exists() else {}
        if meta.get("run", run) != run:
            raise RunFolderError(f"{self.out} holds the record of run {meta['run']!r}, not {run!r}: a run file "
                                 f"with another run name goes into another {self.option} (--force keeps records "
                                 f"of one run only)")
        if not resume:
            if not self.has_record():
                return "new"
            if not force:
                raise RunFolderExists(f"{self.out} already holds a run record; use --resume to continue it, "
                                      f"--force to start afresh (the old record is kept in {GENERATIONS}/), "
                                      f"or another {self.option}")
            self._keep(move_history=True)
            return "new"
        if not meta:
            self._discard_partial()
            return "new"
        if meta.get("schema") != schema:
            raise RecordMismatch(f"{self.history}: written with record schema {meta.get('schema', '?')}, this "
                                 f"mops writes {schema}; --force without --resume starts afresh (the old record "
                                 f"is kept in {GENERATIONS}/)")
        if meta.get("content_sha256") == content:
            return "same"
        if not force:
            raise RecordMismatch(
                f"{self.history}: recorded for another version of the run file (content hash "
                f"{meta.get('content_sha256', '?')[:12]}, now {content[:12]}); use --force to resume anyway "
                f"(changed steps are re-run), or another {self.option} for a fresh run folder")
        self._keep(move_history=False)
        return "changed"

    def _discard_partial(self) -> None:
        """Resume without a record: files without a record (a result alone) are kept in a generation."""
        if self.has_record():
            self._keep(move_history=True)

    def _keep(self, *, move_history: bool) -> None:
        """Move the record into a new generation; with ``move_history=False`` the database is copied
        (a consistent snapshot by SQLite's backup) and stays in place for the resumed run."""
        try:
            gen = self._new_generation()
            for name in RECORD_FILES:
                src = self.out / name
                if name.startswith("history.sqlite") and not move_history:
                    if name == "history.sqlite":
                        _copy_database(src, gen / name)
                elif src.exists():
                    shutil.move(src, gen / name)
        except OSError as exc:
            raise self._os_error(exc, "keep the previous record") from None


def _copy_database(src: Path, dst: Path) -> None:
    source, target = sqlite3.connect(src), sqlite3.connect(dst)
    try:
        source.backup(target)
    finally:
        target.close()
        source.close()
