"""Constant-matrix linear fractional transformations (LFTs) in real scalar parameters, and their arithmetic.

An :class:`LFT` represents a matrix function of the normalised parameters delta in [-1, 1]^n,

    F(delta) = D + C Delta (I - A Delta)^-1 B,   Delta = diag(delta_{k(1)}, ..., delta_{k(m)}),

where ``channels[j]`` = k(j) names the parameter on channel j (an upper LFT in the sense of Zhou, Doyle
and Glover, *Robust and Optimal Control*, 1996, Ch. 10). Sums, products and inverses of LFTs are LFTs
(ibid. Sec. 10.2); :meth:`LFT.reduced` removes the channels no input reaches and the channels no output
sees by the structured Kalman decomposition of Beck and D'Andrea (*Minimality, controllability and
observability for uncertain systems*, ACC 1997): the smallest direct sum of per-parameter subspaces that
holds the range of B and is invariant under A, then the same for the transpose. It is exact up to the rank
tolerance, and minimal as a realisation in non-commuting parameters; with commuting real scalars it is
near-minimal (a commuting realisation can sometimes be smaller).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg

__all__ = ["LFT", "constant", "parameter", "stack"]

RANK_TOL = 1e-10  # relative singular-value threshold of the reductions


@dataclass(frozen=True)
class LFT:
    """F(delta) = D + C Delta (I - A Delta)^-1 B with Delta = diag(delta[channels]) (module doc)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    channels: tuple[int, ...]

    @property
    def shape(self) -> tuple[int, int]:
        """(outputs, inputs) of the matrix function."""
        return self.D.shape

    def block_sizes(self, n_parameters: int) -> list[int]:
        """How many channels each parameter 0 .. n_parameters - 1 occupies (its repetition)."""
        counts = np.bincount(np.asarray(self.channels, dtype=int), minlength=n_parameters)
        return [int(c) for c in counts[:n_parameters]]

    def __call__(self, delta: Sequence[float]) -> np.ndarray:
        """The matrix F(delta) (``delta`` indexed by parameter)."""
        if not self.channels:
            return self.D.copy()
        Delta = np.diag(np.asarray(delta, dtype=float)[list(self.channels)])
        m = len(self.channels)
        return self.D + self.C @ Delta @ np.linalg.solve(np.eye(m) - self.A @ Delta, self.B)

    def __add__(self, other: LFT) -> LFT:
        return LFT(scipy.linalg.block_diag(self.A, other.A), np.vstack([self.B, other.B]),
                   np.hstack([self.C, other.C]), self.D + other.D, self.channels + other.channels)

    def __neg__(self) -> LFT:
        return LFT(self.A, self.B, -self.C, -self.D, self.channels)

    def __sub__(self, other: LFT) -> LFT:
        return self + (-other)

    def scaled(self, factor: float) -> LFT:
        """factor * F."""
        return LFT(self.A, self.B, factor * self.C, factor * self.D, self.channels)

    def __matmul__(self, other: LFT) -> LFT:
        """The product F_self(delta) F_other(delta) (``other`` acts first)."""
        m1, m2 = len(self.channels), len(other.channels)
        A = np.block([[other.A, np.zeros((m2, m1))], [self.B @ other.C, self.A]])
        B = np.vstack([other.B, self.B @ other.D])
        C = np.hstack([self.D @ other.C, self.C])
        return LFT(A, B, C, self.D @ other.D, other.channels + self.channels)

    def inverse(self) -> LFT:
        """F(delta)^-1, for square F with D = F(0) invertible."""
        Dinv = np.linalg.inv(self.D)
        return LFT(self.A - self.B @ Dinv @ self.C, self.B @ Dinv, -Dinv @ self.C, Dinv, self.channels)

    def balanced(self) -> LFT:
        """The same LFT with each channel scaled so that its row of [A B] and its column of [A; C] have
        equal norms (a diagonal scaling commutes with Delta)."""
        if not self.channels:
            return self
        rows = np.linalg.norm(np.hstack([self.A, self.B]), axis=1)
        cols = np.linalg.norm(np.vstack([self.A, self.C]), axis=0)
        t = np.where((rows > 0) & (cols > 0), np.sqrt(rows / np.where(cols > 0, cols, 1.0)), 1.0)
        return LFT(self.A * (t[None, :] / t[:, None]), self.B / t[:, None], self.C * t[None, :], self.D, self.channels)

    def reduced(self) -> LFT:
        """An equivalent LFT without unreachable or unobservable channels (module doc)."""
        lft = self.balanced()
        while True:
            before = len(lft.channels)
            lft = _transpose(_reachable_part(_transpose(_reachable_part(lft))))
            if len(lft.channels) == before:
                return lft


def constant(value: np.ndarray | float) -> LFT:
    """A matrix (or scalar) independent of delta."""
    D = np.atleast_2d(np.asarray(value, dtype=float))
    return LFT(np.zeros((0, 0)), np.zeros((0, D.shape[1])), np.zeros((D.shape[0], 0)), D, ())


def parameter(index: int, centre: float = 0.0, half_width: float = 1.0) -> LFT:
    """The scalar centre + half_width * delta_index."""
    return LFT(np.zeros((1, 1)), np.ones((1, 1)), np.full((1, 1), float(half_width)),
               np.full((1, 1), float(centre)), (int(index),))


def stack(entries: Sequence[Sequence[LFT | None]]) -> LFT:
    """The matrix LFT whose (i, j) entry is the scalar LFT ``entries[i][j]`` (None: zero)."""
    rows, cols = len(entries), len(entries[0])
    As, Bs, Cs, chans = [], [], [], []
    D = np.zeros((rows, cols))
    for i, row in enumerate(entries):
        for j, e in enumerate(row):
            if e is None:
                continue
            D[i, j] = e.D[0, 0]
            if not e.channels:
                continue
            m = len(e.channels)
            As.append(e.A)
            b = np.zeros((m, cols))
            b[:, j] = e.B[:, 0]
            c = np.zeros((rows, m))
            c[i, :] = e.C[0, :]
            Bs.append(b)
            Cs.append(c)
            chans.extend(e.channels)
    if not chans:
        return constant(D)
    return LFT(scipy.linalg.block_diag(*As), np.vstack(Bs), np.hstack(Cs), D, tuple(chans)).reduced()


def _orth(X: np.ndarray, scale: float) -> np.ndarray:
    """Orthonormal basis of the range of X (singular values above RANK_TOL * scale)."""
    if X.size == 0 or scale <= 0.0:
        return np.zeros((X.shape[0], 0))
    U, s, _ = np.linalg.svd(X, full_matrices=False)
    return U[:, s > RANK_TOL * scale]


def _reachable_part(lft: LFT) -> LFT:
    """The LFT restricted to its structured reachable subspace: the smallest V = V_1 + ... + V_n (V_k in
    the channels of parameter k) that contains the range of B and A V (Beck and D'Andrea's Kalman
    decomposition of an uncertain system). V is invariant under A and Delta, so the restriction is exact."""
    ch = np.asarray(lft.channels, dtype=int)
    blocks = [np.flatnonzero(ch == k) for k in sorted(set(lft.channels))]
    # rank decisions relative to each block's own signals (entries of a Jacobian span many decades)
    scales = [np.linalg.norm(np.hstack([lft.A[idx], lft.B[idx]]), 2) for idx in blocks]
    bases = [_orth(lft.B[idx], s) for idx, s in zip(blocks, scales, strict=True)]
    grown = True
    while grown:
        grown = False
        V = np.zeros((len(ch), sum(q.shape[1] for q in bases)))
        col = 0
        for idx, q in zip(blocks, bases, strict=True):
            V[idx, col:col + q.shape[1]] = q
            col += q.shape[1]
        AV = lft.A @ V
        for i, (idx, s) in enumerate(zip(blocks, scales, strict=True)):
            q = bases[i]
            new = AV[idx] - q @ (q.T @ AV[idx])
            extra = _orth(new, s)
            if extra.shape[1]:
                bases[i] = _orth(np.hstack([q, extra]), 1.0)
                grown = bases[i].shape[1] > q.shape[1] or grown
    if sum(q.shape[1] for q in bases) == len(ch):
        return lft
    T = scipy.linalg.block_diag(*bases) if bases else np.zeros((0, 0))
    order = np.concatenate(blocks) if blocks else np.zeros(0, dtype=int)
    T_full = np.zeros((len(ch), T.shape[1]))
    T_full[order] = T
    channels = tuple(int(ch[idx[0]]) for idx, q in zip(blocks, bases, strict=True) for _ in range(q.shape[1]))
    return LFT(T_full.T @ lft.A @ T_full, T_full.T @ lft.B, lft.C @ T_full, lft.D, channels)


def _transpose(lft: LFT) -> LFT:
    return LFT(lft.A.T, lft.C.T, lft.B.T, lft.D.T, lft.channels)
