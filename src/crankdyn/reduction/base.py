"""Reduction bases: a transformation ``U = T q`` that projects and reconstructs, and checks itself.

Every reduction in :mod:`crankdyn.reduction` returns a :class:`Basis`. The basis measures
itself when it is built (``TᵀMT`` against the identity where its columns should be
M-orthonormal, and the rank of ``TᵀMT``) and raises :class:`~crankdyn.errors.ReductionError`
instead of handing on a basis that lost orthonormality or rank.

The linear-solver factory every reduction uses is :mod:`crankdyn.reduction.factorize`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np
import scipy.sparse as sp

from crankdyn.errors import ConfigError, ReductionError
from crankdyn.reduction.factorize import Solver

#: ``max |TᵀMT − I|`` above which an M-orthonormal basis is rejected.
ORTHONORMALITY_TOL = 1e-8
#: An eigenvalue of ``TᵀMT`` below this fraction of the largest counts as rank loss.
RANK_TOL = 1e-12
def gram(T: Any, M: Any) -> np.ndarray:
    """``TᵀMT`` as a dense symmetric array."""
    MT = M @ T
    G = T.T @ MT
    G = G.toarray() if sp.issparse(G) else np.asarray(G)
    return 0.5 * (G + G.T)


def check_gram(
    G: np.ndarray, *, orthonormal: slice | np.ndarray | None = None, what: str = "basis"
) -> tuple[float | None, int]:
    """Check a Gram matrix ``TᵀMT``: orthonormality of some columns, and full rank.

    Returns
    -------
    (orthonormality_error, rank)
        ``max |G_oo − I|`` over the ``orthonormal`` columns (``None`` if none are), and the
        numerical rank of ``G``.

    Raises
    ------
    ReductionError
        If the error exceeds :data:`ORTHONORMALITY_TOL` or the rank is below the number of
        columns.
    """
    error = None
    if orthonormal is not None:
        block = G[np.ix_(np.arange(G.shape[0])[orthonormal], np.arange(G.shape[0])[orthonormal])]
        if block.size:
            error = float(np.max(np.abs(block - np.eye(block.shape[0]))))
            if not error <= ORTHONORMALITY_TOL:
                raise ReductionError(
                    f"{what}: lost M-orthonormality, max|TᵀMT - I| = {error:.3e} "
                    f"> {ORTHONORMALITY_TOL:g}", residual=error,
                )
    if G.shape[0] == 0:
        return error, 0
    eig = np.linalg.eigvalsh(G)
    if not np.all(np.isfinite(eig)):
        raise ReductionError(f"{what}: TᵀMT is not finite")
    rank = int(np.count_nonzero(eig > RANK_TOL * max(float(eig[-1]), 0.0)))
    if rank < G.shape[0]:
        raise ReductionError(
            f"{what}: rank-deficient basis, rank {rank} of {G.shape[0]} columns "
            f"(TᵀMT eigenvalues {eig[0]:.3e} .. {eig[-1]:.3e})", residual=float(eig[0]),
        )
    return error, rank


@dataclass(frozen=True, eq=False)
class Basis:
    """A reduction basis ``U = T q`` with its self-check results.

    Build it with :meth:`Basis.checked`, which measures the basis and raises if it fails.

    Parameters
    ----------
    T
        ``n_dof x m`` transformation (dense array, or sparse for the identity).
    method
        ``"ritz"``, ``"ritz2"``, ``"craig-bampton"``, ``"guyan"`` or ``"none"``.
    retained_dofs
        Global DOF indices kept as physical coordinates.
    retained_columns
        Their columns in ``T`` (``q[retained_columns] == U[retained_dofs]``).
    orthonormality_error
        ``max |TᵀMT − I|`` over the columns that should be M-orthonormal (``None`` if none).
    rank
        Numerical rank of ``TᵀMT`` (equals ``m`` for an accepted basis).
    info
        Read-only extras (shift used, number of vectors per level, ...).
    mass_gram
        The ``TᵀMT`` that :meth:`checked` measured (read-only; ``None`` if not measured), so
        a caller that checked against the model's mass need not project it again.
    """

    T: Any
    method: str
    retained_dofs: np.ndarray
    retained_columns: np.ndarray
    orthonormality_error: float | None = None
    rank: int | None = None
    info: Mapping[str, Any] = field(default_factory=dict)
    mass_gram: np.ndarray | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        for name in ("retained_dofs", "retained_columns"):
            arr = np.array(getattr(self, name), dtype=np.int64).ravel()
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        if not sp.issparse(self.T):
            T = np.array(self.T, dtype=float)
            T.setflags(write=False)
            object.__setattr__(self, "T", T)
        object.__setattr__(self, "info", MappingProxyType(dict(self.info)))
        if self.mass_gram is not None:
            G = np.array(self.mass_gram, dtype=float)
            G.setflags(write=False)
            object.__setattr__(self, "mass_gram", G)

    @classmethod
    def checked(
        cls,
        T: Any,
        M: Any,
        *,
        method: str,
        retained_dofs: np.ndarray | None = None,
        retained_columns: np.ndarray | None = None,
        orthonormal: slice | np.ndarray | None = None,
        info: Mapping[str, Any] | None = None,
    ) -> Basis:
        """Measure ``TᵀMT`` (orthonormality of ``orthonormal`` columns, rank) and build.

        Raises
        ------
        ReductionError
            If the basis lost M-orthonormality or rank.
        """
        G = gram(T, M)
        error, rank = check_gram(G, orthonormal=orthonormal, what=f"{method} basis")
        empty = np.zeros(0, dtype=np.int64)
        return cls(
            T=T, method=method,
            retained_dofs=empty if retained_dofs is None else retained_dofs,
            retained_columns=empty if retained_columns is None else retained_columns,
            orthonormality_error=error, rank=rank, info=info or {},
            mass_gram=G,
        )

    def __getstate__(self) -> dict[str, Any]:
        """Pickle ``info`` as a dict (a read-only mapping proxy does not pickle)."""
        state = dict(self.__dict__)
        state["info"] = dict(self.info)
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        object.__setattr__(self, "info", MappingProxyType(dict(state["info"])))

    @property
    def n_dof(self) -> int:
        """Number of full-model DOF (rows of ``T``)."""
        return int(self.T.shape[0])

    @property
    def n_reduced(self) -> int:
        """Number of reduced coordinates (columns of ``T``)."""
        return int(self.T.shape[1])

    def __array__(self, dtype: Any = None, copy: Any = None) -> np.ndarray:
        T = self.T.toarray() if sp.issparse(self.T) else np.array(self.T)
        return T if dtype is None else T.astype(dtype)

    def project(
        self, M: Any, C: Any = None, K: Any = None
    ) -> tuple[np.ndarray | None, np.ndarray | None, np.ndarray | None]:
        """Reduced ``(TᵀMT, TᵀCT, TᵀKT)`` (``None`` where the input is ``None``), symmetrised."""
        return (_maybe_gram(self.T, M, self, "M"), _maybe_gram(self.T, C, self),
                _maybe_gram(self.T, K, self))

    def project_load(self, F: Any) -> np.ndarray:
        """Reduced load ``Tᵀ F`` (``F`` is ``n_dof`` or ``n_dof x k``)."""
        F = F.toarray() if sp.issparse(F) else np.asarray(F)
        if F.shape[0] != self.n_dof:
            raise ConfigError("load", f"has {F.shape[0]} rows, the model has {self.n_dof} DOF")
        out = self.T.T @ F
        return np.asarray(out)

    def reconstruct(self, q: Any) -> np.ndarray:
        """Full displacement ``U = T q`` (``q`` is ``m`` or ``m x k``, real or complex)."""
        q = np.asarray(q)
        if q.shape[0] != self.n_reduced:
            raise ConfigError(
                "q", f"has {q.shape[0]} rows, the basis has {self.n_reduced} columns"
            )
        return np.asarray(self.T @ q)

    def _check_rows(self, A: Any, name: str) -> None:
        if A.shape != (self.n_dof, self.n_dof):
            raise ConfigError(name, f"has shape {A.shape}, expected ({self.n_dof}, {self.n_dof})")


def _maybe_gram(T: Any, A: Any, basis: Basis, name: str = "matrix") -> np.ndarray | None:
    if A is None:
        return None
    basis._check_rows(A, name)
    return gram(T, A)


def check_dofs(dofs: Any, n_dof: int, path: str) -> np.ndarray:
    """Validate a list of global DOF indices (in range, unique, non-empty); return int array.

    Raises
    ------
    ConfigError
        Naming ``path`` and the allowed range.
    """
    arr = np.asarray(dofs)
    if arr.ndim != 1 or arr.size == 0 or not np.issubdtype(arr.dtype, np.integer):
        raise ConfigError(path, "must be a non-empty 1-D sequence of integer DOF indices")
    if arr.min() < 0 or arr.max() >= n_dof:
        raise ConfigError(
            path, f"DOF index out of range: allowed 0..{n_dof - 1}, got {int(arr.min())}.."
            f"{int(arr.max())}"
        )
    if np.unique(arr).size != arr.size:
        raise ConfigError(path, "contains repeated DOF indices")
    return arr.astype(np.int64)


def check_square_pair(M: Any, K: Any) -> int:
    """Check that ``M`` and ``K`` are square and of equal size; return ``n``."""
    if M.ndim != 2 or M.shape[0] != M.shape[1] or M.shape != K.shape:
        raise ConfigError("M, K", f"must be square and equal in size, got {M.shape}, {K.shape}")
    return int(M.shape[0])


def complement(dofs: np.ndarray, n_dof: int) -> np.ndarray:
    """The DOF indices in ``0..n_dof-1`` not in ``dofs`` (ascending)."""
    mask = np.ones(n_dof, dtype=bool)
    mask[dofs] = False
    return np.flatnonzero(mask)


def submatrix(A: Any, rows: np.ndarray, cols: np.ndarray) -> Any:
    """``A[rows][:, cols]`` for sparse (CSR result) or dense ``A`` (a copy either way)."""
    if sp.issparse(A):
        return sp.csr_matrix(A)[rows][:, cols]
    return np.asarray(A)[np.ix_(rows, cols)]


def to_dense(A: Any) -> np.ndarray:
    """Dense copy of a sparse or dense matrix."""
    return A.toarray() if sp.issparse(A) else np.array(A, dtype=float)


def condense(solve: Solver, K_ib: Any) -> np.ndarray:
    """``−K_ii⁻¹ K_ib`` (dense, ``n_i x n_b``) with ``solve = K_ii⁻¹``: the interior rows of
    the static constraint modes (Guyan; CRANKSYM eq. 4 ``T^ℓ``, eq. 9)."""
    K_ib = to_dense(K_ib)
    return -np.asarray(solve(K_ib)).reshape(K_ib.shape)
