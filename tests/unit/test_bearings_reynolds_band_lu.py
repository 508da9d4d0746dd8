"""Pivot pairs of the no-pivot band LU (bearings/reynolds/band_lu.py: ``lu_factor``).

``lu_factor`` eliminates pivots two at a time (``_pair_step``), falling back to one pivot
where the successor's pivot is zero or not finite and at the end of an odd n. Checked here
against a plain dense elimination written out below (one pivot at a time, the same
threshold test): the factor, the fused forward substitution, the extents and the index of
the first failing step, on banded matrices of odd and even n with zero multipliers,
Dirichlet identity rows, rows with no L or no U part, and pivots that fail at even
(first of a pair) and odd (second of a pair) steps.

Tolerance. The reference sums the same products in the same order but without fused
multiply-adds, so each entry differs by a few roundings: the matrices are column
diagonally dominant, so |l| <= 1 and the entries of U stay below twice max|A| (Golub &
Van Loan, *Matrix Computations*, 4th ed., sec. 3.4.10); k + 1 updates of one entry
round to < (k + 1) * 2 * 2**-53 max|A|, < 1e-14 max|A| for k <= 20: asserted at 1e-14.
"""

from __future__ import annotations

import numpy as np
import pytest
from band_cases import dense_to_band
from numpy.testing import assert_allclose, assert_array_equal

from crankdyn.bearings.reynolds import band_lu

RTOL = 1e-14  # of max|A| or max|b|: module docstring


def _banded(n: int, k: int, seed: int):
    """Column diagonally dominant band matrix, half its band entries zero, with Dirichlet
    rows (identity row and column), rows without an L part and rows without a U part."""
    rng = np.random.default_rng(seed)
    rows, cols = np.indices((n, n))
    inside = (np.abs(rows - cols) <= k) & (rows != cols)
    dense = np.where(inside & (rng.random((n, n)) < 0.5), rng.standard_normal((n, n)), 0.0)
    pick = rng.permutation(n)
    dirichlet, no_l, no_u = pick[: n // 10], pick[n // 10 : n // 5], pick[n // 5 : 3 * n // 10]
    dense[no_l] *= cols[no_l] > no_l[:, None]
    dense[no_u] *= cols[no_u] < no_u[:, None]
    dense[dirichlet] = 0.0
    dense[:, dirichlet] = 0.0
    diag = (1.0 + np.abs(dense).sum(axis=0)) * np.where(rng.random(n) < 0.5, -1.0, 1.0)
    diag[dirichlet] = 1.0
    dense[np.arange(n), np.arange(n)] = diag
    return dense, rng.standard_normal(n)


def _reference(dense: np.ndarray, k: int, b: np.ndarray):
    """Dense LU without pivoting, one pivot at a time, with the threshold test: (first
    failing step or -1, L + U - I, L^-1 b)."""
    a, y, n = dense.copy(), b.copy(), dense.shape[0]
    for p in range(n):
        piv, end = a[p, p], min(p + k, n - 1) + 1
        if piv == 0.0 or not np.isfinite(piv):
            return p, a, y
        col = a[p + 1 : end, p]
        big = np.abs(col).max(initial=0.0)
        lval = col / piv
        a[p + 1 : end, p] = lval
        a[p + 1 : end, p + 1 : end] -= np.outer(lval, a[p, p + 1 : end])
        y[p + 1 : end] -= lval * y[p]
        if not abs(piv) >= band_lu.PIVOT_THRESHOLD * big:
            return p, a, y
    return -1, a, y


def _factor(dense: np.ndarray, k: int, b: np.ndarray):
    band, y = dense_to_band(dense, k), b.copy()
    extents = np.full((3, dense.shape[0]), -7, dtype=np.int64)
    return band_lu.lu_factor(band, k, y, extents), band, y, extents


@pytest.mark.parametrize(("n", "k", "seed"), [(161, 9, 1), (160, 9, 2), (157, 20, 3),
                                              (41, 1, 4), (3, 2, 5), (2, 1, 6), (1, 0, 7)])
def test_pair_elimination_matches_one_pivot_at_a_time(n, k, seed):
    dense, b = _banded(n, k, seed)
    status, band, y, extents = _factor(dense, k, b)
    ref_status, ref, ref_y = _reference(dense, k, b)
    assert status == ref_status == -1
    scale = np.abs(dense).max()
    assert_allclose(band, dense_to_band(ref, k), rtol=0, atol=RTOL * scale)
    assert_allclose(y, ref_y, rtol=0, atol=RTOL * np.abs(b).max() * (1 + scale))
    assert_array_equal(extents, band_lu.lu_extents(band, k))
    no_rhs = dense_to_band(dense, k)  # the fused substitution leaves the factor bit for bit
    assert band_lu.lu_factor(no_rhs, k) == -1
    assert_array_equal(no_rhs, band)
    x = band_lu.lu_back_substitute(band, k, y, extents)
    assert_allclose(dense @ x, b, rtol=0, atol=1e-12 * np.abs(b).max())


def test_the_random_matrices_have_what_the_pairs_must_handle():
    """The premise of the test above: pivot columns with no multiplier, pairs with
    multipliers in one column only, identity rows, rows with empty L or U parts."""
    n, k = 161, 9
    dense, b = _banded(n, k, 1)
    lower = np.tril(_reference(dense, k, b)[1], -1) != 0.0
    has = lower.any(axis=0)[:-1]
    assert not has.all() and (has[:-1] != has[1:]).any()
    assert np.any(lower.any(axis=0)[:-1] & ~lower[np.arange(1, n), np.arange(n - 1)])
    identity = (np.abs(dense).sum(axis=0) == 1.0) & (np.abs(dense).sum(axis=1) == 1.0)
    assert identity.sum() >= 16
    extents = _factor(dense, k, b)[3]
    rows = np.arange(n)
    assert np.any(extents[0] == rows) and np.any(extents[2] == rows)


def _failing_at(step: int, zero: bool, n: int = 161, k: int = 9):
    """Pivot ``step`` far below its column's other entries (or zero); row ``step`` without
    an L part, so earlier steps leave the pivot as it is and pass the test."""
    dense, b = _banded(n, k, 8)
    dense[step, :step] = 0.0
    dense[step + 1, step] = 1.0
    dense[step, step] = 0.0 if zero else 1e-3
    return dense, b


@pytest.mark.parametrize("step", [0, 1, 50, 51, 158, 159])
@pytest.mark.parametrize("zero", [False, True])
def test_the_first_failing_step_is_returned(step, zero):
    dense, b = _failing_at(step, zero)
    status, *_ = _factor(dense, 9, b)
    assert status == _reference(dense, 9, b)[0] == step


@pytest.mark.parametrize("step", [50, 51])
def test_a_failing_pivot_before_a_failing_successor_is_the_one_returned(step):
    dense, b = _failing_at(step, zero=False)
    dense[step + 1, : step + 1] = 0.0  # the successor fails too, whatever step does
    dense[step + 2, step + 1] = 1.0
    dense[step + 1, step + 1] = 1e-3
    assert _reference(dense, 9, b)[0] == step
    assert _factor(dense, 9, b)[0] == step
    dense[step, step] = 1.0 + np.abs(dense[:, step]).sum()  # repaired: the successor fails
    assert _factor(dense, 9, b)[0] == _reference(dense, 9, b)[0] == step + 1


def test_a_pivot_left_zero_by_elimination_is_found_at_its_step():
    """A pivot that is nonzero in A but cancels to zero after step p - 1: found at p
    (p even: at the start of a pair; p odd: as the second pivot of one, whose first
    then goes alone)."""
    for p in (40, 41):
        dense, b = _banded(161, 9, 9)
        dense[p - 1, :p - 1] = 0.0
        dense[p + 1 :, p - 1] = 0.0
        dense[p, :p - 1] = 0.0
        dense[p - 1, p - 1], dense[p - 1, p] = 2.0, 1.0  # pivot p - 1 = 2 passes
        dense[p, p - 1], dense[p, p] = 1.0, 0.5  # a_pp - (1/2) 1 = 0 exactly
        assert _reference(dense, 9, b)[0] == p
        assert _factor(dense, 9, b)[0] == p


@pytest.mark.parametrize("step", [50, 51])
def test_a_pivot_that_is_not_finite_is_found_at_its_step(step):
    """An infinite pivot passes the threshold test (inf >= u max|a|): only the finiteness
    test finds it, which full fastmath (no-inf assumption) may compile away."""
    for bad in (np.inf, np.nan):
        dense, b = _failing_at(step, zero=True)
        dense[step, step] = bad
        assert _factor(dense, 9, b)[0] == step
