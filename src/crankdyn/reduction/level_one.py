"""Level 1 of the two-level substructuring (CRANKSYM §3.1, eq. 1–6): the cut at the bearing
mid-planes and, per substructure, its constraint modes and Ritz vectors (the transformation
``T₁``); see :mod:`crankdyn.reduction.substructuring` for the method.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from crankdyn.errors import ConfigError
from crankdyn.fe.structure import COMPONENTS, Structure
from crankdyn.reduction.base import condense, submatrix
from crankdyn.reduction.factorize import factorize
from crankdyn.reduction.loads import bearing_points
from crankdyn.reduction.ritz import restrained_ritz

__all__ = ["PLANE_TOL", "LevelOne", "Substructure", "level_one", "split_at_bearings"]

#: Nodes closer than this fraction of the shaft length to a mid-bearing plane lie on the cut.
PLANE_TOL = 1e-7


@dataclass(frozen=True, eq=False)
class Substructure:
    """One level-1 substructure: its internal DOF and its part of ``T₁``.

    ``interior``: global DOF; ``adjacent``: positions in ``₁U_r`` of the retained DOF it
    couples to; ``X``: its Ritz vectors; ``T``: its constraint modes ``−K_ii⁻¹K_ia``;
    ``columns``: positions of its Ritz coordinates ``u^ℓ`` in ``₁u``.
    """

    interior: np.ndarray
    adjacent: np.ndarray
    X: np.ndarray
    T: np.ndarray
    columns: np.ndarray


@dataclass(frozen=True, eq=False)
class LevelOne:
    """Level-1 reduction: ``₁u = [₁U_r, u^0, u^1, ...]``."""

    retained: np.ndarray
    substructures: tuple[Substructure, ...]

    @property
    def size(self) -> int:
        """Number of level-1 coordinates."""
        return int(self.retained.size + sum(s.columns.size for s in self.substructures))

    def project(self, A: sp.spmatrix) -> np.ndarray:
        """``T₁ᵀ A T₁`` (dense), computed substructure by substructure."""
        r = self.retained
        A = sp.csr_matrix(A)
        out = np.zeros((self.size, self.size))
        out[: r.size, : r.size] = A[r][:, r].toarray()
        for s in self.substructures:
            rows = np.concatenate([s.interior, r[s.adjacent]])
            cols = np.concatenate([s.columns, s.adjacent])
            n_i, n_x, n_a = s.interior.size, s.X.shape[1], s.adjacent.size
            T_loc = np.zeros((n_i + n_a, n_x + n_a))
            T_loc[:n_i, :n_x] = s.X
            T_loc[:n_i, n_x:] = s.T
            T_loc[n_i:, n_x:] = np.eye(n_a)
            A_loc = A[rows][:, rows]
            G = T_loc.T @ np.asarray(A_loc @ T_loc)
            G[n_x:, n_x:] -= A_loc[n_i:, n_i:].toarray()  # the ₁U_r block is counted once
            out[np.ix_(cols, cols)] += G
        return 0.5 * (out + out.T)

    def project_stiffness(self, K: sp.spmatrix) -> np.ndarray:
        """``T₁ᵀ K T₁`` for the stiffness the constraint modes were built from (eq. 6).

        ``K_ii T = −K_ia`` makes the constraint modes K-orthogonal to the Ritz vectors and
        reduces the interface block to the Schur complement ``K_aa + K_ai T``, so only the
        small products are formed (same result as :meth:`project` to solver round-off,
        about half its cost on the solid V6).
        """
        r = self.retained
        K = sp.csr_matrix(K)
        out = np.zeros((self.size, self.size))
        out[: r.size, : r.size] = K[r][:, r].toarray()
        for s in self.substructures:
            K_ai = K[r[s.adjacent]][:, s.interior]
            out[np.ix_(s.adjacent, s.adjacent)] += np.asarray(K_ai @ s.T)
            X_K = np.asarray(K[s.interior][:, s.interior] @ s.X)
            out[np.ix_(s.columns, s.columns)] += s.X.T @ X_K
        return 0.5 * (out + out.T)

    def project_load(self, F: np.ndarray) -> np.ndarray:
        """``T₁ᵀ F``."""
        out = np.zeros((self.size, F.shape[1]))
        out[: self.retained.size] = F[self.retained]
        for s in self.substructures:
            out[s.columns] += s.X.T @ F[s.interior]
            out[s.adjacent] += s.T.T @ F[s.interior]
        return out

    def expand(self, Q: np.ndarray) -> np.ndarray:
        """``T₁ Q`` for ``Q`` (``size x k``)."""
        n_dof = int(self.retained.size + sum(s.interior.size for s in self.substructures))
        out = np.zeros((n_dof, Q.shape[1]))
        out[self.retained] = Q[: self.retained.size]
        for s in self.substructures:
            out[s.interior] = s.X @ Q[s.columns] + s.T @ Q[s.adjacent]
        return out


def split_at_bearings(structure: Structure, keep: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cut at every bearing mid-plane: ``(retained DOF ₁U_r, label of every DOF)``.

    Labels are 0 (nose), 1..n_b−1 (bays), n_b (tail); −1 for retained DOF. DOF of nodes on a
    mid-plane and ``keep`` are retained; any DOF still coupled (in ``K`` or ``M``) to a DOF of
    another substructure is moved to the retained set, so that the cut is valid for any mesh.
    """
    return _split(structure, keep, _coupling(structure))


def _coupling(structure: Structure) -> sp.csr_matrix:
    """Sparsity pattern of ``|K| + |M|``: which DOF couple."""
    return sp.csr_matrix(abs(structure.stiffness) + abs(structure.mass))


def _split(structure: Structure, keep: np.ndarray,
           pattern: sp.csr_matrix) -> tuple[np.ndarray, np.ndarray]:
    """:func:`split_at_bearings` with the coupling ``pattern`` given."""
    z_mid = np.sort([structure.coords[structure.node(f"bearing{i}.middle"), 2]
                     for i in _bearing_indices(structure)])
    z = structure.coords[:, 2]
    tol = PLANE_TOL * max(float(np.ptp(z)), 1e-12)
    node_label = np.searchsorted(z_mid, z - tol, side="left")
    on_plane = np.any(np.abs(z[:, None] - z_mid[None, :]) <= tol, axis=1)
    labels = np.full(structure.n_dof, -2, dtype=np.int64)
    for c in range(len(COMPONENTS)):
        col = structure.node_dofs[:, c]
        has = col >= 0
        labels[col[has]] = np.where(on_plane[has], -1, node_label[has])
    if np.any(labels == -2):
        raise ConfigError("structure.node_dofs", "some DOF belong to no node")
    labels[keep] = -1
    pattern = pattern.tocoo()
    li, lj = labels[pattern.row], labels[pattern.col]
    cross = (li >= 0) & (lj >= 0) & (li < lj)
    labels[pattern.row[cross]] = -1
    return np.flatnonzero(labels == -1), labels


def _bearing_indices(structure: Structure) -> list[int]:
    return sorted({int(name[7:].split(".")[0]) for name in bearing_points(structure)})


def level_one(
    structure: Structure, loads: np.ndarray, keep: np.ndarray, n_vectors: int
) -> LevelOne:
    """Build the level-1 reduction (eq. 2–6): constraint modes + Ritz vectors per substructure."""
    pattern = _coupling(structure)
    retained, labels = _split(structure, keep, pattern)
    K, M = sp.csr_matrix(structure.stiffness), sp.csr_matrix(structure.mass)
    subs, next_col = [], retained.size
    for label in range(int(labels.max()) + 1):
        interior = np.flatnonzero(labels == label)
        if interior.size == 0:
            continue
        touched = np.zeros(structure.n_dof, dtype=bool)
        touched[pattern[interior].indices] = True
        adjacent = np.flatnonzero(touched[retained])  # positions in ₁U_r, ascending
        what = f"substructure {label} stiffness with its interface fixed"
        solve = factorize(submatrix(K, interior, interior), what=what)
        T = condense(solve, submatrix(K, interior, retained[adjacent]))
        X = restrained_ritz(submatrix(M, interior, interior), solve, loads[interior],
                            n_vectors, f"substructure {label}")
        cols = np.arange(next_col, next_col + X.shape[1])
        next_col += X.shape[1]
        subs.append(Substructure(interior, adjacent, X, T, cols))
    return LevelOne(retained=retained, substructures=tuple(subs))
