"""Run-file YAML parsed once, by libyaml where PyYAML has it (mops.runfile.yamltext.parse_yaml): the same
data and the same line of every node as PyYAML's own parser, whose messages a syntax error still gets."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from conftest import TOY_RUN
from mops.runfile import ConfigError, load_run
from mops.runfile.yamltext import UniqueKeyLoader, _FastUniqueKeyLoader, parse_yaml

ROOT = Path(__file__).resolve().parents[1]
COMMITTED = sorted((ROOT / "setups").glob("*.yaml"))


def _nodes(node: yaml.Node):
    """Every node of a composed document, depth first, with its kind, tag, scalar value and start (line, column)."""
    yield type(node).__name__, node.tag, node.value if isinstance(node, yaml.ScalarNode) else None, \
        node.start_mark.line, node.start_mark.column
    if isinstance(node, yaml.MappingNode):
        for key, value in node.value:
            yield from _nodes(key)
            yield from _nodes(value)
    elif isinstance(node, yaml.SequenceNode):
        for item in node.value:
            yield from _nodes(item)


def test_libyaml_is_the_parser_here():
    assert _FastUniqueKeyLoader is not None  # the PyYAML wheels carry libyaml: the fast path is the one tested


def test_the_suite_sees_every_committed_run_file():
    assert len(COMMITTED) >= 10 and ROOT / "setups/autoland.yaml" in COMMITTED


@pytest.mark.parametrize("path", COMMITTED, ids=lambda p: p.name)
def test_every_committed_run_file_parses_as_pyyaml_own_parser_parses_it(path: Path):
    text = path.read_text()
    data, lines = parse_yaml(text)
    assert data == yaml.load(text, Loader=UniqueKeyLoader)  # noqa: S506 - a SafeLoader subclass
    reference = yaml.compose(text, Loader=yaml.SafeLoader)
    assert list(_nodes(lines.root)) == list(_nodes(reference))


def test_a_syntax_error_quotes_the_line_with_a_caret(toy_run):
    path = toy_run(TOY_RUN.replace("tunables:\n", "tunables:\n  a: [1,\n", 1))
    with pytest.raises(ConfigError) as exc:
        load_run(path)
    message = str(exc.value)
    assert f"{path}:" in message and "YAML syntax error" in message
    assert "a: [1," in message and "^" in message  # PyYAML's own parser's message, not libyaml's bare marks


def test_a_key_given_twice_is_refused_by_both_parsers():
    text = "run: {name: x}\nrun: {name: y}\n"
    for loader in (UniqueKeyLoader, _FastUniqueKeyLoader):
        with pytest.raises(yaml.constructor.ConstructorError, match=r"key 'run' given twice \(first on line 1\)"):
            loader(text).get_single_data()
    with pytest.raises(yaml.constructor.ConstructorError, match="given twice"):
        parse_yaml(text)


def test_an_empty_text_is_no_data():
    data, lines = parse_yaml("")
    assert data is None and lines.root is None and lines.line(["run"]) == 1
