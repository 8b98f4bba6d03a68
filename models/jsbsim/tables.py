"""JSBSim ``<table>`` elements (1, 2 and 3 dimensions) as CasADi SX expressions.

JSBSim's ``FGTable::GetValue`` interpolates linearly between breakpoints and holds the end values
beyond the first and last breakpoint (no extrapolation), dimension by dimension: a 2-D table
interpolates along the rows in the two neighbouring columns, then between them; a 3-D table
interpolates between the 2-D tables of its two neighbouring ``breakPoint`` values. The same
interpolation is written here as a chain of ``if_else`` selects over the breakpoints: every segment's
linear expression is formed and the one whose interval holds the key is selected.

Why not ``casadi.interpolant``: the vector simulator compiles the whole frame from SX and runs it over
a batch with ``map``; an interpolant is an external lookup (a gather into a data array) that does not
inline into SX, so it cannot be vectorised or code-generated with the rest of the frame. Selects are
plain SX instructions: differentiable almost everywhere (the Jacobian for trim and linearisation is
the slope of the active segment) and compiled like any other arithmetic.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import casadi as ca

from models.jsbsim.xmldoc import Node, UnsupportedElement

__all__ = ["interpolate", "table_expression"]

Value = ca.SX | float


def interpolate(key: ca.SX, breakpoints: Sequence[float], values: Sequence[Value]) -> ca.SX:
    """Linear interpolation of ``values`` over increasing ``breakpoints`` at ``key``, ends held."""
    xs = list(breakpoints)
    if len(xs) == 1:
        return ca.SX(values[0])
    out = ca.SX(values[-1])
    for i in reversed(range(len(xs) - 1)):
        factor = (key - xs[i]) / (xs[i + 1] - xs[i])
        out = ca.if_else(key < xs[i + 1], factor * (values[i + 1] - values[i]) + values[i], out)
    return ca.if_else(key <= xs[0], values[0], out)


def _numbers(node: Node, text: str) -> list[list[float]]:
    rows = []
    for line in text.splitlines():
        if line.strip():
            try:
                rows.append([float(t) for t in line.split()])
            except ValueError:
                raise UnsupportedElement(node, f"holds a line that is not numbers: {line.strip()!r}") from None
    return rows


def _increasing(node: Node, xs: Sequence[float]) -> list[float]:
    if any(b <= a for a, b in zip(xs, xs[1:])):
        raise UnsupportedElement(node, f"breakpoints {list(xs)} do not increase")
    return list(xs)


def _table_2d(node: Node, data: Node, row: ca.SX, col: ca.SX | None) -> ca.SX:
    rows = _numbers(data, data.text)
    if col is None:  # one independent variable: pairs
        if any(len(r) != 2 for r in rows):
            raise UnsupportedElement(data, "of a 1-D table must hold pairs of numbers")
        return interpolate(row, _increasing(data, [r[0] for r in rows]), [r[1] for r in rows])
    columns = _increasing(data, rows[0])
    body = rows[1:]
    if any(len(r) != len(columns) + 1 for r in body):
        raise UnsupportedElement(data, f"rows must hold a key and {len(columns)} values")
    keys = _increasing(data, [r[0] for r in body])
    per_column = [interpolate(row, keys, [r[1 + j] for r in body]) for j in range(len(columns))]
    return interpolate(col, columns, per_column)


def table_expression(node: Node, resolve: Callable[[str, Node], ca.SX]) -> ca.SX:
    """The SX of a ``<table>`` element; ``resolve(property, element)`` gives an independent variable."""
    keys: dict[str, ca.SX] = {}
    for var in node.findall("independentVar"):
        lookup = var.attrib.get("lookup", "row")
        if lookup not in ("row", "column", "table") or lookup in keys:
            raise UnsupportedElement(var, f"lookup {lookup!r} is not row, column or table once each")
        keys[lookup] = resolve(var.text, var)
    unknown = [c for c in node.children if c.tag not in ("independentVar", "tableData")]
    if unknown:
        raise UnsupportedElement(unknown[0], "is not an element of a table the importer reads")
    if "row" not in keys or ("table" in keys and "column" not in keys):
        raise UnsupportedElement(node, "needs a row variable (and a column variable for a 3-D table)")
    data = node.findall("tableData")
    if not data:
        raise UnsupportedElement(node, "has no <tableData>")
    if "table" not in keys:
        if len(data) != 1:
            raise UnsupportedElement(data[1], "a second <tableData> needs a table lookup variable")
        return _table_2d(node, data[0], keys["row"], keys.get("column"))
    points = []
    for d in data:
        if "breakPoint" not in d.attrib:
            raise UnsupportedElement(d, "of a 3-D table needs a breakPoint attribute")
        points.append(float(d.attrib["breakPoint"]))
    layers = [_table_2d(node, d, keys["row"], keys["column"]) for d in data]
    return interpolate(keys["table"], _increasing(node, points), layers)
