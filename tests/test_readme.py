"""The README stays true: its run-file example loads, and its two commands are the ones CI runs."""

import re
from pathlib import Path

from mops.runfile import load_run

ROOT = Path(__file__).parent.parent


def test_readme_run_file_example_loads(tmp_path):
    block = re.search(r"```yaml\n(.*?)```", (ROOT / "README.md").read_text(), re.S)
    assert block, "README has no yaml example"
    path = tmp_path / "readme.yaml"
    path.write_text(block.group(1))
    run = load_run(path)
    assert "family[gain=0.5,delay_s=0.05]" in run.cases


def test_ci_runs_the_readme_test_command():
    readme = (ROOT / "README.md").read_text()
    commands = [line.strip() for line in readme.splitlines() if line.startswith("    python -m ")]
    assert len(commands) == 2, commands
    install_and_run, test = commands
    assert install_and_run.startswith('python -m pip install -e ".[test]" && mops run ')
    assert test in (ROOT / ".ci" / "run").read_text()
