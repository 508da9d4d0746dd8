"""Row extents of the no-pivot band LU (bearings/reynolds/band_lu.py) and the solves that
sweep only them.

``lu_factor`` records, per row, the first nonzero column of L and the first and last
nonzero columns of U; the solves skip the entries outside. Skipping an exact zero changes
no product, so an extent is safe exactly when every entry outside it is zero: checked
directly here (an extent too short by one entry is also shown to break the solve). The solves are compared
with ``scipy.linalg.lu_factor`` / ``lu_solve`` (LAPACK getrf / getrs) of the dense matrix.

Tolerances. Both are backward-stable solves of one system (the no-pivot LU keeps its
multipliers below 1/PIVOT_THRESHOLD = 2; backward error ~1e-16), so the solutions differ by
about cond(A) times 1e-16, relative to max|x| (forward error bound, Higham, *Accuracy and
Stability of Numerical Algorithms*, 2nd ed., sec. 7.2 and thm. 9.3). The random matrices
are strictly column diagonally dominant with cond_1 < 50 (asserted): error < 1e-14, tested
at 1e-12 of max|x|. The V6 JFO matrices have a row-equilibrated condition number of 3.3e2
(tests/unit/test_bearings_reynolds_lowrank.py): error < 1e-13, tested at 1e-12 of max|x|
(observed <= 4e-15). The transposed solve only drops updates ``x - a * 0``, so it is
compared with the full-band sweep bit for bit; the dot products of the other solves are
summed over shorter ranges (the vectorised reduction may split them differently), so they
are compared with the full-band sweep at 1e-14 of max|x| (observed <= 1e-16).
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla
from band_cases import band_to_dense, dense_to_band
from numpy.testing import assert_allclose, assert_array_equal

from crankdyn.bearings import reynolds
from crankdyn.bearings.reynolds import band_lu, cavitation, kernels
from v6_film_cases import DT, GRID, OIL, V6, jfo_system, orbit_state

RTOL_LAPACK = 1e-12  # relative to max|x|: module docstring
RTOL_FULL_BAND = 1e-14  # same sums over shorter ranges: module docstring


def _random_dense(n: int = 160, k: int = 9, seed: int = 4):
    """Strictly column diagonally dominant banded matrix with random zero patterns: half
    the band entries zero, Dirichlet rows (identity row and column), rows with no L part,
    rows with no U part (in A), rows with neither."""
    rng = np.random.default_rng(seed)
    dense = np.zeros((n, n))
    for r in range(n):
        for c in range(max(r - k, 0), min(r + k, n - 1) + 1):
            if c != r and rng.random() < 0.5:
                dense[r, c] = rng.standard_normal()
    rows = rng.permutation(n)
    dirichlet, no_l, no_u, neither = np.split(rows[:40], 4)
    lower = np.tril(np.ones((n, n), dtype=bool), -1)
    for r in no_l:
        dense[r, lower[r]] = 0.0
    for r in no_u:
        dense[r, ~lower[r]] = 0.0
    dense[neither] = 0.0
    dense[dirichlet] = 0.0
    dense[:, dirichlet] = 0.0
    diag = 1.0 + np.abs(dense).sum(axis=0)
    diag[dirichlet] = 1.0
    dense[np.arange(n), np.arange(n)] = diag * np.where(rng.random(n) < 0.5, -1.0, 1.0)
    dense[dirichlet, dirichlet] = 1.0
    return dense, k, dirichlet


def _right_hand_sides(n: int, count: int, seed: int = 5) -> np.ndarray:
    """Dense ones and ones zero before a random start (as the Woodbury column deltas)."""
    rng = np.random.default_rng(seed)
    b = rng.standard_normal((count, n))
    for q in range(count // 2):
        b[q, : rng.integers(1, n - 1)] = 0.0
    return b


def _first_nonzero(b: np.ndarray) -> np.ndarray:
    return np.array([np.flatnonzero(row)[0] for row in b], dtype=np.int64)


def _assert_close(x: np.ndarray, ref: np.ndarray, rtol: float) -> None:
    scale = np.abs(ref).max(axis=-1, keepdims=True)
    assert_allclose(x / scale, ref / scale, rtol=0, atol=rtol)


def _assert_conservative(lu: np.ndarray, k: int, extents: np.ndarray) -> None:
    """Every entry of row r outside columns extents[0, r] .. r and extents[1, r] ..
    extents[2, r] is exactly zero (the PAD columns included), and the extents are the
    tightest such (the entries at their ends are nonzero)."""
    n = lu.shape[0]
    rows = np.arange(n)
    cols = np.arange(lu.shape[1])[None, :] - k + rows[:, None]  # column of each entry
    lo, uf, ul = extents[:, :, None]
    inside = ((cols >= lo) & (cols <= rows[:, None])) | ((cols >= uf) & (cols <= ul))
    assert not np.any(lu[~inside])
    assert np.all((lo[:, 0] <= rows) & (uf[:, 0] > rows) & (ul[:, 0] >= rows))
    assert np.all((uf[:, 0] <= ul[:, 0]) | ((uf[:, 0] == rows + 1) & (ul[:, 0] == rows)))
    for c, has in ((lo[:, 0], lo[:, 0] < rows), (uf[:, 0], uf[:, 0] <= ul[:, 0]),
                   (ul[:, 0], ul[:, 0] > rows)):
        assert np.all(lu[rows[has], c[has] - rows[has] + k] != 0.0)


def _factor(band: np.ndarray, k: int):
    lu = band.copy()
    extents = np.full((3, band.shape[0]), -7, dtype=np.int64)  # every entry must be written
    assert band_lu.lu_factor(lu, k, None, extents) == -1
    return lu, extents


def _check_solves(dense, lu, k, extents, b):
    """Trimmed solves against LAPACK (getrf/getrs) and against the full-band sweeps."""
    lapack_lu = sla.lu_factor(dense)
    ref = sla.lu_solve(lapack_lu, b.T).T
    ref_t = sla.lu_solve(lapack_lu, b.T, trans=1).T
    start = _first_nonzero(b)
    rows = band_lu.lu_solve_rows(lu, k, b.copy(), start, extents)
    _assert_close(rows, ref, RTOL_LAPACK)
    _assert_close(rows, band_lu.lu_solve_rows(lu, k, b.copy(), start), RTOL_FULL_BAND)
    for q in range(b.shape[0]):
        one = band_lu.lu_solve(lu, k, b[q].copy(), extents)
        _assert_close(one, ref[q], RTOL_LAPACK)
        _assert_close(one, band_lu.lu_solve(lu, k, b[q].copy()), RTOL_FULL_BAND)
    trans = band_lu.lu_solve_transpose(lu, k, b.copy(), extents)
    _assert_close(trans, ref_t, RTOL_LAPACK)
    assert_array_equal(trans, band_lu.lu_solve_transpose(lu, k, b.copy()))
    # the fused forward substitution of lu_factor, then the trimmed back substitution
    lu2, y, ext2 = dense_to_band(dense, k), b[0].copy(), np.empty_like(extents)
    assert band_lu.lu_factor(lu2, k, y, ext2) == -1
    assert_array_equal(ext2, extents)
    _assert_close(band_lu.lu_back_substitute(lu2, k, y, ext2), ref[0], RTOL_LAPACK)


def test_random_band_extents_are_conservative_and_solves_match_lapack():
    dense, k, dirichlet = _random_dense()
    n = dense.shape[0]
    assert np.linalg.cond(dense, 1) < 50.0  # premise of the tolerance
    lu, extents = _factor(dense_to_band(dense, k), k)
    _assert_conservative(lu, k, extents)
    assert_array_equal(extents, band_lu.lu_extents(lu, k))
    free = np.setdiff1d(np.arange(n - 1), dirichlet)
    rows = np.arange(n)
    assert_array_equal(extents[:, dirichlet], dirichlet + np.array([[0], [1], [0]]))
    assert np.any(extents[0, free] == free) and np.any(extents[2, free] == free)  # empty parts
    assert np.any(extents[0] > np.maximum(rows - k, 0))  # partial ranges
    assert np.any(extents[2, free] - free < k) and np.any(extents[1] > rows + 1)
    # the dense LU without swaps (the matrix is column dominant) has the same factors
    p, lower, upper = sla.lu(dense)
    assert_array_equal(p, np.eye(n))
    band_l, band_u = np.tril(band_to_dense(lu, k), -1), np.triu(band_to_dense(lu, k))
    assert_allclose(band_l, lower - np.eye(n), rtol=0, atol=1e-14 * np.abs(lower).max())
    assert_allclose(band_u, upper, rtol=0, atol=1e-14 * np.abs(upper).max())
    _check_solves(dense, lu, k, extents, _right_hand_sides(n, 6))


def test_an_extent_one_entry_too_short_changes_the_solution():
    """The comparisons above would see a wrong extent: shorten one row's range by one."""
    dense, k, _ = _random_dense()
    lu, extents = _factor(dense_to_band(dense, k), k)
    b = _right_hand_sides(dense.shape[0], 1)[0] + 1.0
    ref = sla.lu_solve(sla.lu_factor(dense), b)
    rows = np.arange(dense.shape[0])
    for end, shift in ((2, -1), (1, 1)):  # last U column one less, first U column one more
        r = int(np.flatnonzero(extents[2] > rows)[-1])
        short = extents.copy()
        short[end, r] += shift
        bad = band_lu.lu_solve(lu, k, b.copy(), short)
        assert np.abs(bad - ref).max() > 1e3 * RTOL_LAPACK * np.abs(ref).max()
    r = int(np.flatnonzero(extents[0] < rows)[0])
    short = extents.copy()
    short[0, r] += 1
    bad = band_lu.lu_solve_transpose(lu, k, b[None].copy(), short)[0]
    ref_t = sla.lu_solve(sla.lu_factor(dense), b, trans=1)
    assert np.abs(bad - ref_t).max() > 1e3 * RTOL_LAPACK * np.abs(ref_t).max()


@pytest.fixture(scope="module")
def v6_jfo():
    """Fields, right-hand side and converged set of transient V6 JFO steps (cavitated)."""
    solver = reynolds.get_solver(V6, OIL, GRID, "jfo")
    prev = solver.solve(orbit_state(0))
    out = []
    for step in (1, 2, 30):
        out.append(jfo_system(solver, orbit_state(step + 1), prev))
        prev = solver.solve(orbit_state(step), previous=prev, dt=DT)
    return out


@pytest.mark.parametrize("case", [0, 1, 2])
def test_v6_jfo_extents_are_conservative_and_solves_match_lapack(v6_jfo, case):
    fields, _, cav, bm = v6_jfo[case]
    assert cav.sum() > 100  # a cavitated zone: fill columns with no axial links
    band = kernels.assemble_jfo(*fields.assembly_args(cav))
    lu, extents = _factor(band, bm.k)
    _assert_conservative(lu, bm.k, extents)
    assert_array_equal(extents, band_lu.lu_extents(lu, bm.k))
    rows = np.arange(bm.n)
    assert np.mean(extents[0] == rows) > 0.05  # rows with an empty L part (fill columns)
    _check_solves(band_to_dense(band, bm.k), lu, bm.k, extents, _right_hand_sides(bm.n, 4))


def test_jfo_factorisation_carries_the_extents_of_its_factor(v6_jfo):
    fields, rhs, cav, bm = v6_jfo[1]
    low, u = cavitation._jfo_factor(fields, bm.pos, cav, rhs)
    base = low.base
    assert base.kind == "lu" and base.extents is not None
    assert_array_equal(base.extents, band_lu.lu_extents(base.factor, bm.k))
    _assert_conservative(base.factor, bm.k, base.extents)
    dense = band_to_dense(kernels.assemble_jfo(*fields.assembly_args(cav)), bm.k)
    ref = np.linalg.solve(dense, rhs)
    _assert_close(u, ref, RTOL_LAPACK)
    rhs_in = rhs.copy()
    _assert_close(base.solve_banded(rhs_in), ref, RTOL_LAPACK)
    assert_array_equal(rhs_in, rhs)  # not written
    g = _right_hand_sides(bm.n, 4)
    plain = cavitation.Factorisation("lu", base.factor, None, bm.k, bm.pos)  # full band
    assert_array_equal(base.solve_transpose_rows(g.copy()), plain.solve_transpose_rows(g.copy()))
    start = _first_nonzero(g)
    _assert_close(base.solve_rows(g.copy(), start), np.linalg.solve(dense, g.T).T, RTOL_LAPACK)
    nodes = np.random.default_rng(8).standard_normal((bm.n, 3))
    _assert_close(base.solve(nodes, transpose=True).T,
                  plain.solve(nodes, transpose=True).T, RTOL_FULL_BAND)


def test_extents_of_the_wrong_shape_are_refused():
    dense, k, _ = _random_dense()
    band, n = dense_to_band(dense, k), dense.shape[0]
    with pytest.raises(ValueError, match=r"shape \(3, n\)"):
        band_lu.lu_factor(band.copy(), k, None, np.zeros((2, n), dtype=np.int64))
    lu, extents = _factor(band, k)
    with pytest.raises(ValueError, match=r"shape \(3, n\)"):
        band_lu.lu_solve(lu, k, np.ones(n), extents[:, :-1].copy())
    with pytest.raises(ValueError, match=r"shape \(3, n\)"):
        band_lu.lu_solve_transpose(lu, k, np.ones((2, n)), extents[:2].copy())
