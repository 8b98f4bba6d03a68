"""The docs stay true: every file the repository names exists in it, the run-file reference covers the
schema, and the data sheets list every model parameter the code declares."""

import json
import math
import re
from pathlib import Path

import pytest

from mops.runfile import json_schema

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
SKIP_DIRS = {".git", "runs", "site", "__pycache__", ".pytest_cache", ".ipynb_checkpoints", "build", ".hypothesis", "mutants"}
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


def _run_folders() -> set[str]:
    """The sub-folders of a run folder that docs/run-folder.md documents (``report``, ``assess``, ...):
    a path under one of them is a file a run writes."""
    return set(re.findall(r"`([\w-]+)/`", (DOCS / "run-folder.md").read_text()))


def _resolves(token: str, where: Path, paths: set[str]) -> bool:
    if token.startswith("/"):
        return False   # a path of this machine
    rel = token.removeprefix("./")
    near = (where.parent / rel).resolve()
    if token.startswith("../"):   # a relative link between pages: it must stay in the repository
        return near.is_relative_to(ROOT) and near.relative_to(ROOT).as_posix() in paths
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
    if where == ROOT / "mkdocs.yml":
        where = DOCS / where.name   # the site's navigation names pages relative to docs/
    run_folders = _run_folders()
    for m in TOKEN.finditer(text):
        token, section = m.group(1), m.group(2)
        name = token.rsplit("/", 1)[-1]
        literal = where.suffix == ".py" and (f'"{token}"' in text or f"'{token}'" in text)  # a file the code writes
        in_run = token.split("/")[0] in run_folders and token.count("/") == 1   # e.g. assess/limits.md
        if name in PLACEHOLDERS or token in generated or name in generated or literal or in_run:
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


def _json(path: str) -> dict:
    return json.loads((ROOT / path).read_text())


def _step(path: str, step: int | str) -> dict:
    steps = _json(path)["steps"]
    return steps[step] if isinstance(step, int) else next(s for s in steps if s["name"] == step)


def _tuned(path: str) -> dict:
    return _json(path)["designs"]["tuned"]


def _extreme(path: str, key: str, pick) -> float:
    return pick(c["value"] for c in _tuned(path)["criteria"] if c["key"] == key)


def _criterion(path: str, key: str, case: str, field: str = "value") -> float:
    return next(c[field] for c in _tuned(path)["criteria"] if c["key"] == key and c["case"] == case)


FLUTTER, FLUTTER_BASE = "setups/regress/flutter_damping.result.json", "setups/regress/flutter_damping.baseline.json"
SCA, SCA_BASE = "setups/results/sca_lateral.result.json", "setups/regress/sca_lateral.baseline.json"
AUTOLAND = "setups/results/autoland.result.json"
# (page, the text as the page states it with {} for the number, the committed file, the number from it)
CLAIMS = [
    ("README.md", "The committed design reaches min-max **{:.3f}**", FLUTTER, lambda p: _step(p, -1)["minmax"]),
    ("README.md", "worst damping **{:.3f}**", FLUTTER_BASE, lambda p: _extreme(p, "flutter.DAMP", min)),
    ("README.md", "largest real part **{:.3f} rad/s**", FLUTTER_BASE, lambda p: _extreme(p, "flutter.SIGMA", max)),
    ("README.md", "oscillatory modulus **{:.2f} rad/s**", FLUTTER_BASE, lambda p: _extreme(p, "flutter.OMEGA", max)),
    *[("README.md", f"| `setups/{run}.yaml` | {{:.{digits}f}}", f"setups/regress/{run}.baseline.json",
       lambda p: next(iter(_json(p)["designs"].values()))["minmax"])
      for run, digits in [("flutter_damping", 3), ("example", 3), ("sca_lateral", 3), ("sca_longitudinal", 4),
                          ("tecs", 3), ("glideslope", 3), ("flare", 3), ("autoland", 3)]],
    ("docs/flutter.md", "`nominal_mass` ends at\nmin-max **{:.3f}**", FLUTTER, lambda p: _step(p, "nominal_mass")["minmax"]),
    ("docs/flutter.md", "`fuel_mass` at **{:.3f}**", FLUTTER, lambda p: _step(p, "fuel_mass")["minmax"]),
    ("docs/flutter.md", "k_h = {:.3f} rad/m", FLUTTER, lambda p: _step(p, -1)["tunables"]["k_h"]),
    ("docs/flutter.md", "k_theta = {:.2f} rad/rad", FLUTTER, lambda p: _step(p, -1)["tunables"]["k_theta"]),
    ("docs/flutter.md", "k_hdot = {:.4f} rad s/m", FLUTTER, lambda p: _step(p, -1)["tunables"]["k_hdot"]),
    ("docs/flutter.md", "k_thetadot = {:.3f} rad s/rad", FLUTTER, lambda p: _step(p, -1)["tunables"]["k_thetadot"]),
    ("docs/flutter.md", "worst damping is\n**{:.3f}**", FLUTTER_BASE, lambda p: _extreme(p, "flutter.DAMP", min)),
    ("docs/flutter.md", "largest real part **{:.3f} rad/s**", FLUTTER_BASE, lambda p: _extreme(p, "flutter.SIGMA", max)),
    ("docs/flutter.md", "modulus **{:.2f} rad/s**", FLUTTER_BASE, lambda p: _extreme(p, "flutter.OMEGA", max)),
    ("docs/sca.md", "min-max **{:.3f}**\n(`setups/results/sca_lateral.result.json`)", SCA, lambda p: _step(p, "controller3")["minmax"]),
    ("docs/sca.md", "re-evaluates at **{:.3f}**", SCA_BASE, lambda p: _tuned(p)["minmax"]),
    ("docs/sca.md", "phrt {:.2f} s on the\nnominal case", SCA_BASE, lambda p: _criterion(p, "sca.phrt", "nominal")),
    ("docs/sca.md", "nominal case ({:.2f}, an inequality)", SCA_BASE, lambda p: _criterion(p, "sca.phrt", "nominal", "scaled")),
    ("docs/sca.md", "pmada {:.1f} deg (0.87)", SCA_BASE, lambda p: _criterion(p, "sca.pmada", "worst3")),
    ("docs/sca.md", "pher {:.2f} deg in worst2", SCA_BASE, lambda p: math.degrees(_criterion(p, "sca.pher", "worst2"))),
    ("docs/sca.md", "worst\ndamping {:.2f}.", SCA_BASE, lambda p: _extreme(p, "sca.damp", min)),
    ("docs/sca.md", "ends at **{:.3f}**", SCA, lambda p: _step(p, "controller2")["minmax"]),
    ("docs/sca.md", "ends at **{:.4f}** on its case", SCA, lambda p: _step(p, "controller1")["minmax"]),
    ("docs/sca.md", "min-max **{:.4f}** on three loading cases", "setups/results/sca_longitudinal.result.json",
     lambda p: _step(p, -1)["minmax"]),
    ("docs/autoland-results.md", "(min-max {:.3f} on the 400 landings", AUTOLAND, lambda p: _step(p, -1)["minmax"]),
    ("docs/autoland-results.md", "feasible; {:.3f}\nre-evaluated", "setups/regress/autoland.baseline.json", lambda p: _tuned(p)["minmax"]),
    ("docs/autoland-results.md", "reaches **min-max {:.2f}**", "setups/results/tecs.result.json", lambda p: _step(p, -1)["minmax"]),
    ("docs/autoland-results.md", "min-max {:.2f} (limHTP60", "setups/regress/flare.result.json", lambda p: _step(p, -1)["minmax"]),
]


@pytest.mark.parametrize("page, text, path, number", CLAIMS, ids=[f"{c[0]}:{c[1][:24]}" for c in CLAIMS])
def test_stated_number_matches_the_committed_result(page, text, path, number):
    stated = text.format(number(path))
    assert stated in (ROOT / page).read_text(), f"{page} should state {stated!r} ({path})"


def test_autoland_step_table_matches_the_committed_run():
    """Each step row of docs/autoland-results.md: its evaluations and its result's min-max, to the digits shown."""
    page = (DOCS / "autoland-results.md").read_text()
    for step in _json(AUTOLAND)["steps"]:
        row = re.search(rf"^\| {step['name']}\b.*$", page, re.M)
        assert row, f"docs/autoland-results.md has no row for step {step['name']}"
        cells = [c.strip() for c in row.group(0).strip("|").split("|")]
        assert int(cells[3]) == step["nfev"], f"{step['name']}: {cells[3]} evaluations, the run made {step['nfev']}"
        shown = re.search(r"-> \**([0-9.]+)", cells[5]).group(1)
        digits = len(shown.split(".")[1])
        assert float(shown) == round(step["minmax"], digits), f"{step['name']}: {shown}, the run: {step['minmax']}"


def test_the_claim_check_fails_on_a_changed_number():
    page, text, path, number = CLAIMS[0]
    assert text.format(number(path) + 0.01) not in (ROOT / page).read_text()
