"""``mops plugins`` lists what the set-up modules register on import; ``get`` finds those names too."""

from __future__ import annotations

import json
import subprocess
import sys

# a fresh process: nothing of setups/ imported before the calls
SCRIPT = """
import json, sys
from mops import registry
from mops.cli import main
draw = registry.get("figures", "sca_parallel")
print(json.dumps([draw.__module__]))
sys.exit(main(["plugins", "--json"]))
"""


def test_plugins_lists_the_figures_and_views_set_up_modules_register_on_import():
    out = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=120, check=True).stdout
    found, listing = (json.loads(line) for line in out.splitlines())
    assert found == ["setups.sca_figures"]
    assert listing["figures"]["sca_parallel"] == "setups.sca_figures"
    assert listing["figures"]["autoland_parallel"] == "setups.autoland_figures"
    assert listing["figures"]["flutter_step"] == "setups.flutter_figures"
    assert listing["views"]["setups.flutter:closed_loop"] == "setups.flutter_figures"
    assert listing["views"]["criteria.types:TimeResponse"] == "setups.views"
    assert listing["solvers"] == {"pattern": "mops.solvers.pattern", "sqp": "mops.solvers.sqp"}
    assert listing["models"]["rcam"] == "models.rcam.plugin" and listing["not_imported"] == {}


def test_plugins_text_names_each_plugin_with_its_source():
    out = subprocess.run([sys.executable, "-m", "mops.cli", "plugins"], capture_output=True, text=True, timeout=120,
                         check=True).stdout.splitlines()
    assert "figures:" in out
    assert any(line.split() == ["sca_parallel", "setups.sca_figures"] for line in out)


def test_figures_and_views_register_by_decorator_only(monkeypatch):
    """One way: ``@register_figure(name)`` and ``@register_view(target)``; the function returned unchanged, the
    call form gone, another object under a taken name refused, the same function defined anew (its module
    imported again) replacing the old one."""
    import pytest

    from mops import registry

    monkeypatch.setattr(registry, "_registered", {kind: {} for kind in registry.KINDS})

    def draw(run_dir, out_dir):
        return []

    assert registry.register_figure("probe")(draw) is draw
    assert registry.get("figures", "probe") is draw
    with pytest.raises(TypeError):
        registry.register_figure("other", draw)
    again = type(draw)(draw.__code__, draw.__globals__, draw.__name__)  # the same definition, a new function
    again.__qualname__ = draw.__qualname__
    registry.register_figure("probe")(again)
    assert registry.get("figures", "probe") is again
    with pytest.raises(ValueError, match="registered twice"):
        registry.register_figure("probe")(lambda run_dir, out_dir: [])

    class Result:
        pass

    def view(result, *, ax=None):
        return None

    assert registry.register_view(Result)(view) is view
    assert registry.names("views") == [f"{Result.__module__}:{Result.__qualname__}"]


def test_pyproject_announces_modules_not_figures():
    """pyproject declares the modules that register figures and views (``mops.modules``), never a figure or view."""
    import tomllib
    from pathlib import Path

    groups = tomllib.loads((Path(__file__).parent.parent / "pyproject.toml").read_text())["project"]["entry-points"]
    assert "mops.figures" not in groups and "mops.views" not in groups
    assert all(":" not in target for target in groups["mops.modules"].values())  # modules, not objects
