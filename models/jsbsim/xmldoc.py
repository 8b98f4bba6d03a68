"""A JSBSim XML file as a tree of :class:`Node` with file and line, and its unit conversions to SI.

JSBSim's own parser (``FGXMLParse``) keeps the line of every element for its error messages; the
standard library's ElementTree does not, so the tree is built here from ``xml.parsers.expat``
events. Units are the strings JSBSim accepts in ``unit="..."`` attributes (``FGJSBBase`` conversion
table), converted to SI with the exact definitions of :mod:`models.environment.units`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from xml.parsers import expat

from models.environment.units import DEG, FT

__all__ = ["Node", "UnsupportedElement", "parse", "LB", "LBF", "SLUG", "SI_PER_UNIT"]

LB = 0.45359237  # kg per pound mass (international avoirdupois pound, exact)
LBF = LB * 9.80665  # N per pound force (exact)
SLUG = LBF / FT  # kg per slug (lbf s^2 / ft)

SI_PER_UNIT = {
    "FT": FT, "IN": FT / 12.0, "M": 1.0,
    "FT2": FT**2, "M2": 1.0,
    "LBS": LB, "KG": 1.0,  # masses and weights; a force is converted with LBF by its reader
    "SLUG*FT2": SLUG * FT**2, "KG*M2": 1.0,
    "DEG": DEG, "RAD": 1.0,
}


class UnsupportedElement(ValueError):
    """An element of a JSBSim file that the importer cannot turn into the model (file, line, element)."""

    def __init__(self, node: Node, reason: str):
        super().__init__(f"{node.file}:{node.line}: <{node.tag}> {reason}")
        self.file, self.line, self.element, self.reason = node.file, node.line, node.tag, reason

    def __reduce__(self):  # as a worker process sends it back
        return type(self), (Node(self.element, {}, self.file, self.line), self.reason)


@dataclass
class Node:
    """One XML element: tag, attributes, stripped text, children, and where it stands."""

    tag: str
    attrib: dict[str, str]
    file: str
    line: int
    text: str = ""
    children: list[Node] = field(default_factory=list)

    def find(self, tag: str) -> Node | None:
        """The first child named ``tag``, or None."""
        return next((c for c in self.children if c.tag == tag), None)

    def findall(self, tag: str) -> list[Node]:
        """All children named ``tag``."""
        return [c for c in self.children if c.tag == tag]

    def require(self, tag: str) -> Node:
        """The first child named ``tag``; refuse the element if it has none."""
        child = self.find(tag)
        if child is None:
            raise UnsupportedElement(self, f"lacks <{tag}>")
        return child

    def number(self) -> float:
        """The text as a float (refused if it is not a number)."""
        try:
            return float(self.text)
        except ValueError:
            raise UnsupportedElement(self, f"holds {self.text!r}, not a number") from None

    def si(self, default_unit: str) -> float:
        """The number converted to SI from its ``unit`` attribute (``default_unit`` where it has none)."""
        unit = self.attrib.get("unit", default_unit).strip().upper()
        if unit not in SI_PER_UNIT:
            raise UnsupportedElement(self, f"unit {unit!r} is not one the importer converts")
        return self.number() * SI_PER_UNIT[unit]

    def child_si(self, tag: str, default_unit: str, default: float | None = None) -> float:
        """A child's number in SI (``default`` if absent; refused if absent without a default)."""
        child = self.find(tag)
        if child is None:
            if default is None:
                raise UnsupportedElement(self, f"lacks <{tag}>")
            return default
        return child.si(default_unit)

    def location(self, default_unit: str = "IN") -> tuple[float, float, float]:
        """An ``<x> <y> <z>`` triple in m (the JSBSim structural frame: x aft, y right, z up)."""
        unit = self.attrib.get("unit", default_unit).strip().upper()
        if unit not in SI_PER_UNIT:
            raise UnsupportedElement(self, f"unit {unit!r} is not one the importer converts")
        return tuple(self.require(a).number() * SI_PER_UNIT[unit] for a in "xyz")


def parse(path: str | Path) -> Node:
    """Parse the XML file at ``path`` into a :class:`Node` tree (comments and processing instructions dropped)."""
    path = Path(path)
    parser = expat.ParserCreate()
    stack: list[Node] = []
    root: list[Node] = []
    texts: list[list[str]] = []

    def start(tag: str, attrib: dict[str, str]) -> None:
        node = Node(tag, dict(attrib), str(path), parser.CurrentLineNumber)
        (stack[-1].children if stack else root).append(node)
        stack.append(node)
        texts.append([])

    def end(tag: str) -> None:
        stack.pop().text = "".join(texts.pop()).strip()

    def data(text: str) -> None:
        if texts:
            texts[-1].append(text)

    parser.StartElementHandler, parser.EndElementHandler, parser.CharacterDataHandler = start, end, data
    with path.open("rb") as f:
        parser.ParseFile(f)
    return root[0]
