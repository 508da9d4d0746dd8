"""Unit tests of crankdyn.reduction.base: Basis self-checks, projection, reconstruction, errors."""

import numpy as np
import pytest
import scipy.sparse as sp
from numpy.testing import assert_allclose

from crankdyn.errors import ConfigError, ReductionError
from crankdyn.reduction import Basis, craig_bampton, guyan, ritz_vectors
from crankdyn.reduction.base import check_dofs
from crankdyn.reduction.factorize import factorize, factorize_indefinite
from crankdyn.reduction.kernels import BLOCK_WIDTH


def chain(n: int = 30, k: float = 1.0e6, m: float = 0.5, grounded: bool = True):
    """Spring–mass chain; ``grounded``: first mass tied to ground by a spring k."""
    main = np.full(n, 2.0 * k)
    main[-1] = k
    if not grounded:
        main[0] = k
    K = sp.diags([main, -k * np.ones(n - 1), -k * np.ones(n - 1)], [0, 1, -1], format="csr")
    return sp.identity(n, format="csr") * m, K


def test_basis_checked_accepts_orthonormal_and_reports_error():
    M, K = chain()
    F = np.zeros((30, 1))
    F[-1] = 1.0
    Phi = ritz_vectors(M, K, F, n=10)
    basis = Basis.checked(Phi, M, method="ritz", orthonormal=slice(None))
    # Table 1 normalises to M-orthonormality; twice-orthogonalised Gram–Schmidt keeps the
    # error at round-off (30 DOF: ~1e-15); 1e-12 leaves margin for accumulation.
    assert basis.orthonormality_error < 1e-12
    assert basis.rank == 10


def test_basis_rejects_lost_orthonormality_and_rank():
    M, _ = chain()
    T = np.eye(30)[:, :4] * 1.1  # ‖TᵀMT − I‖ = 0.5·1.21 − 1 = −0.395
    with pytest.raises(ReductionError, match="lost M-orthonormality"):
        Basis.checked(T, M, method="test", orthonormal=slice(None))
    T = np.eye(30)[:, :4]
    T[:, 3] = T[:, 0] + T[:, 1]
    with pytest.raises(ReductionError, match="rank-deficient basis, rank 3 of 4"):
        Basis.checked(T, M, method="test")


def test_project_reconstruct_and_shapes():
    M, K = chain()
    T = guyan(K, master=[0, 29], M=M)
    Mr, Cr, Kr = T.project(M, None, K)
    assert_allclose(Mr, np.asarray(T).T @ M @ np.asarray(T), rtol=1e-12)
    assert Cr is None
    assert_allclose(Kr, np.asarray(T).T @ K @ np.asarray(T), rtol=1e-12)
    q = np.array([1.0, 2.0])
    assert_allclose(T.reconstruct(q)[[0, 29]], q, rtol=0, atol=1e-12)  # identity on masters
    with pytest.raises(ConfigError, match="q: has 3 rows"):
        T.reconstruct(np.ones(3))
    with pytest.raises(ConfigError, match="load: has 5 rows"):
        T.project_load(np.ones(5))
    with pytest.raises(ConfigError, match=r"M: has shape \(3, 3\)"):
        T.project(np.eye(3))


def test_basis_is_frozen_and_read_only():
    _, K = chain()
    T = guyan(K, master=[0, 29])
    with pytest.raises(AttributeError):
        T.method = "x"
    with pytest.raises(ValueError):
        T.T[0, 0] = 5.0


def test_factorize_singular_raises_named_error():
    _, K = chain(grounded=False)  # free chain: K singular (rigid translation)
    with pytest.raises(ReductionError, match="stiffness matrix is singular"):
        factorize(K)
    with pytest.raises(ReductionError, match="singular or not positive definite"):
        factorize(K.toarray())


def test_check_dofs_errors():
    with pytest.raises(ConfigError, match=r"boundary: DOF index out of range: allowed 0\.\.9"):
        check_dofs([3, 10], 10, "boundary")
    with pytest.raises(ConfigError, match="repeated"):
        check_dofs([3, 3], 10, "boundary")
    with pytest.raises(ConfigError, match="non-empty"):
        check_dofs([], 10, "boundary")


def test_bad_input_to_reductions_raises():
    M, K = chain()
    with pytest.raises(ConfigError, match="boundary: DOF index out of range"):
        craig_bampton(M, K, boundary=[-1, 5], n_modes=3)
    with pytest.raises(ConfigError, match="master: DOF index out of range"):
        guyan(K, master=[30])
    with pytest.raises(ConfigError, match="n_modes"):
        craig_bampton(M, K, boundary=[0], n_modes=30)  # 29 interior DOF


def test_unrestrained_interior_raises_named_error():
    M, K_free = chain(grounded=False)
    M2 = sp.block_diag([M, M], format="csr")
    K2 = sp.block_diag([K_free, K_free], format="csr")  # two free chains
    # the boundary DOF restrains only the first chain: the interior stiffness is singular
    with pytest.raises(ReductionError, match="interior stiffness K_ii"):
        craig_bampton(M2, K2, boundary=[0], n_modes=3)
    with pytest.raises(ReductionError, match="slave"):
        guyan(K2, master=[0])
    basis = craig_bampton(M, K_free, boundary=[0], n_modes=3)  # one free chain: restrained
    assert basis.n_reduced == 4


def grid_laplacian(n: int = 12) -> sp.csc_matrix:
    """3-D 7-point Laplacian (SPD), a sparse factor with real fill-in."""
    d = sp.diags([-1.0, 2.05, -1.0], [-1, 0, 1], shape=(n, n))
    return sp.csc_matrix(sp.kronsum(sp.kronsum(d, d), d))


@pytest.mark.parametrize("columns", [1, 3, 5, BLOCK_WIDTH + 7])
def test_sparse_block_solve_matches_direct_solve(columns):
    # the compiled many-column sweep and the SuperLU column loop must agree to round-off
    A = grid_laplacian()
    B = np.random.default_rng(3).normal(size=(A.shape[0], columns))
    X = factorize(A)(B)
    assert X.shape == B.shape
    assert_allclose(A @ X, B, rtol=0, atol=1e-10 * np.abs(B).max())  # cond(A) ~ 1e3
    assert_allclose(X, sp.linalg.spsolve(A, B).reshape(B.shape), rtol=1e-10, atol=1e-12)


def test_indefinite_factorization_solves_and_names_singularity():
    M, K = chain(n=20)
    # σ between the first two eigenvalues: K − σM is indefinite (Cholesky would fail)
    w2 = np.linalg.eigvalsh(K.toarray() / 0.5)
    A = K - 0.5 * (w2[0] + w2[1]) * M
    with pytest.raises(ReductionError):
        factorize(A)
    b = np.random.default_rng(0).normal(size=(20, 6))
    for matrix in (A, A.toarray()):
        assert_allclose(A @ factorize_indefinite(matrix)(b), b, rtol=0, atol=1e-8)
    with pytest.raises(ReductionError, match="shifted K - σM matrix is singular"):
        factorize_indefinite((K - w2[0] * M).toarray() * 0.0, what="shifted K - σM")
