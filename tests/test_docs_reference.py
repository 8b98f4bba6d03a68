"""The reference pages cannot drift: the generated pages (committed in docs/, written by
docs/gen_reference.py) are what the code makes now and cover every command, option, benchmark, model and
criterion, and the run-file reference documents every key of the schema in the section of the mapping that
has it."""

import re
from pathlib import Path

import pytest

from conftest import gen_reference
from mops.runfile import json_schema

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"

# schema definition -> the heading of docs/run-file.md whose section documents its keys
SECTIONS = {
    None: "Top level",
    "IncludeConfig": "`include[i]`",
    "TunableOverride": "`include[i]`",
    "CriterionOverride": "`include[i]`",
    "TunableConfig": "`tunables.<name>`",
    "CaseConfig": "`cases.<name>`",
    "Linspace": "`cases.<name>`",
    "AnalysisConfig": "`analyses.<name>`",
    "SetupConfig": "`setups.<name>`",
    "CriterionConfig": "`setups.<name>.criteria.<name>`",
    "StepConfig": "`steps[i]`",
    "StepAnalysisConfig": "`steps[i].analyses.<name>`",
    "ScalingOverride": "`steps[i].scalings.<pattern>`",
    "SolverConfig": "`steps[i].solver`",
    "WorstCaseConfig": "`steps[i].worst_case`",
    "HoldConfig": "`hold[i]`",
    "ReportConfig": "`report`",
    "AssessmentConfig": "`assessment`",
    "AssessStatisticsConfig": "`assessment.statistics`",
    "AssessQuantityConfig": "`assessment.quantities.<name>`",
    "AssessProbabilityConfig": "`assessment.probabilities.<name>`",
}


def section(page: str, heading: str) -> str:
    """The text under ``heading`` of a Markdown page, up to the next heading of any level ('' if none)."""
    m = re.search(rf"^#+ {re.escape(heading)}\n(.*?)(?=^#|\Z)", page, re.M | re.S)
    return m.group(1) if m else ""


def undocumented(page: str, schema: dict) -> list[str]:
    """The schema keys that the section of their mapping does not name as `key` (``heading: key``)."""
    missing = []
    for name, heading in SECTIONS.items():
        props = schema["properties"] if name is None else schema["$defs"][name].get("properties", {})
        text = section(page, heading)
        missing += [f"{heading}: {k}" for k in props if f"`{k}`" not in text]
    return missing


def test_the_committed_generated_pages_are_what_the_code_makes_now():
    gen = gen_reference()
    assert gen.stale_pages() == [], "run python docs/gen_reference.py and commit the pages"  # a missing page is stale


def test_command_reference_covers_every_command_option_benchmark_and_model():
    from mops import arguments, cli, registry

    gen = gen_reference()
    page = gen.commands_page()
    for name, sub in gen._subparsers(arguments.parser()).items():
        assert f"\n## mops {name}\n" in page, f"no section for mops {name}"
        missing = [o for a in sub._actions for o in a.option_strings if o not in page]
        assert not missing, f"mops {name}: options {missing} not on the page"
    for name in registry.names("benchmarks"):
        assert f"\n### mops bench {name}\n" in page
    for name in registry.names("models"):
        assert f"\n### mops trim {name}\n" in page and f"\n### mops linearize {name}\n" in page


def test_every_schema_definition_has_its_section():
    assert set(json_schema()["$defs"]) == set(SECTIONS) - {None}, "a new mapping of the schema needs its section"


def test_run_file_reference_documents_every_key_where_it_belongs():
    missing = undocumented((DOCS / "run-file.md").read_text(), json_schema())
    assert not missing, "docs/run-file.md lacks " + ", ".join(missing)


def test_the_check_finds_a_key_missing_from_its_section():
    page = (DOCS / "run-file.md").read_text()
    row = "| `analyses` | `{}` |"
    assert row in page
    assert undocumented(page.replace(row, "| `other` | `{}` |"), json_schema()) == ["`steps[i]`: analyses"]


def test_glossary_lists_every_criterion_of_the_run_files():
    import yaml

    page = gen_reference().criteria_page()
    for path in sorted((ROOT / "setups").glob("*.yaml")):
        for setup, body in (yaml.safe_load(path.read_text()).get("setups") or {}).items():
            for code, c in (body.get("criteria") or {}).items():
                assert f"| `{code}` | {setup} | {c['unit']} |" in page, f"{path.name}: {setup}.{code}"


def test_run_file_examples_of_the_docs_are_valid_run_files():
    import yaml

    from mops.runfile import RunConfig

    checked = 0
    for page in sorted(DOCS.rglob("*.md")):
        for block in re.findall(r"```yaml\n(.*?)```", page.read_text(), re.S):
            data = yaml.safe_load(block)
            if isinstance(data, dict) and "run" in data and "steps" in data:
                RunConfig.model_validate(data)
                checked += 1
    assert checked >= 1


def test_solver_options_page_lists_every_option_with_its_default():
    from mops.solvers import COMMON_OPTIONS, solvers

    page = gen_reference().solver_options_page()
    for name, solver in solvers().items():
        assert f"\n## `{name}`\n" in page
        for key, option in {**COMMON_OPTIONS, **solver.options}.items():
            assert f"| `{key}` | `{option.default!r}` |" in page, f"{name}: {key}"
