"""The docs stay true: every file the repository names exists in it, the run-file reference covers the
schema, and the data sheets list every model parameter the code declares."""

import json
import re
from pathlib import Path

import pytest

from mops.config import json_schema

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
SKIP_DIRS = {".git", "runs", "__pycache__", ".pytest_cache", ".ipynb_checkpoints", "build", ".hypothesis"}
SCANNED = {".py", ".yaml", ".yml", ".ipynb", ".md"}
TOKEN = re.compile(r"(?<![\w*/.-])((?:\.\./|/)?[\w./-]*\w\.(?:md|py|yaml|ipynb))\b(?:,? [Ss]ec\. ?(\d+))?")
PLACEHOLDERS = {"FILE.yaml", "SUITE.yaml", "APP.yaml"}  # names standing for the reader's own files


def _files() -> list[Path]:
    return sorted(p for p in ROOT.rglob("*") if p.is_file() and p.suffix in SCANNED
                  and not SKIP_DIRS & set(p.relative_to(ROOT).parts) and not p.name.endswith(".egg-info"))


def _generated() -> set[str]:
    """File names a run writes, as docs/run-folder.md documents them (not files of the repository)."""
    text = (DOCS / "run-folder.md").read_text()
    return set(re.findall(r"`([\w.-]+\.(?:md|yaml|py|ipynb))`", text))


def _resolves(token: str, where: Path, paths: set[str]) -> bool:
    if token.startswith(("/", "../")):
        return False   # a path outside the repository, or of this machine
    rel = token.removeprefix("./")
    near = (where.parent / rel).resolve()
    if rel in paths or (near.is_relative_to(ROOT) and near.relative_to(ROOT).as_posix() in paths):
        return True
    return "/" not in rel and any(p.endswith("/" + rel) for p in paths)


def _has_section(page: Path, number: str) -> bool:
    return re.search(rf"^#+ {number}[. ]", page.read_text(), re.M) is not None


def _paths() -> set[str]:
    return {p.relative_to(ROOT).as_posix() for p in ROOT.rglob("*")
            if p.is_file() and not SKIP_DIRS & set(p.relative_to(ROOT).parts)}


def _dangling(text: str, where: Path, paths: set[str], generated: set[str]) -> list[str]:
    """The file references in ``text`` (of the file ``where``) that do not resolve, as ``line: token``."""
    bad = []
    for m in TOKEN.finditer(text):
        token, section = m.group(1), m.group(2)
        name = token.rsplit("/", 1)[-1]
        literal = where.suffix == ".py" and (f'"{token}"' in text or f"'{token}'" in text)  # a file the code writes
        if name in PLACEHOLDERS or token in generated or literal:
            continue
        at = f"{text.count(chr(10), 0, m.start()) + 1}: {m.group(0)}"
        if not _resolves(token, where, paths):
            bad.append(at)
        elif section is not None:
            target = token if token in paths else next(p for p in sorted(paths) if p.endswith("/" + token))
            if not _has_section(ROOT / target, section):
                bad.append(at + " (no such section)")
    return bad


def test_every_file_reference_resolves_in_the_repository():
    paths, generated = _paths(), _generated()
    bad = [f"{f.relative_to(ROOT)}:{b}" for f in _files()
           for b in _dangling(f.read_text(errors="replace"), f, paths, generated)]
    assert not bad, f"{len(bad)} references to files that are not in the repository:\n" + "\n".join(bad)


def test_the_checker_finds_dangling_references():
    """The check itself: a path outside the repository, a missing page and a missing section fail."""
    md = ".md"   # spelt apart, so that this file's own text holds no dangling reference
    text = (f'"""See ../shared/DESIGN{md}, docs/nosuch{md} and docs/models/rcam{md} sec. 9;\n'
            f'docs/models/rcam{md} sec. 6, flutter_figures.py and docs/regress{md} are fine."""\n')
    bad = _dangling(text, ROOT / "tests" / "probe.py", _paths(), _generated())
    assert bad == [f"1: ../shared/DESIGN{md}", f"1: docs/nosuch{md}", f"1: docs/models/rcam{md} sec. 9 (no such section)"]


def test_run_file_reference_covers_the_schema():
    schema = json_schema()
    assert json.loads((DOCS / "run-file.schema.json").read_text()) == schema, \
        "docs/run-file.schema.json is stale: regenerate it with `mops schema > docs/run-file.schema.json`"
    page = (DOCS / "run-file.md").read_text()
    keys = set(schema["properties"]) | {k for d in schema["$defs"].values() for k in d.get("properties", {})}
    missing = sorted(k for k in keys if f"`{k}`" not in page)
    assert not missing, f"docs/run-file.md does not document {missing}"


@pytest.mark.parametrize("module, name, page", [
    ("models.rcam.airframe", "AIRFRAME_PARAMETERS", "models/rcam.md"),
    ("models.rcam.aerodynamics", "AERO_PARAMETERS", "models/rcam.md"),
    ("models.environment.atmosphere", "ATMOSPHERE_PARAMETERS", "models/rcam.md"),
    ("models.rcam.actuators", "ACTUATOR_PARAMETERS", "models/rcam.md"),
    ("models.sensors", "SENSOR_PARAMETERS", "models/autoland.md"),
    ("models.environment.ils", "ILS_PARAMETERS", "models/autoland.md"),
    ("models.environment.wind", "WIND_PARAMETERS", "models/autoland.md"),
    ("models.environment.runway", "RUNWAY_PARAMETERS", "models/autoland.md"),
    ("models.environment.radio_altimeter", "RADIO_ALTIMETER_PARAMETERS", "models/autoland.md"),
    ("models.environment.turbulence", "TURBULENCE_PARAMETERS", "models/autoland.md"),
    ("models.scenarios.landing", "APPROACH_PARAMETERS", "models/autoland.md"),
    ("models.rcam.autopilot_standin", "PARAMETERS", "models/autoland.md"),
    ("models.laws.tecs", "PARAMETERS", "models/autoland.md"),
    ("models.laws.glideslope", "PARAMETERS", "models/autoland.md"),
    ("models.laws.flare", "PARAMETERS", "models/autoland.md"),
    ("models.laws.localiser", "PARAMETERS", "models/autoland.md"),
    ("models.laws.autoland", "STEP_PARAMETERS", "models/autoland.md"),
    ("models.flutter.section", "PARAMETERS", "models/flutter.md"),
])
def test_data_sheets_list_every_declared_parameter(module, name, page):
    import importlib

    params = getattr(importlib.import_module(module), name)
    text = (DOCS / page).read_text()
    rows: dict[str, list[float]] = {}   # name -> the numbers in the second column of its table rows
    for m in re.finditer(r"^\| `(\w+)` \| ([-+0-9.e]+) \|", text, re.M):
        rows.setdefault(m.group(1), []).append(float(m.group(2)))
    for p in params:
        assert p.name in rows, f"docs/{page} lacks parameter {p.name} of {module}.{name}"
        assert any(v == pytest.approx(p.nominal, rel=1e-5, abs=1e-12) for v in rows[p.name]), \
            f"docs/{page}: {p.name} is {rows[p.name]}, the code says {p.nominal}"


def test_monte_carlo_sheet_lists_every_distribution():
    from models.scenarios.landing import AUTOLAND_MONTE_CARLO

    text = (DOCS / "models" / "autoland.md").read_text()
    for name, dist in AUTOLAND_MONTE_CARLO.items():
        assert f"| `{name}` | {dist!r} |" in text, f"docs/models/autoland.md: {name} is not {dist!r}"
