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
    assert listing["figures"]["flutter_step"] == "setups.flutter_figures:draw_step"  # an entry point
    assert listing["views"]["setups.flutter:closed_loop"] == "setups.flutter_figures"
    assert listing["views"]["criteria.types:TimeResponse"] == "setups.views"
    assert listing["solvers"] == {"pattern": "mops.solvers.pattern", "sqp": "mops.solvers.sqp"}
    assert listing["models"]["rcam"] == "models.rcam.plugin" and listing["not_imported"] == {}


def test_plugins_text_names_each_plugin_with_its_source():
    out = subprocess.run([sys.executable, "-m", "mops.cli", "plugins"], capture_output=True, text=True, timeout=120,
                         check=True).stdout.splitlines()
    assert "figures:" in out
    assert any(line.split() == ["sca_parallel", "setups.sca_figures"] for line in out)
