"""Reduction bases: a transformation ``U = T q`` that projects and reconstructs, and checks itself.

Every reduction in :mod:`crankdyn.reduction` returns a :class:`Basis`. The basis measures
itself when it is built (``TᵀMT`` against the identity where its columns should be
M-orthonormal, and the rank of ``TᵀMT``) and raises :class:`~crankdyn.errors.ReductionError`
instead of handing on a basis that lost orthonormality or rank.

Also here: the one linear-solver factory every reduction uses (:func:`factorize`), so that a
singular stiffness is reported the same way everywhere.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from crankdyn.errors import ConfigError, ReductionError
from crankdyn.reduction.kernels import BlockSolver

#: ``max |TᵀMT − I|`` above which an M-orthonormal basis is rejected.
ORTHONORMALITY_TOL = 1e-8
#: An eigenvalue of ``TᵀMT`` below this fraction of the largest counts as rank loss.
RANK_TOL = 1e-12
#: A factor pivot below this fraction of the largest marks the matrix as singular.
PIVOT_TOL = 1e-13

Solver = Callable[[np.ndarray], np.ndarray]


def factorize(matrix: Any, *, what: str = "stiffness") -> Solver:
    """Factorise a symmetric positive-definite matrix once; return ``b -> A⁻¹ b``.

    Sparse input uses CHOLMOD (scikit-sparse) when it is importable, otherwise SuperLU
    (``scipy.sparse.linalg.splu``, symmetric mode, minimum-degree ordering on AᵀA+A); dense
    input uses LAPACK Cholesky. This is step 2 of CRANKSYM Table 1 (``K = LᵀDL``).

    Raises
    ------
    ReductionError
        If the matrix is singular or not positive definite (e.g. a free-free stiffness, or a
        substructure its interface does not restrain), naming ``what``.
    """
    if sp.issparse(matrix):
        return _factorize_sparse(sp.csc_matrix(matrix, dtype=float), what)
    dense = np.asarray(matrix, dtype=float)
    try:
        c_and_lower = sla.cho_factor(dense, lower=False, check_finite=True)
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise ReductionError(
            f"{what} matrix is singular or not positive definite ({exc})"
        ) from None
    diag = np.abs(np.diag(c_and_lower[0])) ** 2
    _check_pivots(diag, what)
    return lambda b: sla.cho_solve(c_and_lower, b, check_finite=False)


def factorize_indefinite(matrix: Any, *, what: str = "shifted stiffness") -> Solver:
    """Factorise a symmetric, possibly indefinite matrix (``K − σM`` with σ inside the
    spectrum) by LU with partial pivoting; return ``b -> A⁻¹ b``.

    Dense input uses LAPACK ``getrf``, sparse input SuperLU with threshold pivoting.

    Raises
    ------
    ReductionError
        If the matrix is singular (σ on an eigenvalue), naming ``what``.
    """
    if sp.issparse(matrix):
        try:
            lu = spla.splu(sp.csc_matrix(matrix, dtype=float), permc_spec="MMD_AT_PLUS_A")
        except RuntimeError as exc:
            raise ReductionError(f"{what} matrix is singular ({exc})") from None
        _check_pivots(np.abs(lu.U.diagonal()), what)
        return _superlu_solver(lu)
    dense = np.asarray(matrix, dtype=float)
    if dense.ndim != 2 or dense.shape[0] != dense.shape[1] or not np.all(np.isfinite(dense)):
        raise ReductionError(f"{what} matrix must be square and finite")
    with warnings.catch_warnings():  # an exactly singular matrix is reported just below
        warnings.simplefilter("ignore", sla.LinAlgWarning)
        lu_piv = sla.lu_factor(dense, check_finite=False)
    _check_pivots(np.abs(np.diag(lu_piv[0])), what)
    return lambda b: sla.lu_solve(lu_piv, b, check_finite=False)


def _factorize_sparse(matrix: sp.csc_matrix, what: str) -> Solver:
    try:  # optional: scikit-sparse is not a dependency
        from sksparse.cholmod import CholmodError, cholesky  # type: ignore[import-not-found]
    except ImportError:
        cholesky = None
    if cholesky is not None:
        try:
            factor = cholesky(matrix)
        except CholmodError as exc:
            raise ReductionError(f"{what} matrix is not positive definite ({exc})") from None
        _check_pivots(np.abs(factor.D()), what)
        return lambda b: factor(b)
    try:
        lu = spla.splu(
            matrix, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
            options={"SymmetricMode": True},
        )
    except RuntimeError as exc:
        raise ReductionError(f"{what} matrix is singular ({exc})") from None
    pivots = lu.U.diagonal()
    _check_pivots(np.abs(pivots), what)
    if np.any(pivots < 0.0):  # diagonal pivoting of a symmetric matrix: signs = inertia
        raise ReductionError(
            f"{what} matrix is not positive definite: {int(np.sum(pivots < 0.0))} negative "
            f"pivot(s) (use factorize_indefinite for K - σM inside the spectrum)"
        )
    return _superlu_solver(lu)


#: From this many right-hand sides on, sparse solves sweep the factor once per column block
#: (:mod:`crankdyn.reduction.kernels`) instead of calling SuperLU column by column.
BLOCK_SOLVE_MIN_COLUMNS = 4


def _superlu_solver(lu: Any) -> Solver:
    block = BlockSolver(lu)

    def solve(b: np.ndarray) -> np.ndarray:
        b = np.asarray(b, dtype=float)
        if b.ndim == 2 and b.shape[1] >= BLOCK_SOLVE_MIN_COLUMNS:
            return block(b)
        return _columnwise(lu.solve, b)

    return solve


def _columnwise(solve: Solver, b: np.ndarray) -> np.ndarray:
    """Apply a SuperLU solve column by column: SuperLU's multi-right-hand-side path is
    measured 1.6–2.3x slower than a loop over single columns (8.6k-DOF solid substructure,
    420 columns: 3.6–5.2 s vs 2.2 s)."""
    b = np.asarray(b, dtype=float)
    if b.ndim == 1:
        return solve(b)
    out = np.empty(b.shape, order="F")
    for j in range(b.shape[1]):
        out[:, j] = solve(np.ascontiguousarray(b[:, j]))
    return out


def _check_pivots(pivots: np.ndarray, what: str) -> None:
    if pivots.size == 0:
        return
    top = float(np.max(pivots))
    low = float(np.min(pivots))
    if not np.all(np.isfinite(pivots)) or top <= 0.0 or low <= PIVOT_TOL * top:
        raise ReductionError(
            f"{what} matrix is singular: smallest/largest factor pivot {low:.3e}/{top:.3e} "
            f"(<= {PIVOT_TOL:g}); constrain it or apply a shift",
            residual=low / top if top > 0 else None,
        )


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
        Mr = None
        if M is not None:
            self._check_rows(M, "M")
            Mr = gram(self.T, M)
        return Mr, _maybe_gram(self.T, C, self), _maybe_gram(self.T, K, self)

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


def _maybe_gram(T: Any, A: Any, basis: Basis) -> np.ndarray | None:
    if A is None:
        return None
    basis._check_rows(A, "matrix")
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
