"""JSBSim ``<function>`` elements (``FGFunction``) as CasADi SX expressions.

Each supported element maps to the operation JSBSim's ``FGFunction`` gives it; a property is handed
to a ``resolve(name, element)`` callback (the model's signals, other functions, the flight control
chain), a leading ``-`` negating it as in JSBSim. Anything else is refused with its file, line and
element name (:class:`~models.jsbsim.xmldoc.UnsupportedElement`), never dropped.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import reduce

import casadi as ca

from models.jsbsim.tables import table_expression
from models.jsbsim.xmldoc import Node, UnsupportedElement

__all__ = ["expression", "function_body", "SUPPORTED"]

Resolve = Callable[[str, Node], ca.SX]

_NARY = {
    "product": lambda a: reduce(lambda x, y: x * y, a),
    "sum": lambda a: reduce(lambda x, y: x + y, a),
    "difference": lambda a: reduce(lambda x, y: x - y, a),
    "min": lambda a: reduce(ca.fmin, a),
    "max": lambda a: reduce(ca.fmax, a),
    "avg": lambda a: reduce(lambda x, y: x + y, a) / len(a),
}
_BINARY = {"quotient": lambda a, b: a / b, "pow": lambda a, b: a**b, "atan2": ca.atan2}
_UNARY = {
    "abs": ca.fabs, "sqrt": ca.sqrt, "sin": ca.sin, "cos": ca.cos, "tan": ca.tan, "asin": ca.asin,
    "acos": ca.acos, "atan": ca.atan, "exp": ca.exp, "ln": ca.log, "sign": ca.sign,
    "toradians": lambda a: a * (math.pi / 180.0), "todegrees": lambda a: a * (180.0 / math.pi),
}
SUPPORTED = ("property", "p", "value", "v", "pi", "table", "t", *_NARY, *_BINARY, *_UNARY)


def _operands(node: Node, resolve: Resolve) -> list[ca.SX]:
    return [expression(c, resolve) for c in node.children if c.tag != "description"]


def expression(node: Node, resolve: Resolve) -> ca.SX:
    """The SX of one function element (see :data:`SUPPORTED`)."""
    tag = node.tag
    if tag in ("property", "p"):
        name = node.text
        return -resolve(name[1:], node) if name.startswith("-") else resolve(name, node)
    if tag in ("value", "v"):
        return ca.SX(node.number())
    if tag == "pi":
        return ca.SX(math.pi)
    if tag in ("table", "t"):
        return table_expression(node, resolve)
    if tag in _NARY:
        args = _operands(node, resolve)
        if not args:
            raise UnsupportedElement(node, "has no operands")
        return _NARY[tag](args)
    if tag in _BINARY:
        args = _operands(node, resolve)
        if len(args) != 2:
            raise UnsupportedElement(node, f"needs two operands, has {len(args)}")
        return _BINARY[tag](*args)
    if tag in _UNARY:
        args = _operands(node, resolve)
        if len(args) != 1:
            raise UnsupportedElement(node, f"needs one operand, has {len(args)}")
        return _UNARY[tag](args[0])
    raise UnsupportedElement(node, "is not a function element the importer supports "
                                   f"(supported: {', '.join(SUPPORTED)})")


def function_body(function: Node, resolve: Resolve) -> ca.SX:
    """The SX of a ``<function>`` element: its single operation (``<description>`` skipped)."""
    body = [c for c in function.children if c.tag != "description"]
    if len(body) != 1:
        raise UnsupportedElement(function, f"must hold exactly one operation, holds {len(body)}")
    return expression(body[0], resolve)
