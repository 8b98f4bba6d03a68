"""Closing and breaking a :class:`~criteria.types.LinearLoop` by signal names.

Interconnection (the convention of ``criteria/types.py``): plant and controller side by side, every
input additive, ``w = M z + r`` with ``w = [plant inputs; controller inputs]`` and
``z = [plant outputs; controller outputs]``; ``M`` routes each controller output to the plant input
of the same name and each plant output to the controller input of the same name, with a *positive*
sign (the controller carries its own sign). Controller inputs with no plant output of their name are
references; plant inputs no controller output drives are external (disturbance) inputs.

Breaking the loop at a plant input (actuator) cuts the path from the controller output of that
name; breaking it at a plant output (sensor) cuts the path into the controller input of that name.
The loop gain returned is in the *negative* feedback convention, ``L = -(cut-end response to an
injection at the cut)``, so that the closed loop is ``1 + L`` (a plant ``P`` with controller ``-1``
gives ``L = P``). All other loops stay closed.

The algebra is plain numpy (about 0.05 ms per break point against 0.4 ms for ``control.feedback``
and 1.2 ms for ``control.interconnect``, docs/stack.md); tests and the benchmark check it
against loop gains built with ``control.feedback``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import control
import numpy as np

if TYPE_CHECKING:   # the loop type's methods call this module: a run-time import back would be a cycle
    from .types import LinearLoop

__all__ = ["Interconnection", "break_points", "interconnect_all", "closed_loop", "loop_gain_matrices",
           "multi_loop_gain_matrices", "loop_gain"]


@dataclass(frozen=True)
class Interconnection:
    """State-space matrices of the closed (or partly closed) loop with names, SI units."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    inputs: list[str]
    outputs: list[str]
    states: list[str]

    def statespace(self) -> control.StateSpace:
        """The same system as a named ``control.StateSpace`` (time in s, signals in their SI units)."""
        return control.ss(self.A, self.B, self.C, self.D, inputs=self.inputs, outputs=self.outputs,
                          states=self.states)


def _routing(loop: LinearLoop) -> tuple[np.ndarray, list[str], list[str]]:
    """The routing matrix ``M`` (w = M z) and the names of ``w`` and ``z``."""
    p, k = loop.plant, loop.controller
    w_names = list(p.input_labels) + list(k.input_labels)
    z_names = list(p.output_labels) + list(k.output_labels)
    n_pu, n_py = p.ninputs, p.noutputs
    M = np.zeros((len(w_names), len(z_names)))
    for j, name in enumerate(k.output_labels):
        if name in p.input_labels:
            M[p.input_labels.index(name), n_py + j] = 1.0
    for i, name in enumerate(k.input_labels):
        if name in p.output_labels:
            M[n_pu + i, p.output_labels.index(name)] = 1.0
    return M, w_names, z_names


def break_points(loop: LinearLoop) -> list[str]:
    """Names at which the loop can be broken: driven plant inputs, then plant outputs that are fed back.

    Parameters
    ----------
    loop : LinearLoop
        The loop: plant and controller with named signals.

    Returns
    -------
    list of str
        Plant input names, then plant output names.
    """
    p, k = loop.plant, loop.controller
    return [u for u in p.input_labels if u in k.output_labels] + [y for y in p.output_labels if y in k.input_labels]


def _block_diag(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    # scipy.linalg.block_diag costs 0.2 ms a call (array-API dispatch); this is a few microseconds
    out = np.zeros((a.shape[0] + b.shape[0], a.shape[1] + b.shape[1]))
    out[: a.shape[0], : a.shape[1]] = a
    out[a.shape[0]:, a.shape[1]:] = b
    return out


def _close(loop: LinearLoop, M: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Close ``w = M z + r``: matrices from ``r`` (all inputs) to ``z`` (all outputs)."""
    p, k = loop.plant, loop.controller
    A0, B0, C0, D0 = (_block_diag(a, b) for a, b in ((p.A, k.A), (p.B, k.B), (p.C, k.C), (p.D, k.D)))
    lhs = np.eye(D0.shape[0]) - D0 @ M
    try:
        F = np.linalg.solve(lhs, np.concatenate([C0, D0], axis=1))  # (I - D0 M)^-1 [C0 D0]
    except np.linalg.LinAlgError:
        raise ValueError("algebraic loop is ill-posed: I - D M is singular") from None
    FC, FD = F[:, : C0.shape[1]], F[:, C0.shape[1]:]
    BM = B0 @ M
    return A0 + BM @ FC, B0 + BM @ FD, FC, FD


def _states(loop: LinearLoop) -> list[str]:
    return list(loop.plant.state_labels) + list(loop.controller.state_labels)


def interconnect_all(loop: LinearLoop) -> Interconnection:
    """All loops closed; inputs are all plant and controller inputs (additive), outputs all outputs.

    Parameters
    ----------
    loop : LinearLoop
        The loop: plant and controller with named signals.

    Returns
    -------
    Interconnection
        The closed loop's matrices with its signal names.
    """
    M, w_names, z_names = _routing(loop)
    return Interconnection(*_close(loop, M), w_names, z_names, _states(loop))


def closed_loop(loop: LinearLoop) -> control.StateSpace:
    """The closed loop as a named ``control.StateSpace`` (inputs additive at every plant/controller input;
    outputs: plant outputs, then controller outputs).

    Parameters
    ----------
    loop : LinearLoop
        The loop: plant and controller with named signals.

    Returns
    -------
    control.StateSpace
        The closed loop with named inputs, outputs and states.
    """
    return interconnect_all(loop).statespace()


def _cut_indices(loop: LinearLoop, break_at: str) -> tuple[int, int]:
    """Indices (in ``w``, in ``z``) of the injection and the cut end of break point ``break_at``."""
    p, k = loop.plant, loop.controller
    if break_at in p.input_labels and break_at in k.output_labels:
        return p.input_labels.index(break_at), p.noutputs + k.output_labels.index(break_at)
    if break_at in p.output_labels and break_at in k.input_labels:
        return p.ninputs + k.input_labels.index(break_at), p.output_labels.index(break_at)
    raise ValueError(f"cannot break the loop at {break_at!r}; break points are {break_points(loop)}")


def multi_loop_gain_matrices(loop: LinearLoop, break_at: Sequence[str]) -> tuple[np.ndarray, ...]:
    """``(A, B, C, D)`` of the square loop gain L (negative-feedback convention) with the loop cut at
    every name of ``break_at`` at once (inputs and outputs in that order), other loops closed.

    Parameters
    ----------
    loop : LinearLoop
        The loop: plant and controller with named signals.
    break_at : sequence of str
        The actuator inputs or sensor outputs cut at once.

    Returns
    -------
    tuple
        ``(A, B, C, D)`` of L (time in s).
    """
    M, _, _ = _routing(loop)
    cuts = [_cut_indices(loop, name) for name in break_at]
    w, z = [c[0] for c in cuts], [c[1] for c in cuts]
    M[w, z] = 0.0
    A, B, C, D = _close(loop, M)
    return A, B[:, w], -C[z, :], -D[np.ix_(z, w)]


def loop_gain_matrices(loop: LinearLoop, break_at: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """``(A, b, c, d)`` of the SISO loop gain L (negative-feedback convention) broken at ``break_at``.

    Parameters
    ----------
    loop : LinearLoop
        The loop: plant and controller with named signals.
    break_at : str
        The actuator input or sensor output where the loop is broken.

    Returns
    -------
    tuple
        ``(A, b, c, d)`` of L (time in s).
    """
    A, B, C, D = multi_loop_gain_matrices(loop, [break_at])
    return A, B[:, 0], C[0, :], float(D[0, 0])


def loop_gain(loop: LinearLoop, break_at: str | Sequence[str]) -> control.StateSpace:
    """The loop gain L broken at ``break_at`` (one name: SISO; several: cut at once, square MIMO) as a
    named ``control.StateSpace`` (see module doc).

    Parameters
    ----------
    loop : LinearLoop
        The loop: plant and controller with named signals.
    break_at : str or sequence of str
        Where the loop is cut.

    Returns
    -------
    control.StateSpace
        The loop gain L.
    """
    names = [break_at] if isinstance(break_at, str) else list(break_at)
    A, B, C, D = multi_loop_gain_matrices(loop, names)
    return control.ss(A, B, C, D, inputs=names, outputs=names, states=_states(loop))
