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
from typing import Any

import numpy as np
import scipy.sparse as sp

from crankdyn.errors import ConfigError, ReductionError
from crankdyn.fe.structure import Structure
from crankdyn.reduction.base import check_gram, complement, condense, submatrix
from crankdyn.reduction.factorize import factorize, factorize_indefinite
from crankdyn.reduction.guyan import constraint_modes
from crankdyn.reduction.level_one import (
    PLANE_TOL,
    LevelOne,
    Substructure,
    level_one,
    split_at_bearings,
)
from crankdyn.reduction.loads import point_dofs, rigid_body_modes
from crankdyn.reduction.ritz import (
    ZERO_LOAD,
    _orthonormalize_block,
    krylov_blocks,
    nonzero_mask,
    restrained_ritz,
    shifted_solver,
)

__all__ = ["PLANE_TOL", "ZERO_LOAD", "LevelOne", "Substructure", "level_one",
           "one_level_ritz", "split_at_bearings", "two_level_ritz"]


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
    F = np.column_stack([_inertia_loads(structure), loads]) if interface_inertia else loads
    one = level_one(structure, F, keep, int(n1))
    T2 = _level_two(structure, one, keep, F, loads, int(n2), S, sigmas)
    info = {
        "level1_size": one.size,
        "level1_retained": int(one.retained.size),
        "level1_vectors": [int(s.X.shape[1]) for s in one.substructures],
        "level2_vectors": int(T2.shape[1] - keep.size),
        "n_substructures": len(one.substructures),
        "level2_supports": S is not None,
        "level2_shifts_hz": [float(f) for f in shifts],
    }
    return one.expand(T2), keep, info


def _level_two(structure: Structure, one: LevelOne, keep: np.ndarray, F: np.ndarray,
               loads: np.ndarray, n2: int, S: np.ndarray | None,
               sigmas: list[float]) -> np.ndarray:
    """``T₂`` (eq. 9–10, ``₁u x (r + n)``): the constraint modes of ``₂U_r = keep`` inside
    ``₁u``, then the level-2 Ritz vectors of ``₂U_i`` (from the level-1 loads ``F``; on the
    supports ``S`` from ``loads``, :func:`_supported_ritz`, when ``S`` is given)."""
    M1, K1 = one.project(structure.mass), one.project_stiffness(structure.stiffness)
    pos2 = np.searchsorted(one.retained, keep)  # ₂U_r inside ₁u (₁U_r is sorted, first)
    inner = complement(pos2, one.size)
    Kii, Mii = K1[np.ix_(inner, inner)], M1[np.ix_(inner, inner)]
    solve2 = factorize(Kii, what="level-2 internal stiffness")
    T2c = condense(solve2, K1[np.ix_(inner, pos2)])
    if S is None:
        later = [factorize_indefinite(Kii - s * Mii, what=f"level-2 K - σM (σ = {s:.4g})")
                 for s in sigmas]
        X2 = restrained_ritz(Mii, solve2, one.project_load(F)[inner], n2, "level 2",
                             later=later)
    else:
        K1s = K1.copy()
        K1s[np.ix_(pos2, pos2)] += S
        X2 = _supported_ritz(M1, K1s, pos2, inner, solve2, T2c, one.project_load(loads), n2,
                             sigmas)
    T2 = np.zeros((one.size, pos2.size + X2.shape[1]))
    T2[pos2, np.arange(pos2.size)] = 1.0
    T2[inner, : pos2.size] = T2c
    T2[inner, pos2.size:] = X2
    return T2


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
    X = restrained_ritz(Mii, solve2, F1[inner], n2, "level 2", krylov=False)
    static, _ = shifted_solver(M1, K1s, None)
    later = [factorize_indefinite(K1s - s * M1, what=f"supported K - σM (σ = {s:.4g})")
             for s in sigmas] or [static]
    F1 = F1[:, nonzero_mask(F1[inner])]  # loads on retained DOF only: exact via T₂ statics
    blocks = krylov_blocks(M1, static, F1, later)  # Table 1 on the supported model
    spanned = next(blocks).shape[1]  # its static block: in span{T₂, X} already
    while X.shape[1] < n2 and spanned < M1.shape[0]:
        Y = next(blocks, None)
        if Y is None:
            break  # invariant subspace of the supported model
        spanned += Y.shape[1]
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
    T = constraint_modes(K, keep, solve=solve)
    X = restrained_ritz(submatrix(structure.mass, inner, inner), solve, F[inner],
                        int(n_vectors), "structure")
    Phi = np.zeros((structure.n_dof, X.shape[1]))
    Phi[inner] = X
    return np.hstack([T, Phi]), keep, {"level2_vectors": int(X.shape[1])}
