"""The live report reads each evaluation of the record once, and shows what a fresh read of the record shows."""

from __future__ import annotations

import sqlite3

import mops.record.reader
from mops.record.reader import RunFolder
from mops.commands.report.live import LiveReport
from mops.commands.runner import run


def _copy_record(src, dst, keep: int | None = None) -> None:
    """Copy a record (sqlite's backup), keeping only its first ``keep`` evaluations when given."""
    with sqlite3.connect(src) as a, sqlite3.connect(dst) as b:
        a.backup(b)
        if keep is not None:
            b.execute("DELETE FROM evaluations WHERE id > ?", (keep,))
            b.execute("DELETE FROM steps")
    b.close()
    a.close()


def test_each_refresh_reads_only_the_evaluations_committed_since(toy_run, tmp_path, monkeypatch):
    done = tmp_path / "done"
    run(toy_run(), done, report=False, progress=None, live_report_every=None)
    total = len(RunFolder(done).evaluations)
    live = tmp_path / "live"
    live.mkdir()
    (live / "run.yaml").write_text((done / "run.yaml").read_text())
    _copy_record(done / "history.sqlite", live / "history.sqlite", keep=total // 3)

    read: list[int] = []
    full = mops.record.reader.read_history

    def counted(path, after_id=0):
        rows = full(path, after_id)
        read.append(len(rows))
        return rows

    monkeypatch.setattr(mops.record.reader, "read_history", counted)
    report = LiveReport(live, every_s=1.0)
    report.refresh()
    (live / "history.sqlite").unlink()
    _copy_record(done / "history.sqlite", live / "history.sqlite")  # the run went on and finished its steps
    report.refresh()
    assert read == [total // 3, total - total // 3]  # every evaluation read once
    monkeypatch.setattr(mops.record.reader, "read_history", full)
    fresh = RunFolder(live)
    assert report._folder.evaluations == fresh.evaluations and len(fresh.evaluations) == total
    assert [s.name for s in report._folder.steps] == [s.name for s in fresh.steps] == ["one", "two"]
    assert f"{total} evaluations recorded" in (live / "report" / "index.html").read_text()
