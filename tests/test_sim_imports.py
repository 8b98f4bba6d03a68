"""Layout (docs/architecture.md): ``models/`` imports only casadi, numpy, scipy, control, jsbsim (the
aircraft import), itself and the standard library."""

import ast
import sys
from pathlib import Path

import models

ALLOWED = {"casadi", "numpy", "scipy", "control", "jsbsim", "models"} | set(sys.stdlib_module_names)


def imported_roots(path: Path) -> set[str]:
    """Top-level package names of every absolute import in a Python file."""
    roots = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            roots |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0:
            roots.add(node.module.split(".")[0])
    return roots


def test_models_import_only_the_allowed_packages():
    files = sorted(Path(models.__file__).parent.rglob("*.py"))
    assert len(files) > 20
    offending = {str(f): sorted(imported_roots(f) - ALLOWED) for f in files if imported_roots(f) - ALLOWED}
    assert not offending
