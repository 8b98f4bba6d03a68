"""LFTs of CasADi expressions: LFT arithmetic along the expression graph (exact for rational expressions).

:func:`lft_of` walks the algorithm of an SX function of the normalised parameters delta, instruction by
instruction, and builds each work variable's LFT from its operands' (sum, difference, product,
quotient, integer power; :mod:`models.lft.arithmetic`); an operation whose operands do not depend on
delta stays a number. A non-rational operation of a delta-dependent operand (sin, sqrt, fabs, ...) has
no exact LFT and raises :class:`NotRational` naming it. The entries' LFTs are stacked into the
matrix's and reduced.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from models.lft.arithmetic import LFT, constant, parameter, stack

__all__ = ["NotRational", "lft_of"]


class NotRational(ValueError):
    """An operation without an exact LFT (not rational) acts on a delta-dependent value."""


_NUMERIC = {
    ca.OP_ASSIGN: lambda a: a, ca.OP_NEG: lambda a: -a, ca.OP_SQ: lambda a: a * a, ca.OP_TWICE: lambda a: 2 * a,
    ca.OP_INV: lambda a: 1 / a, ca.OP_SQRT: np.sqrt, ca.OP_EXP: np.exp, ca.OP_LOG: np.log, ca.OP_SIN: np.sin,
    ca.OP_COS: np.cos, ca.OP_TAN: np.tan, ca.OP_ASIN: np.arcsin, ca.OP_ACOS: np.arccos, ca.OP_ATAN: np.arctan,
    ca.OP_FABS: np.abs, ca.OP_SIGN: np.sign, ca.OP_TANH: np.tanh, ca.OP_SINH: np.sinh, ca.OP_COSH: np.cosh,
    ca.OP_ADD: lambda a, b: a + b, ca.OP_SUB: lambda a, b: a - b, ca.OP_MUL: lambda a, b: a * b,
    ca.OP_DIV: lambda a, b: a / b, ca.OP_POW: lambda a, b: a ** b, ca.OP_CONSTPOW: lambda a, b: a ** b,
    ca.OP_FMIN: min, ca.OP_FMAX: max, ca.OP_ATAN2: np.arctan2, ca.OP_HYPOT: np.hypot,
    ca.OP_LT: lambda a, b: float(a < b), ca.OP_LE: lambda a, b: float(a <= b), ca.OP_EQ: lambda a, b: float(a == b),
    ca.OP_NE: lambda a, b: float(a != b), ca.OP_IF_ELSE_ZERO: lambda a, b: b if a else 0.0,
}
_NAMES = {getattr(ca, n): n[3:].lower() for n in dir(ca) if n.startswith("OP_")}
_UNARY = {ca.OP_ASSIGN, ca.OP_NEG, ca.OP_SQ, ca.OP_TWICE, ca.OP_INV, ca.OP_SQRT, ca.OP_EXP, ca.OP_LOG, ca.OP_SIN,
          ca.OP_COS, ca.OP_TAN, ca.OP_ASIN, ca.OP_ACOS, ca.OP_ATAN, ca.OP_FABS, ca.OP_SIGN, ca.OP_TANH,
          ca.OP_SINH, ca.OP_COSH}


def _power(base: LFT, exponent: float, op: int) -> LFT:
    n = int(round(exponent))
    if n != exponent:
        raise NotRational(f"{_NAMES[op]} with the non-integer exponent {exponent} of a parameter-dependent value")
    result = constant(1.0)
    for _ in range(abs(n)):
        result = (result @ base).reduced()
    return result.inverse() if n < 0 else result


def _rational(op: int, a: LFT, b: LFT | None) -> LFT:
    if op == ca.OP_ASSIGN:
        return a
    if op == ca.OP_NEG:
        return -a
    if op == ca.OP_TWICE:
        return a.scaled(2.0)
    if op == ca.OP_SQ:
        return (a @ a).reduced()
    if op == ca.OP_INV:
        return a.inverse()
    if op == ca.OP_ADD:
        return (a + b).reduced()
    if op == ca.OP_SUB:
        return (a - b).reduced()
    if op == ca.OP_MUL:
        return (a @ b).reduced()
    if op == ca.OP_DIV:
        return (a @ b.inverse()).reduced()
    if op in (ca.OP_POW, ca.OP_CONSTPOW) and not b.channels:
        return _power(a, float(b.D[0, 0]), op)
    raise NotRational(f"operation {_NAMES.get(op, op)!r} on a parameter-dependent value has no exact LFT")


def lft_of(function: ca.Function, centre: np.ndarray | None = None, half_width: np.ndarray | None = None) -> LFT:
    """The LFT of ``function(p)`` (one SX input p of n entries, one dense output matrix) in the
    normalised delta with p = centre + half_width * delta (defaults 0 and 1: delta = p).

    Parameters
    ----------
    function
        An SX function of one input (column of n) and one output.
    centre, half_width
        Of p, entry by entry (p's units).

    Returns
    -------
    LFT
        The output matrix as an LFT in delta (parameter k on channels labelled k), reduced.

    Raises
    ------
    NotRational
        For a non-rational operation (or a non-integer power) of a delta-dependent value.
    """
    if not function.is_a("SXFunction") or function.n_in() != 1 or function.n_out() != 1:
        raise ValueError("lft_of needs an SX function of one input and one output")
    n = function.size1_in(0)
    centre = np.zeros(n) if centre is None else np.asarray(centre, dtype=float)
    half_width = np.ones(n) if half_width is None else np.asarray(half_width, dtype=float)
    rows, cols = function.size_out(0)
    out: list[list[LFT | None]] = [[None] * cols for _ in range(rows)]
    sparsity = function.sparsity_out(0)
    nz_rows, nz_cols = sparsity.get_triplet()
    work: dict[int, LFT] = {}
    for k in range(function.n_instructions()):
        op = function.instruction_id(k)
        args, res = function.instruction_input(k), function.instruction_output(k)
        if op == ca.OP_INPUT:
            work[res[0]] = parameter(args[1], centre[args[1]], half_width[args[1]])
        elif op == ca.OP_CONST:
            work[res[0]] = constant(function.instruction_constant(k))
        elif op == ca.OP_OUTPUT:
            out[nz_rows[res[1]]][nz_cols[res[1]]] = work[args[0]]
        else:
            operands = [work[i] for i in args]
            if all(not o.channels for o in operands) and op in _NUMERIC:
                work[res[0]] = constant(_NUMERIC[op](*(float(o.D[0, 0]) for o in operands)))
            else:
                a = operands[0]
                b = operands[1] if len(operands) > 1 and op not in _UNARY else None
                work[res[0]] = _rational(op, a, b)
    return stack(out)
