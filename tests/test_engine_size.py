"""The engine's size rules (docs/architecture.md, "Layers"): no module of ``mops/`` over 400 lines, no line
of it over 120 characters (a module that outgrows them has more than one job and is split)."""

from __future__ import annotations

from pathlib import Path

ENGINE = Path(__file__).resolve().parents[1] / "mops"
MAX_LINES = 400
MAX_WIDTH = 120


def long_modules(folder: Path, max_lines: int = MAX_LINES) -> dict[str, int]:
    """Modules of ``folder`` over ``max_lines`` lines, by path relative to it, with their line count."""
    counts = {p.relative_to(folder).as_posix(): len(p.read_text().splitlines()) for p in sorted(folder.rglob("*.py"))}
    return {name: n for name, n in counts.items() if n > max_lines}


def wide_lines(folder: Path, max_width: int = MAX_WIDTH) -> list[str]:
    """``path:line (width)`` of every line of ``folder``'s modules over ``max_width`` characters."""
    return [f"{p.relative_to(folder).as_posix()}:{i} ({len(line)})"
            for p in sorted(folder.rglob("*.py")) for i, line in enumerate(p.read_text().splitlines(), 1)
            if len(line) > max_width]


def test_no_engine_module_over_400_lines():
    assert not long_modules(ENGINE), f"modules of mops/ over {MAX_LINES} lines: {long_modules(ENGINE)}"


def test_no_engine_line_over_120_characters():
    assert not wide_lines(ENGINE), f"lines of mops/ over {MAX_WIDTH} characters: {wide_lines(ENGINE)}"


def test_the_checks_see_a_long_module_and_a_wide_line(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "big.py").write_text("x = 1\n" * (MAX_LINES + 1))
    (tmp_path / "small.py").write_text("x = 1\n" * (MAX_LINES - 1) + "y = '" + "a" * (MAX_WIDTH - 5) + "'\n")
    assert long_modules(tmp_path) == {"sub/big.py": MAX_LINES + 1}
    assert wide_lines(tmp_path) == [f"small.py:{MAX_LINES} ({MAX_WIDTH + 1})"]
