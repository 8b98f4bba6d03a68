"""C source of a CasADi SX Function on a block of samples: one vector lane per sample, selects for branches.

:func:`kernel_source` walks the Function's instruction list (``instruction_id``, ``instruction_input``,
``instruction_output``, ``instruction_constant``) and writes a C function on GCC vector types: every
local is a ``vd`` (``LANES`` doubles, one per sample of the block), every input and output a
struct-of-arrays block (row ``r`` of sample ``l`` at ``[r * LANES + l]``). Each instruction becomes one
C statement on one fresh local, straight-line code with no branch and no indexed load:

* arithmetic as written, in the instruction order (compiled with ``-ffp-contract=off`` and without
  reassociation, each statement is, lane by lane, the IEEE operation CasADi's own generated C performs);
* comparisons and logic as masks turned into 1.0 and 0.0, ``if_else`` (``OP_IF_ELSE_ZERO``) as a
  mask, ``fmin``/``fmax`` as selects with the C library's NaN and signed-zero rules, ``sign`` as
  CasADi's ``casadi_sign``;
* square root, rounding and the C library's math functions (:data:`MATH_FUNCTIONS`) as ``v_<name>``,
  which the driver (:mod:`models.vectorsim.driver`) defines as vector instructions, vector math or
  per-lane calls.

A table lookup enters a frame in this form too: pieces between breakpoints, each selected by ``if_else``
on the breakpoint comparisons (as :func:`models.jsbsim.tables.interpolate` writes them), so a lookup is arithmetic and selects
with constant breakpoints and values, never an indexed load.
"""

from __future__ import annotations

import casadi as ca

__all__ = ["kernel_source", "MATH_FUNCTIONS", "BINARY_MATH_FUNCTIONS", "op_counts", "CodegenError"]


class CodegenError(ValueError):
    """A Function the generator cannot translate (not SX, sparse input, unknown operation)."""


MATH_FUNCTIONS = {
    ca.OP_EXP: "exp", ca.OP_LOG: "log", ca.OP_SIN: "sin", ca.OP_COS: "cos", ca.OP_TAN: "tan",
    ca.OP_ASIN: "asin", ca.OP_ACOS: "acos", ca.OP_ATAN: "atan", ca.OP_SINH: "sinh", ca.OP_COSH: "cosh",
    ca.OP_TANH: "tanh", ca.OP_ASINH: "asinh", ca.OP_ACOSH: "acosh", ca.OP_ATANH: "atanh", ca.OP_ERF: "erf",
    ca.OP_LOG1P: "log1p", ca.OP_EXPM1: "expm1", ca.OP_ATAN2: "atan2", ca.OP_POW: "pow", ca.OP_CONSTPOW: "pow",
    ca.OP_HYPOT: "hypot", ca.OP_FMOD: "fmod", ca.OP_REMAINDER: "remainder",
}
"""CasADi operation -> C library function, as CasADi's generated C calls it (``OP_CONSTPOW`` is ``pow``).
The driver maps each name to a vector variant or to a per-lane call of the scalar one."""

_BINARY_MATH = {ca.OP_ATAN2, ca.OP_POW, ca.OP_CONSTPOW, ca.OP_HYPOT, ca.OP_FMOD, ca.OP_REMAINDER}
BINARY_MATH_FUNCTIONS = frozenset(MATH_FUNCTIONS[op] for op in _BINARY_MATH)
"""The functions of :data:`MATH_FUNCTIONS` of two arguments."""

_EXPRESSIONS = {  # operation -> C expression of the operand vectors {a}, {b} (CasADi's C, branches as selects)
    ca.OP_ADD: "{a} + {b}", ca.OP_SUB: "{a} - {b}", ca.OP_MUL: "{a} * {b}", ca.OP_DIV: "{a} / {b}", ca.OP_NEG: "-{a}",
    ca.OP_TWICE: "SPLAT(2.) * {a}", ca.OP_SQ: "{a} * {a}", ca.OP_INV: "SPLAT(1.) / {a}", ca.OP_ASSIGN: "{a}",
    ca.OP_SQRT: "v_sqrt({a})", ca.OP_FLOOR: "v_floor({a})", ca.OP_CEIL: "v_ceil({a})",
    ca.OP_FABS: "(vd)((vm){a} & ~(vm)SPLAT(-0.))",
    ca.OP_COPYSIGN: "(vd)(((vm){a} & ~(vm)SPLAT(-0.)) | ((vm){b} & (vm)SPLAT(-0.)))",
    ca.OP_SIGN: "SEL({a} < SPLAT(0.), SPLAT(-1.), SEL({a} > SPLAT(0.), SPLAT(1.), {a}))",
    ca.OP_LT: "TRUE({a} < {b})", ca.OP_LE: "TRUE({a} <= {b})", ca.OP_EQ: "TRUE({a} == {b})",
    ca.OP_NE: "TRUE({a} != {b})", ca.OP_NOT: "TRUE({a} == SPLAT(0.))",
    ca.OP_AND: "TRUE(({a} != SPLAT(0.)) & ({b} != SPLAT(0.)))",
    ca.OP_OR: "TRUE(({a} != SPLAT(0.)) | ({b} != SPLAT(0.)))",
    ca.OP_IF_ELSE_ZERO: "(vd)((vm){b} & ({a} != SPLAT(0.)))",
    # glibc's fmin/fmax: the smaller (larger) one, the second when equal (so signed zeros too), the
    # other operand when one is NaN
    ca.OP_FMIN: "SEL(({a} < {b}) | ({b} != {b}), {a}, {b})", ca.OP_FMAX: "SEL(({a} > {b}) | ({b} != {b}), {a}, {b})",
}

_NAMES = {getattr(ca, n): n for n in dir(ca) if n.startswith("OP_")}


def _literal(value: float) -> str:
    """A C literal of exactly ``value`` (hexadecimal floating point)."""
    if value != value:
        return "__builtin_nan(\"\")"
    if value in (float("inf"), float("-inf")):
        return "__builtin_inf()" if value > 0 else "(-__builtin_inf())"
    return float(value).hex()


def op_counts(fn: ca.Function) -> dict[str, int]:
    """Instructions of ``fn`` per CasADi operation name (e.g. ``{"OP_MUL": 1812, ...}``)."""
    counts: dict[str, int] = {}
    for k in range(fn.n_instructions()):
        name = _NAMES.get(fn.instruction_id(k), str(fn.instruction_id(k)))
        counts[name] = counts.get(name, 0) + 1
    return counts


def kernel_source(fn: ca.Function, name: str) -> str:
    """C function ``void name(const double *i0, ..., double *o0, ...)`` advancing a block of ``LANES``
    samples through ``fn`` (``vd``, ``vm``, ``SPLAT``, ``SEL``, ``TRUE``, ``LOAD``, ``STORE`` and the
    ``v_`` functions come from the including source); outputs are written in full (rows outside a
    sparse output's pattern as 0)."""
    if not fn.is_a("SXFunction"):
        raise CodegenError(f"{fn.name()}: the vector generator takes SX Functions, not {fn.class_name()}")
    for i in range(fn.n_in()):
        if not fn.sparsity_in(i).is_dense():
            raise CodegenError(f"{fn.name()}: input {i} is sparse")
    rows_out = [fn.sparsity_out(i).row() for i in range(fn.n_out())]
    params = [f"const double *restrict i{i}" for i in range(fn.n_in())]
    params += [f"double *restrict o{i}" for i in range(fn.n_out())]
    body: list[str] = []
    current: dict[int, str] = {}  # work-vector slot -> the local that holds it now
    written: list[set[int]] = [set() for _ in range(fn.n_out())]
    for k in range(fn.n_instructions()):
        op = fn.instruction_id(k)
        args, outs = fn.instruction_input(k), fn.instruction_output(k)
        if op == ca.OP_OUTPUT:
            o, nz = outs
            body.append(f"STORE(o{o} + {rows_out[o][nz]} * LANES, {current[args[0]]});")
            written[o].add(rows_out[o][nz])
            continue
        if op == ca.OP_INPUT:
            expr = f"LOAD(i{args[0]} + {args[1]} * LANES)"
        elif op == ca.OP_CONST:
            expr = f"SPLAT({_literal(fn.instruction_constant(k))})"
        elif op in MATH_FUNCTIONS:
            operands = [current[a] for a in args[: 2 if op in _BINARY_MATH else 1]]
            expr = f"v_{MATH_FUNCTIONS[op]}({', '.join(operands)})"
        elif op in _EXPRESSIONS:
            expr = _EXPRESSIONS[op].format(a=current[args[0]], b=current[args[1]] if len(args) > 1 else "")
        else:
            raise CodegenError(f"{fn.name()}: operation {_NAMES.get(op, op)} is not supported by the vector generator")
        body.append(f"const vd w{k} = {expr};")
        current[outs[0]] = f"w{k}"
    for o in range(fn.n_out()):
        body += [f"STORE(o{o} + {r} * LANES, SPLAT(0.));" for r in range(fn.size1_out(o)) if r not in written[o]]
    lines = "\n".join("  " + s for s in body)
    return f"static void {name}({', '.join(params)})\n{{\n{lines}\n}}\n"
