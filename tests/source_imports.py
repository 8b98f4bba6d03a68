"""The import statements of Python source, read from its syntax tree (the import-rule tests use it).

Every ``import`` and ``from ... import`` counts wherever it stands (inside functions, methods and
branches), except those under ``if TYPE_CHECKING:`` (annotations only: never executed). Relative imports
are resolved against the package of the module that holds them.
"""

from __future__ import annotations

import ast
import json
import re
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class ImportStatement:
    """One imported module: ``module`` absolute; ``names`` what a ``from`` import takes (``()`` for a plain
    ``import``); ``line`` its line in the source."""

    module: str
    names: tuple[str, ...]
    line: int


def _type_checking_nodes(tree: ast.AST) -> set[int]:
    """Ids of the nodes inside the body of an ``if TYPE_CHECKING:`` (or ``if typing.TYPE_CHECKING:``)."""
    inside: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and ast.unparse(node.test) in ("TYPE_CHECKING", "typing.TYPE_CHECKING"):
            inside |= {id(n) for statement in node.body for n in ast.walk(statement)}
    return inside


def import_statements(source: str, package: str = "") -> list[ImportStatement]:
    """Every import of ``source``, a module of ``package`` (dotted; ``""`` for a top-level script).

    Parameters
    ----------
    source : str
        Python source text.
    package : str
        The package relative imports are resolved against.

    Returns
    -------
    list of ImportStatement
        In the order of the syntax tree's walk.
    """
    tree = ast.parse(source)
    skipped = _type_checking_nodes(tree)
    found: list[ImportStatement] = []
    for node in ast.walk(tree):
        if id(node) in skipped:
            continue
        if isinstance(node, ast.Import):
            found += [ImportStatement(a.name, (), node.lineno) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            module = node.module or ""
            if node.level:
                parts = package.split(".")
                parent = parts[: len(parts) - node.level + 1]
                module = ".".join([*parent, module] if module else parent)
            found.append(ImportStatement(module, tuple(a.name for a in node.names), node.lineno))
    return found


def module_name(path: Path, root: Path) -> tuple[str, str]:
    """The dotted name of the module at ``path`` under the folder ``root`` holds the packages in, and the
    package its relative imports resolve against."""
    parts = path.relative_to(root).with_suffix("").parts
    if parts[-1] == "__init__":
        name = ".".join(parts[:-1])
        return name, name
    return ".".join(parts), ".".join(parts[:-1])


FENCE = re.compile(r"^```python[^\n]*\n(.*?)^```", re.MULTILINE | re.DOTALL)


def python_sources(folder: Path) -> dict[str, str]:
    """The Python text of a folder, by ``file`` or ``file:block``: ``.py`` files, the code cells of
    notebooks (IPython magics dropped) and the ```` ```python ```` blocks of markdown pages."""
    sources: dict[str, str] = {}
    for path in sorted(folder.rglob("*")):
        label = path.relative_to(folder).as_posix()
        if path.suffix == ".py":
            sources[label] = path.read_text()
        elif path.suffix == ".ipynb":
            cells = json.loads(path.read_text())["cells"]
            code = ["".join(c["source"]) for c in cells if c["cell_type"] == "code"]
            lines = [ln for cell in code for ln in cell.splitlines() if not ln.lstrip().startswith(("%", "!"))]
            sources[label] = "\n".join(lines) + "\n"
        elif path.suffix == ".md":
            for k, block in enumerate(FENCE.findall(path.read_text())):
                sources[f"{label}:{k + 1}"] = block
    return sources
