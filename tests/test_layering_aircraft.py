"""Layering of the flight-control side of ``models/`` (docs/architecture.md "The aircraft model"):
the NDI generator, the laws, the sensors and the scenarios import no aircraft package, and the laws do
not import the scenarios (the arrows run laws -> scenarios -> set-ups). Every import counts, those
inside functions and relative ones included."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import models

MODELS = Path(models.__file__).parent
GENERIC = sorted([*(MODELS / "laws").rglob("*.py"), *(MODELS / "scenarios").rglob("*.py"),
                  MODELS / "ndi.py", MODELS / "sensors.py", *(MODELS / "aircraft").rglob("*.py")])
AIRCRAFT_PACKAGES = ("models.rcam", "models.jsbsim")


def imported_modules(source: str, package: str) -> set[str]:
    """Dotted names of every module ``source`` (a module of ``package``) imports, at any depth of its
    syntax tree (``from a import b`` counts as ``a`` and ``a.b``; relative imports resolved)."""
    names: set[str] = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")
                parent = parts[: len(parts) - node.level + 1]
                base = ".".join([*parent, base] if base else parent)
            names |= {base} | {f"{base}.{a.name}" for a in node.names}
    return names


def file_imports(path: Path) -> set[str]:
    """:func:`imported_modules` of a file of the ``models`` package."""
    return imported_modules(path.read_text(), ".".join(path.relative_to(MODELS.parent).parts[:-1]))


def _within(name: str, package: str) -> bool:
    return name == package or name.startswith(package + ".")


def test_the_generic_side_is_where_the_test_looks():
    names = {p.relative_to(MODELS).as_posix() for p in GENERIC}
    assert {"ndi.py", "sensors.py", "laws/sca.py", "laws/autoland.py", "scenarios/landing.py",
            "scenarios/level_flight.py", "aircraft/__init__.py"} <= names


@pytest.mark.parametrize("path", GENERIC, ids=lambda p: p.relative_to(MODELS).as_posix())
def test_no_aircraft_package_is_imported(path):
    bad = sorted(n for n in file_imports(path) if any(_within(n, pkg) for pkg in AIRCRAFT_PACKAGES))
    assert not bad, f"{path.relative_to(MODELS)} imports {bad}"


@pytest.mark.parametrize("path", sorted((MODELS / "laws").rglob("*.py")), ids=lambda p: p.name)
def test_the_laws_do_not_import_the_scenarios(path):
    bad = sorted(n for n in file_imports(path) if _within(n, "models.scenarios"))
    assert not bad, f"models/laws/{path.name} imports {bad}"


def test_the_parser_sees_function_level_relative_and_package_imports():
    source = ("def f():\n    from models.rcam import aircraft\n    from ..rcam.airframe import G\n"
              "    import models.jsbsim.model\nfrom models import rcam\nfrom . import sca\n")
    found = imported_modules(source, "models.laws")
    assert {"models.rcam", "models.rcam.aircraft", "models.rcam.airframe", "models.jsbsim.model",
            "models.laws.sca"} <= found
    assert all(any(_within(n, pkg) for pkg in AIRCRAFT_PACKAGES) for n in found - {"models", "models.laws",
                                                                                   "models.laws.sca"})
