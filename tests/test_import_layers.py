"""The import rules of docs/architecture.md ("Layers"), read from the syntax tree of every module.

No import cycle inside ``mops/``, ``models/`` or ``criteria/``, function-level imports counted (those under
``if TYPE_CHECKING:`` excepted); inside ``mops/`` every import goes to the module's own layer or a lower
one; ``mops/`` imports nothing of ``models/``, ``criteria/``, ``setups/`` and none of the heavy numerical
packages the set-up side owns.
"""

from __future__ import annotations

from pathlib import Path

import networkx as nx
import pytest

from source_imports import import_statements, module_name

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("mops", "models", "criteria")

# mops/ by layer, lowest first; a module may import its own layer or lower ones
LAYERS: tuple[tuple[str, ...], ...] = (
    ("mops.errors", "mops.registry"),
    ("mops.solvers", "mops.core"),
    ("mops.runfile",),
    ("mops.engine",),
    ("mops.record",),
    ("mops.commands",),
    ("mops.arguments", "mops.cli", "mops.api", "mops"),
)
NOT_IN_THE_ENGINE = ("models", "criteria", "setups", "slycot", "cvxpy", "openturns", "jsbsim")


def modules(package: str) -> dict[str, tuple[str, str]]:
    """Every module of a top-level package: name -> (source, package its relative imports resolve against)."""
    found = {}
    for path in sorted((ROOT / package).rglob("*.py")):
        name, base = module_name(path, ROOT)
        found[name] = (path.read_text(), base)
    return found


def _resolve(target: str, known: dict) -> str | None:
    """The deepest known module ``target`` names (``a.b.f`` is module ``a.b`` when ``f`` is no module)."""
    while target and target not in known:
        target = target.rpartition(".")[0]
    return target or None


def import_graph(known: dict[str, tuple[str, str]]) -> nx.DiGraph:
    """Module -> module edges among ``known``; ``from a import b`` goes to ``a.b`` where that is a module,
    else to ``a`` (a package's ``__init__`` counts only when it is named)."""
    graph = nx.DiGraph()
    graph.add_nodes_from(known)
    for name, (source, base) in known.items():
        for statement in import_statements(source, base):
            targets = [f"{statement.module}.{n}" for n in statement.names] or [statement.module]
            for target in targets:
                resolved = _resolve(target, known)
                if resolved is None and statement.names:
                    resolved = _resolve(statement.module, known)
                if resolved is not None and resolved != name:
                    graph.add_edge(name, resolved, line=statement.line)
    return graph


def cycles(graph: nx.DiGraph) -> list[list[str]]:
    """The strongly connected components of more than one module, each sorted."""
    return sorted(sorted(c) for c in nx.strongly_connected_components(graph) if len(c) > 1)


def layer(name: str) -> int:
    """The layer of a module of ``mops/`` (:data:`LAYERS`); ValueError for a module outside them."""
    for level, members in enumerate(LAYERS):
        if any(name == m or (m != "mops" and name.startswith(m + ".")) for m in members):
            return level
    raise ValueError(f"{name} is in no layer of docs/architecture.md")


@pytest.mark.parametrize("package", PACKAGES)
def test_no_import_cycle(package):
    graph = import_graph(modules(package))
    assert graph.number_of_nodes() > 10
    assert not cycles(graph), f"import cycles in {package}/: {cycles(graph)}"


def test_every_engine_module_is_in_a_layer():
    outside = []
    for name in modules("mops"):
        try:
            layer(name)
        except ValueError:
            outside.append(name)
    assert not outside, f"modules of mops/ in no layer: {outside}"


def test_the_engine_imports_downward_only():
    graph = import_graph(modules("mops"))
    upward = [f"{a} (layer {layer(a)}) line {graph.edges[a, b]['line']} -> {b} (layer {layer(b)})"
              for a, b in graph.edges if layer(b) > layer(a)]
    assert not upward, "imports to a higher layer:\n" + "\n".join(upward)


def test_the_engine_imports_no_set_up_side_package():
    bad = [f"{name} line {s.line}: {s.module}" for name, (source, base) in modules("mops").items()
           for s in import_statements(source, base) if s.module.split(".")[0] in NOT_IN_THE_ENGINE]
    assert not bad, "mops/ imports the set-up side:\n" + "\n".join(bad)


def test_the_checker_sees_function_level_relative_and_from_imports_and_skips_type_checking():
    known = {
        "p": ("", "p"),
        "p.a": ("def f():\n    from . import b\n", "p"),
        "p.b": ("from p.c import thing\n", "p"),
        "p.c": ("import p.a\n", "p"),
        "p.d": ("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from p import a\nimport p.e\n", "p"),
        "p.e": ("from .d import x\n", "p"),
    }
    graph = import_graph(known)
    assert cycles(graph) == [["p.a", "p.b", "p.c"], ["p.d", "p.e"]]
    assert not graph.has_edge("p.d", "p.a")
    known["p.e"] = ("x = 1\n", "p")
    assert cycles(import_graph(known)) == [["p.a", "p.b", "p.c"]]


def test_the_layer_map_places_the_engine_modules():
    assert [layer(n) for n in ("mops.errors", "mops.core.scaling", "mops.solvers.sqp", "mops.runfile",
                               "mops.engine.step", "mops.record.reader", "mops.commands.runner", "mops.api",
                               "mops")] == [0, 1, 1, 2, 3, 4, 5, 6, 6]
    with pytest.raises(ValueError):
        layer("mops_other")
