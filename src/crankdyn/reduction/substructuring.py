"""Two-level dynamic substructuring with load-dependent Ritz vectors (CRANKSYM §3.1–3.2).

Level 1 (eq. 1–6). The crankshaft is cut at the mid-plane of every main bearing into the nose,
the bays and the tail. The retained set ``₁U_r`` holds the DOF of the cut interfaces and of the
bearing centreline points (left / middle / right); everything else is internal to one
substructure ℓ and is expressed as (eq. 4)

    U_i^ℓ = X^ℓ u^ℓ + T^ℓ U_r,     T^ℓ = −(K_ii^ℓ)⁻¹ K_ir^ℓ

with ``X^ℓ`` the Ritz vectors (Table 1) of the substructure with its interface fixed, from
its share of the load vectors. Level 2 (eq. 9–10). The level-1 coordinates
``₁u = {u^ℓ, ₁U_r}`` are split again into ``₂U_r`` = the left / middle / right points of every
bearing (the DOF the bearing model needs) and ``₂U_i`` = everything else, and ``₂U_i`` is
Ritz-reduced once more with the level-1 reduced loads. The final basis is ``T = T₁ T₂``
(``n_dof x (n_points·6 + n_vectors)``); :meth:`ReducedModel.reconstruct` applies it.

Load vectors for the substructures. The bearing reactions act on retained DOF, so inside a
substructure with its interface fixed they appear only as the inertia of the interface
motion. That inertia is dominated by rigid-body motion of the substructure, so the rigid-body
inertia loads ``M R`` (R: the six rigid-body motions) are appended to the spatial loads
(``interface_inertia=True``, the default); the benefit is measured in
``tests/verification/test_reduction_substructuring.py`` (V6 beam, frequencies below 2 kHz:
28 % error without them, 2.5 % with them at 20 vectors per level, measured on the beam
before its web calibration).

How many vectors. CRANKSYM found 20 per level enough; on crankdyn's V6 models the level-2
count decides the accuracy (13 load vectors leave room for only 1.5 Krylov blocks at 20):
V6 beam 5.1 % / 0.75 % / 0.56 % with 20 / 30 / 40 level-2 vectors, V6 solid (32k DOF)
16 % / 0.36 % with 20 / 40, for the frequencies below 2 kHz. Pass ``n_vectors=(20, 40)``
for 1 % accuracy of the frequencies; the harmonic response to 3 kHz within 1 % needs 20/50
(V6 beam, tests/verification/test_reduction_substructuring.py, which also shows that no
basis of this type with 20 level-2 vectors reaches it on that model).

Support-aware level 2 (``supports``). The bearing points are retained, so any support
springs on them act on retained DOF only, and Table 1 on the interior with the bearing points
*fixed* sees the interface motion only through the rigid-body inertia loads. Given the support
stiffness ``K_s`` (the block springs), level 2 instead runs Table 1 on the level-1 model *on
its supports* (``K₁ + K_s``; a singular one, e.g. without axial springs, gets the automatic
shift of :mod:`crankdyn.reduction.ritz`) from the loads that act on ``₂U_i``, and keeps of
every block only its part orthogonal to the constraint modes, ``Y_i − T₂ Y_r`` (which equals
``K_ii⁻¹(M Y_prev)_i``: the fixed-interface static response to the inertia of the supported
model's previous block, so still a load-dependent Ritz vector). The first block stays the
exact static block ``K_ii⁻¹F_i``, so statics are exact for *any* support. On the V6 beam this
reaches 1 % to 3 kHz with 20/28 vectors instead of 20/50.

Shift-invert blocks (``shifts``, Hz). After the static block, the blocks are
``(K − σM)⁻¹ M X`` with σ = (2πf)², in turn for each shift (a rational Krylov space; the
matrix is indefinite for σ inside the spectrum and is LU-factorised once per shift). With the
supports, one shift at 900 Hz brings the V6 beam to 1 % with 20/24; without them shifts do
not help (20/20: 5.1 % → 3.6 % on the frequencies, the response error stays 14 %).
The within-block Gram–Schmidt takes the largest remaining vector first, so a truncated last
block keeps its most informative directions.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp

from crankdyn.errors import ConfigError, ReductionError
from crankdyn.fe.structure import COMPONENTS, Structure
from crankdyn.reduction.base import (
    check_gram,
    complement,
    factorize,
    factorize_indefinite,
    submatrix,
)
from crankdyn.reduction.loads import bearing_points, point_dofs, rigid_body_modes
from crankdyn.reduction.ritz import _orthonormalize_block, block_ritz, shifted_solver

#: Nodes closer than this fraction of the shaft length to a mid-bearing plane lie on the cut.
PLANE_TOL = 1e-7
#: A load column smaller than this fraction of the largest on a substructure counts as zero.
ZERO_LOAD = 1e-12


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
    pattern = (abs(structure.stiffness) + abs(structure.mass)).tocoo()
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
    retained, labels = split_at_bearings(structure, keep)
    K, M = sp.csr_matrix(structure.stiffness), sp.csr_matrix(structure.mass)
    pattern = sp.csr_matrix(abs(K) + abs(M))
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
        T = -np.asarray(solve(submatrix(K, interior, retained[adjacent]).toarray()))
        T = T.reshape(interior.size, adjacent.size)
        X = _substructure_ritz(submatrix(M, interior, interior), solve, loads[interior],
                               n_vectors, f"substructure {label}")
        cols = np.arange(next_col, next_col + X.shape[1])
        next_col += X.shape[1]
        subs.append(Substructure(interior, adjacent, X, T, cols))
    return LevelOne(retained=retained, substructures=tuple(subs))


def _substructure_ritz(M, solve, F: np.ndarray, n: int, what: str, *, later=(),
                       krylov: bool = True) -> np.ndarray:
    F = _nonzero_columns(F)
    if F.shape[1] > n:
        raise ConfigError(
            "n_vectors", f"{what} carries {F.shape[1]} load vectors, more than n_vectors = {n}"
        )
    if F.shape[1] == 0:
        return np.zeros((F.shape[0], 0))
    if krylov:
        X = block_ritz(M, solve, F, n, dependent_loads="deflate", later=later)
    else:  # the static block only
        X = _orthonormalize_block(M, np.asarray(solve(F)), np.zeros((F.shape[0], 0)))
    check_gram(X.T @ np.asarray(M @ X), orthonormal=slice(None), what=f"{what} Ritz vectors")
    return X


def _nonzero_columns(F: np.ndarray) -> np.ndarray:
    return F[:, _nonzero_mask(F)]


def _nonzero_mask(F: np.ndarray) -> np.ndarray:
    size = np.max(np.abs(F), axis=0) if F.size else np.zeros(F.shape[1])
    top = float(size.max()) if size.size else 0.0
    return size > ZERO_LOAD * top if top > 0 else np.zeros(F.shape[1], dtype=bool)


def two_level_ritz(
    structure: Structure,
    loads: np.ndarray,
    points: list[str],
    n_vectors: int | tuple[int, int] = 20,
    *,
    interface_inertia: bool = True,
    supports: Any = None,
    shifts: Sequence[float] = (),
) -> tuple[np.ndarray, np.ndarray, dict]:
    """Two-level Ritz basis ``T = T₁T₂`` of a crankshaft structure.

    Returns
    -------
    (T, retained_dofs, info)
        ``T`` is ``n_dof x (r + n)``: the first ``r`` columns are the constraint modes of the
        retained point DOF ``retained_dofs`` (``₂U_r``, eq. 9), the rest the level-2 Ritz
        vectors (M-orthonormal). ``info`` has the sizes of both levels.

    ``n_vectors`` is the number of Ritz vectors per substructure and at level 2, or a pair
    ``(level 1, level 2)``. ``supports`` (``n_dof x n_dof`` stiffness acting on the retained
    point DOF only, e.g. the block springs) and ``shifts`` (frequencies [Hz]) select the
    support-aware / shift-invert level-2 variants of the module docstring.
    """
    n1, n2 = (n_vectors, n_vectors) if np.ndim(n_vectors) == 0 else tuple(n_vectors)
    keep = np.concatenate(list(point_dofs(structure, points).values()))
    sigmas = _shift_eigenvalues(shifts)
    S = None if supports is None else _support_block(supports, keep, structure.n_dof)
    F = loads
    if interface_inertia:
        F = np.column_stack([_inertia_loads(structure), loads])
    one = level_one(structure, F, keep, int(n1))
    M1, K1 = one.project(structure.mass), one.project_stiffness(structure.stiffness)
    pos2 = np.searchsorted(one.retained, keep)  # ₂U_r inside ₁u (₁U_r is sorted, first)
    inner = complement(pos2, one.size)
    Kii, Mii = K1[np.ix_(inner, inner)], M1[np.ix_(inner, inner)]
    solve2 = factorize(Kii, what="level-2 internal stiffness")
    T2c = -np.asarray(solve2(K1[np.ix_(inner, pos2)])).reshape(inner.size, pos2.size)
    if S is None:
        later = [factorize_indefinite(Kii - s * Mii, what=f"level-2 K - σM (σ = {s:.4g})")
                 for s in sigmas]
        X2 = _substructure_ritz(Mii, solve2, one.project_load(F)[inner], int(n2), "level 2",
                                later=later)
    else:
        K1s = K1.copy()
        K1s[np.ix_(pos2, pos2)] += S
        X2 = _supported_ritz(M1, K1s, pos2, inner, solve2, T2c, one.project_load(loads),
                             int(n2), sigmas)
    T2 = np.zeros((one.size, pos2.size + X2.shape[1]))
    T2[pos2, np.arange(pos2.size)] = 1.0
    T2[inner, : pos2.size] = T2c
    T2[inner, pos2.size:] = X2
    info = {
        "level1_size": one.size,
        "level1_retained": int(one.retained.size),
        "level1_vectors": [int(s.X.shape[1]) for s in one.substructures],
        "level2_vectors": int(X2.shape[1]),
        "n_substructures": len(one.substructures),
        "level2_supports": S is not None,
        "level2_shifts_hz": [float(f) for f in shifts],
    }
    return one.expand(T2), keep, info


def _shift_eigenvalues(shifts: Sequence[float]) -> list[float]:
    """Shift frequencies [Hz] -> σ = (2πf)²; ConfigError for a bad one."""
    out = []
    for k, f in enumerate(shifts):
        if not (isinstance(f, int | float | np.floating | np.integer) and np.isfinite(f)
                and f >= 0):
            raise ConfigError(f"reduction.shifts[{k}]", f"must be a finite frequency >= 0 Hz, "
                              f"got {f!r}")
        out.append(float((2.0 * np.pi * f) ** 2))
    return out


def _support_block(supports: Any, keep: np.ndarray, n_dof: int) -> np.ndarray:
    """The ``keep x keep`` block of a support stiffness that may act on ``keep`` only."""
    A = sp.csr_matrix(supports, dtype=float)
    if A.shape != (n_dof, n_dof):
        raise ConfigError("supports", f"must be n_dof x n_dof = {n_dof} x {n_dof}, got "
                          f"{A.shape}")
    A = A.tocoo()
    on_keep = np.zeros(n_dof, dtype=bool)
    on_keep[keep] = True
    if A.nnz and not (np.all(on_keep[A.row]) and np.all(on_keep[A.col])):
        raise ConfigError("supports", "springs may act only on the retained bearing-point DOF")
    block = A.tocsr()[keep][:, keep].toarray()
    if not np.all(np.isfinite(block)) or not np.allclose(block, block.T, rtol=1e-12, atol=0):
        raise ConfigError("supports", "support stiffness must be finite and symmetric")
    if block.size and np.linalg.eigvalsh(0.5 * (block + block.T))[0] < -1e-12 * max(
            float(np.abs(block).max()), 1e-300):
        raise ConfigError("supports", "support stiffness must be positive semi-definite")
    return block


def _supported_ritz(M1, K1s, pos2, inner, solve2, T2c, F1, n2: int, sigmas) -> np.ndarray:
    """Level-2 vectors of the level-1 model on its supports (module docstring).

    The first block is the exact fixed-interface static block ``K_ii⁻¹ F_i`` (Table 1 step 3);
    the later ones are the Table-1 blocks of the supported model ``K_s`` (``(K_s − σM)⁻¹``
    with shifts), each with its constraint-mode part removed, ``Y_i − T₂ Y_r`` (which equals
    ``K_ii⁻¹ (M Y_prev)_i``), so that ``span{T₂ columns, X} = span{T₂, supported Ritz}``.
    """
    Mii = M1[np.ix_(inner, inner)]
    X = _substructure_ritz(Mii, solve2, F1[inner], n2, "level 2", krylov=False)
    static, _ = shifted_solver(M1, K1s, None)
    later = [factorize_indefinite(K1s - s * M1, what=f"supported K - σM (σ = {s:.4g})")
             for s in sigmas] or [static]
    F1 = F1[:, _nonzero_mask(F1[inner])]  # loads on retained DOF only: exact via T₂ statics
    blocks = [_orthonormalize_block(M1, np.asarray(static(F1)), np.zeros((M1.shape[0], 0)))]
    while X.shape[1] < n2 and sum(b.shape[1] for b in blocks) < M1.shape[0]:
        step = later[(len(blocks) - 1) % len(later)]
        Y = _orthonormalize_block(M1, np.asarray(step(M1 @ blocks[-1])), np.hstack(blocks))
        if Y.shape[1] == 0:
            break  # invariant subspace of the supported model
        blocks.append(Y)
        P = _orthonormalize_block(Mii, Y[inner] - T2c @ Y[pos2], X)
        X = np.hstack([X, P[:, : n2 - X.shape[1]]])
    check_gram(X.T @ (Mii @ X), orthonormal=slice(None), what="level-2 support-aware vectors")
    return X


def _inertia_loads(structure: Structure) -> np.ndarray:
    MR = np.asarray(structure.mass @ rigid_body_modes(structure))
    scale = np.max(np.abs(MR), axis=0)
    if np.any(scale == 0.0):
        raise ReductionError("structure has a rigid-body motion without mass")
    return MR / scale


def one_level_ritz(
    structure: Structure,
    loads: np.ndarray,
    points: list[str],
    n_vectors: int = 20,
    *,
    interface_inertia: bool = True,
) -> tuple[np.ndarray, np.ndarray, dict]:
    """Single-level variant: the same final basis type as :func:`two_level_ritz`
    (constraint modes of the bearing points + Ritz vectors of the rest with them fixed), built
    on the whole structure at once, without the level-1 substructures.

    Cheaper than two levels when the cut interfaces are large (solid models: every cut
    interface DOF costs a solve at level 1) and at least as accurate (level 1 is skipped).
    """
    keep = np.concatenate(list(point_dofs(structure, points).values()))
    F = np.column_stack([_inertia_loads(structure), loads]) if interface_inertia else loads
    inner = complement(keep, structure.n_dof)
    K = sp.csr_matrix(structure.stiffness)
    solve = factorize(submatrix(K, inner, inner), what="stiffness with the bearing points fixed")
    T = np.zeros((structure.n_dof, keep.size))
    T[keep, np.arange(keep.size)] = 1.0
    T[inner] = -np.asarray(solve(submatrix(K, inner, keep).toarray())).reshape(inner.size, -1)
    X = _substructure_ritz(submatrix(structure.mass, inner, inner), solve, F[inner],
                           int(n_vectors), "structure")
    Phi = np.zeros((structure.n_dof, X.shape[1]))
    Phi[inner] = X
    return np.hstack([T, Phi]), keep, {"level2_vectors": int(X.shape[1])}
