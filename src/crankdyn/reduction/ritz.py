"""Load-dependent Ritz vectors, the block algorithm of CRANKSYM Table 1 (seed 000, §3).

The first block is the static response to the spatial load vectors, each later block the
static response to the inertia of the previous one (``K X_i = M X_{i-1}``); every block is
M-orthogonalised against all previous blocks twice (classical Gram–Schmidt with one
re-orthogonalisation), then within itself by modified Gram–Schmidt, dependent vectors are
deflated, and the rest M-normalised. The vectors span the block Krylov space
``K⁻¹F, (K⁻¹M)K⁻¹F, ...`` (Wilson, Yuan & Dickens 1982, Earthq. Eng. Struct. Dyn. 10:813).

Free-free stiffness. A free crankshaft has six rigid-body modes and a singular ``K``. When the
factorisation finds ``K`` singular and no ``shift`` is given, :func:`ritz_vectors` factorises
the shifted matrix ``K + σM`` (σ > 0), the spectral shift used for structures with rigid-body
modes in subspace iteration and Lanczos (Bathe, *Finite Element Procedures*, 1996, ch. 10
"shifting" and ch. 11). The vectors then span the Krylov space of ``(K + σM)⁻¹M``, which
contains the rigid-body modes excited by the loads; σ defaults to ``1e-6 · ‖K‖₁ / ‖M‖₁``
(a millionth of the top of the spectrum). The substructuring never needs the shift: every
substructure is restrained by its interface.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np
import scipy.sparse as sp

from crankdyn.errors import ConfigError, ReductionError
from crankdyn.reduction.base import Basis, check_gram, check_square_pair
from crankdyn.reduction.factorize import Solver, factorize

#: A vector whose M-norm falls below this fraction of its norm before orthogonalisation is
#: dependent on the previous ones and is deflated (dropped).
DEFLATION_TOL = 1e-8
#: Relative spectral shift ``σ = AUTO_SHIFT · ‖K‖₁/‖M‖₁`` for a singular (free-free) ``K``.
AUTO_SHIFT = 1e-6


def ritz_vectors(
    M: Any,
    K: Any,
    F: Any,
    n: int = 20,
    *,
    shift: float | None = None,
) -> np.ndarray:
    """Load-dependent M-orthonormal Ritz vectors (CRANKSYM Table 1).

    Parameters
    ----------
    M, K
        ``n_dof x n_dof`` symmetric mass and stiffness (sparse or dense); not modified.
    F
        ``n_dof x k`` block of independent spatial load vectors (``n_dof`` for ``k = 1``).
    n
        Number of vectors wanted (default 20, the number CRANKSYM found sufficient), ``n >= k``.
    shift
        σ: factorise ``K + σM`` instead of ``K``. ``None``: factorise ``K`` and, only if it is
        singular (free-free), apply the automatic shift of the module docstring.

    Returns
    -------
    numpy.ndarray
        ``Phi``, ``n_dof x n`` with ``Phiᵀ M Phi = I`` (checked to 1e-8). Fewer than ``n``
        columns only if the Krylov space is exhausted (then it is invariant: exact response).

    Raises
    ------
    ConfigError
        Bad shapes, ``n < k``, a zero load vector.
    ReductionError
        Rank-deficient loads, a singular ``K + σM``, or a basis failing its self-check.
    """
    return ritz_basis(M, K, F, n, shift=shift).T.copy()


def ritz_basis(
    M: Any, K: Any, F: Any, n: int = 20, *, shift: float | None = None
) -> Basis:
    """As :func:`ritz_vectors`, returned as a checked :class:`Basis` (``info["shift"]``)."""
    n_dof = check_square_pair(M, K)
    F = _load_block(F, n_dof)
    if not isinstance(n, int | np.integer) or n < F.shape[1]:
        raise ConfigError(
            "n", f"number of Ritz vectors must be an integer >= the {F.shape[1]} load vectors, "
            f"got {n}"
        )
    solve, sigma = shifted_solver(M, K, shift)
    Phi = block_ritz(M, solve, F, int(n), dependent_loads="raise")
    return Basis.checked(
        Phi, M, method="ritz", orthonormal=slice(None),
        info={"shift": sigma, "n_loads": F.shape[1], "n_vectors": Phi.shape[1]},
    )


def _load_block(F: Any, n_dof: int) -> np.ndarray:
    F = F.toarray() if sp.issparse(F) else np.array(F, dtype=float)
    if F.ndim == 1:
        F = F[:, None]
    if F.ndim != 2 or F.shape[0] != n_dof or F.shape[1] == 0:
        raise ConfigError("F", f"must be n_dof x k with n_dof = {n_dof}, k >= 1; got {F.shape}")
    if not np.all(np.isfinite(F)):
        raise ConfigError("F", "load vectors must be finite")
    zero = np.flatnonzero(~np.any(F != 0.0, axis=0))
    if zero.size:
        raise ConfigError("F", f"load vector(s) {zero.tolist()} are zero")
    return F


def shifted_solver(M: Any, K: Any, shift: float | None = None) -> tuple[Solver, float]:
    """``(K + σM)⁻¹`` and σ: the given ``shift``, else 0, else (``K`` singular) the automatic
    shift of the module docstring."""
    if shift is not None:
        if not np.isfinite(shift):
            raise ConfigError("shift", f"must be finite, got {shift}")
        return factorize(K + shift * M, what="shifted stiffness K + σM"), float(shift)
    try:
        return factorize(K), 0.0
    except ReductionError:
        sigma = AUTO_SHIFT * _norm1(K) / _norm1(M)
        return factorize(K + sigma * M, what="shifted stiffness K + σM (free-free K)"), sigma


def _norm1(A: Any) -> float:
    return float(abs(A).sum(axis=0).max())


def block_ritz(
    M: Any, solve: Solver, F: np.ndarray, n: int, *, dependent_loads: str = "raise",
    later: Sequence[Solver] = (),
) -> np.ndarray:
    """Table 1, steps 3–4, with a given factorisation ``solve = K⁻¹``.

    ``dependent_loads="raise"`` raises :class:`ReductionError` if the static block is
    rank-deficient; ``"deflate"`` drops the dependent load vectors (used by the
    substructuring, where a load may vanish on a substructure). May return fewer than ``n``
    columns if the Krylov space is exhausted.

    ``later``: solvers ``(K − σ_j M)⁻¹`` used in turn for the blocks after the static one
    (step 4a becomes ``(K − σ_j M) X_i = M X_{i−1}``: shift-invert, a rational Krylov space,
    Ruhe 1984, Linear Algebra Appl. 58:391); empty: Table 1 as published.
    """
    blocks = krylov_blocks(M, solve, F, later)
    X = next(blocks)  # step 3
    if X.shape[1] < F.shape[1] and dependent_loads == "raise":
        raise ReductionError(
            f"rank-deficient load vectors: only {X.shape[1]} of {F.shape[1]} static responses "
            f"are M-independent (deflation tolerance {DEFLATION_TOL:g})"
        )
    kept = [X[:, :n]]
    total = kept[0].shape[1]
    while 0 < total < n:
        Y = next(blocks, None)
        if Y is None:
            break  # invariant subspace reached
        kept.append(Y[:, : n - total])
        total += kept[-1].shape[1]
    return np.hstack(kept)


def krylov_blocks(
    M: Any, solve: Solver, F: np.ndarray, later: Sequence[Solver] = ()
) -> Iterator[np.ndarray]:
    """The blocks of Table 1, one at a time (each computed when asked for).

    First the M-orthonormalised static block ``solve(F)`` (step 3), then ``step(M X_prev)``
    with the solvers of ``later`` in turn (default: ``solve``; step 4a), each
    M-orthonormalised against all earlier blocks (steps 4b–4d). Ends when a block is empty:
    the Krylov space is invariant.
    """
    later = tuple(later) or (solve,)
    blocks = [_orthonormalize_block(M, np.asarray(solve(F)), np.zeros((F.shape[0], 0)))]
    yield blocks[0]
    while True:
        step = later[(len(blocks) - 1) % len(later)]
        Y = np.asarray(step(np.asarray(M @ blocks[-1])))  # step 4a: K X_i = M X_{i-1}
        Y = _orthonormalize_block(M, Y, np.hstack(blocks))  # steps 4b–4d
        if Y.shape[1] == 0:
            return
        blocks.append(Y)
        yield Y


def _orthonormalize_block(M: Any, Y: np.ndarray, previous: np.ndarray) -> np.ndarray:
    """Table 1 steps 3b–3d / 4b–4d on one block ``Y``.

    M-normalise, M-orthogonalise against all ``previous`` vectors twice (steps 4b, 4c), then
    within the block by modified Gram–Schmidt (steps 3c, 3d) taking the vector with the
    largest remaining M-norm first (column pivoting, so that a truncated last block keeps the
    most new information), re-orthogonalised once; vectors whose remaining M-norm falls below
    :data:`DEFLATION_TOL` are dependent and deflated.
    """
    Y = np.array(Y, dtype=float)
    MY = np.asarray(M @ Y)  # kept equal to M @ Y by the same linear updates (M symmetric)
    norms0 = _m_norms(Y, MY)
    keep = norms0 > 0.0
    Y, MY = Y[:, keep] / norms0[keep], MY[:, keep] / norms0[keep]  # step 3b: M-normalise
    for _ in range(2):  # steps 4b and 4c: against all previous blocks, twice
        if previous.shape[1]:
            Y -= previous @ (previous.T @ MY)
            MY = np.asarray(M @ Y)
    columns: list[np.ndarray] = []
    remaining = list(range(Y.shape[1]))
    while remaining:
        norms = _m_norms(Y[:, remaining], MY[:, remaining])
        best = int(np.argmax(norms))
        if norms[best] <= DEFLATION_TOL:
            break  # all remaining vectors depend on the accepted ones: deflate them
        pick = remaining.pop(best)
        y, My = Y[:, pick] / norms[best], MY[:, pick] / norms[best]
        basis = np.column_stack([previous, *columns]) if columns else previous
        for _ in range(2):  # re-orthogonalise the chosen vector against everything accepted
            if basis.shape[1]:
                y = y - basis @ (basis.T @ My)
                My = np.asarray(M @ y)
        norm = float(np.sqrt(max(float(y @ My), 0.0)))
        y, My = y / norm, My / norm  # step 3d: M-normalise
        columns.append(y)
        if remaining:  # modified Gram–Schmidt update of the rest of the block
            coef = My @ Y[:, remaining]
            Y[:, remaining] -= np.outer(y, coef)
            MY[:, remaining] -= np.outer(My, coef)
    if not columns:
        return np.zeros((Y.shape[0], 0))
    return np.column_stack(columns)


def _m_norms(Y: np.ndarray, MY: np.ndarray) -> np.ndarray:
    """M-norms of the columns of ``Y`` given ``MY = M @ Y`` (round-off negatives -> 0)."""
    return np.sqrt(np.maximum(np.einsum("ij,ij->j", Y, MY), 0.0))


#: A load column smaller than this fraction of the largest on a substructure counts as zero.
ZERO_LOAD = 1e-12


def restrained_ritz(M: Any, solve: Solver, F: np.ndarray, n: int, what: str, *,
                    later: Sequence[Solver] = (), krylov: bool = True) -> np.ndarray:
    """Checked Ritz vectors of a restrained part (a substructure, or the interior of the
    structure with its retained DOF fixed) from the loads ``F`` on it, ``solve = K⁻¹``.

    Loads that vanish on the part (:func:`nonzero_mask`) are dropped and dependent ones
    deflated (:func:`block_ritz`); ``krylov=False`` keeps the static block only.

    Raises
    ------
    ConfigError
        More nonzero load vectors than ``n``.
    ReductionError
        Vectors failing their M-orthonormality check.
    """
    F = F[:, nonzero_mask(F)]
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


def nonzero_mask(F: np.ndarray) -> np.ndarray:
    """Columns of ``F`` larger than :data:`ZERO_LOAD` times the largest (none if all zero)."""
    size = np.max(np.abs(F), axis=0) if F.size else np.zeros(F.shape[1])
    top = float(size.max()) if size.size else 0.0
    return size > ZERO_LOAD * top if top > 0 else np.zeros(F.shape[1], dtype=bool)
