"""The public API is the only way in (docs/architecture.md, "The public API").

Set-ups, notebooks and the documentation's Python examples import from ``mops`` only the top-level package
and :mod:`mops.api`, only names those export, and nothing anywhere whose name (module or object) has a
leading underscore. The checker takes a folder, so that a planted violation shows it can fail.
"""

from __future__ import annotations

import ast
import re
import subprocess
import sys
from pathlib import Path

import pytest

import mops
import mops.api
from source_imports import FENCE, import_statements, python_sources

ROOT = Path(__file__).resolve().parents[1]
PUBLIC = {"mops": set(mops.__all__), "mops.api": set(mops.api.__all__)}


def _private(dotted: str) -> bool:
    return dotted != "__future__" and any(part.startswith("_") for part in dotted.split("."))


def _attribute_uses(source: str) -> list[tuple[int, str]]:
    """``mops.NAME`` attribute uses (line, NAME) of a source that binds the name ``mops`` by ``import mops``."""
    tree = ast.parse(source)
    bound = any(isinstance(n, ast.Import) and any(a.name == "mops" and a.asname is None for a in n.names)
                for n in ast.walk(tree))
    return [(n.lineno, n.attr) for n in ast.walk(tree) if bound and isinstance(n, ast.Attribute)
            and isinstance(n.value, ast.Name) and n.value.id == "mops"]


def violations(source: str, package: str = "", public: dict[str, set[str]] = PUBLIC) -> list[str]:
    """What ``source`` (a module of ``package``) imports against the rules of the module text, one
    ``line N: ...`` message each."""
    found = []
    for s in import_statements(source, package):
        inside = s.module == "mops" or s.module.startswith("mops.")
        if inside and s.module not in public:
            found.append(f"line {s.line}: {s.module} is not the public API (mops, mops.api)")
        elif inside:
            unknown = [n for n in s.names if n != "*" and n not in public[s.module]]
            if unknown:
                found.append(f"line {s.line}: {', '.join(unknown)} not exported by {s.module}")
        if _private(s.module) or any(n.startswith("_") for n in s.names):
            found.append(f"line {s.line}: a name with a leading underscore from {s.module}")
    found += [f"line {line}: mops.{attr} is not the public API" for line, attr in _attribute_uses(source)
              if attr != "api" and attr not in public["mops"]]
    return found


def folder_violations(folder: Path, only: str | None = None) -> dict[str, list[str]]:
    """:func:`violations` of every Python source of ``folder`` (modules, notebook cells, markdown blocks;
    ``only``: the labels that contain it), by ``file`` or ``file:block``; the modules as of the package
    named like the folder."""
    out = {}
    for label, source in python_sources(folder).items():
        if only is not None and only not in label:
            continue
        package = ".".join([folder.name, *Path(label).parent.parts]) if label.endswith(".py") else ""
        found = violations(source, package)
        if found:
            out[label] = found
    return out


DOC_PAGES = sorted(p.relative_to(ROOT / "docs").as_posix() for p in (ROOT / "docs").rglob("*.md")
                   if "```python" in p.read_text())


@pytest.mark.parametrize("page", DOC_PAGES)
def test_the_docs_examples_use_the_public_api(page):
    found = folder_violations(ROOT / "docs", only=f"{page}:")
    assert not found, found


def test_the_set_ups_use_the_public_api():
    assert not folder_violations(ROOT / "setups")


def test_the_notebooks_use_the_public_api():
    assert not folder_violations(ROOT / "notebooks")


def test_every_exported_name_exists_and_the_top_level_offers_it():
    assert [n for n in mops.api.__all__ if not hasattr(mops.api, n)] == []
    assert [n for n in mops.api.__all__ if getattr(mops, n) is not getattr(mops.api, n)] == []
    assert {"analysis", "run", "solve_minmax", "MinmaxResult", "RunFolder", "Case", "Scaling", "ConfigError",
            "MopsError", "register_figure", "register_view"} <= set(mops.__all__)
    with pytest.raises(AttributeError):
        mops.no_such_name  # noqa: B018


def test_importing_one_engine_module_leaves_the_rest_unimported():
    probe = ("import sys, mops, mops.core.cases\n"
             "print(sorted(m for m in sys.modules if m.startswith('mops.') and m.split('.')[1] != 'core'))")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True, cwd=ROOT)
    assert out.stdout.strip() == "[]"


def test_the_api_page_lists_every_exported_name():
    page = (ROOT / "docs" / "api" / "engine.md").read_text()
    rows = [line for line in page.splitlines() if line.startswith("| ") and not line.startswith("| for ")]
    listed = {name for row in rows for name in re.findall(r"`(\w+)`", row.split("|")[2])}
    assert listed == set(mops.api.__all__)


def _without_engine_imports(text: str) -> list[str]:
    return [line for line in text.splitlines() if not line.startswith(("from mops", "import mops"))]


def test_the_set_up_guide_shows_the_example_set_up_whole():
    guide = (ROOT / "docs" / "setup-guide.md").read_text()
    module = FENCE.findall(guide)[0]
    run_file = re.search(r"^```yaml\n(.*?)^```", guide, re.M | re.S).group(1)
    assert _without_engine_imports(module) == _without_engine_imports((ROOT / "setups" / "example.py").read_text())
    assert "from mops.api import Case, analysis" in module
    assert run_file == (ROOT / "setups" / "example.yaml").read_text()


def test_a_planted_engine_import_fails_the_check(tmp_path):
    setups = tmp_path / "setups"
    setups.mkdir()
    (setups / "good.py").write_text("from mops.api import Case, analysis\nimport mops\nx = mops.run\n")
    assert folder_violations(setups) == {}
    (setups / "planted.py").write_text("import mops\n\ndef f():\n    from mops.runfile import load_run\n"
                                       "    from mops.api import _private, nothing\n"
                                       "    from criteria._declare import unit\n    return mops.registry\n")
    assert folder_violations(setups) == {"planted.py": [
        "line 4: mops.runfile is not the public API (mops, mops.api)",
        "line 5: _private, nothing not exported by mops.api",
        "line 5: a name with a leading underscore from mops.api",
        "line 6: a name with a leading underscore from criteria._declare",
        "line 7: mops.registry is not the public API"]}


def test_notebook_cells_and_markdown_blocks_are_read(tmp_path):
    (tmp_path / "index.md").write_text("text\n```python\nfrom mops.registry import names\n```\n"
                                      "```bash\nmops plugins\n```\n")
    (tmp_path / "nb.ipynb").write_text('{"cells": [{"cell_type": "code", "source": ["%matplotlib inline\\n",'
                                       '"import mops.record.reader"]}, {"cell_type": "markdown", "source": '
                                       '["from mops.x import y"]}]}')
    assert folder_violations(tmp_path) == {"nb.ipynb": ["line 1: mops.record.reader is not the public API "
                                                        "(mops, mops.api)"],
                                           "index.md:1": ["line 1: mops.registry is not the public API "
                                                         "(mops, mops.api)"]}
