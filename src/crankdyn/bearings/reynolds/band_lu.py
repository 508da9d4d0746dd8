"""Banded LU of the JFO matrix (numba): factor with row extents, solves, LAPACK layout.

The JFO matrix (:mod:`crankdyn.bearings.reynolds.cavitation`) has the columns of the
five-point M-matrix K on full-film nodes and scaled fill columns (a diagonal and one
downstream link) on cavitated ones. Where the columns are diagonally dominant (every
transient step: the fill storage h/dt outweighs the squeeze), Gaussian elimination keeps
them so, each pivot is the largest entry of its column and partial pivoting (LAPACK
``gbtrf``) would swap no row (Golub & Van Loan, *Matrix Computations*, 4th ed., sec.
3.4.10); without row swaps the upper factor keeps the half-bandwidth ``k`` instead of
``2k``. :func:`lu_factor` applies the threshold test of sparse LU (Duff, Erisman & Reid,
*Direct Methods for Sparse Matrices*, 2nd ed., sec. 7.8) with ``u = PIVOT_THRESHOLD``: it
keeps the diagonal pivot while ``|a_pp| >= u max_r |a_rp|`` (multipliers bounded by 1/u,
so the elimination stays backward stable), and stops at the first step that fails; the
caller then factorises with ``gbtrf`` (a steady film with strong squeeze, where some fill
columns are far from dominant). Either way the solve is accurate to round-off.

Storage is row-major band: ``A[r, c]`` lives at ``band[r, c - r + k]``, shape
``(n, 2k + 1 + PAD)``; the ``PAD`` zero columns let every elimination update run over a
multiple of ``PAD`` entries (a remainder-free SIMD loop). Structurally zero entries there
stay exactly zero: the update of row r at column c > r + k reads row p < r at c > p + k.

Row extents (:func:`lu_extents`): the factor's row r is nonzero only in columns lo .. r-1
(L) and uf .. ul (U). An entry left of the first nonzero of A's row is never updated (each
update of row r starts right of a nonzero multiplier), so L keeps A's row envelope: empty
on cavitated rows that no fill column reaches. U rows fill to the band edge, but a fill
column's row keeps its one far link only (uf = ul = r + k on most of a large cavitated
zone). The solves sweep these ranges; skipping exact zeros leaves updates bit for bit.
"""

from __future__ import annotations

import numpy as np
from numba import njit

PAD = 8
PIVOT_THRESHOLD = 0.5  # u of the threshold pivoting test


@njit(cache=True, fastmath=True)
def lu_factor(band, k, rhs=None, extents=None):
    """In-place LU without pivoting of the row-major band; -1 on success, else the first
    step whose pivot fails the threshold test (or is zero or not finite; the band and
    ``rhs`` are then partly eliminated: the caller factorises a fresh copy instead).

    With ``rhs`` (n,) the forward substitution L y = rhs is done in the same sweep (in
    place), leaving only :func:`lu_back_substitute` for the solution. With ``extents``
    (3, n) int64 the nonzero extents of the factor's rows are written there, as
    :func:`lu_extents` gives them (on success). Each elimination update spans the pivot
    row's nonzero U range only (widened to multiples of ``PAD``): the entries outside are
    exact zeros, so no bit changes. The threshold test takes the largest entry below the
    pivot from the multiplier loop itself (one pass over the column), so a failing step
    is found after its updates."""
    n, w = band.shape
    flat = band.reshape(n * w)
    pivot_row = np.zeros(k + PAD)
    if extents is not None:
        _check_extents(extents, n)
    for p in range(n):
        pp = p * w + k
        piv = flat[pp]
        if piv == 0.0 or not np.isfinite(piv):
            return p
        last = min(p + k, n - 1)
        ul = last  # row p of U is final: its nonzero range uf .. ul
        while ul > p and flat[pp + ul - p] == 0.0:
            ul -= 1
        uf = p + 1
        while uf < ul and flat[pp + uf - p] == 0.0:
            uf += 1
        if extents is not None:  # row p of L is final too: its first nonzero
            lo = max(p - k, 0)
            while lo < p and flat[pp + lo - p] == 0.0:
                lo += 1
            extents[0, p] = lo
            extents[1, p] = uf
            extents[2, p] = ul
        inv = 1.0 / piv
        t0 = ((uf - p - 1) // PAD) * PAD  # update columns p+1+t0 .. p+t1
        t1 = ((ul - p + PAD - 1) // PAD) * PAD
        for t in range(t1 - t0):
            pivot_row[t] = flat[pp + 1 + t0 + t]
        bp = rhs[p] if rhs is not None else 0.0
        big = 0.0
        for r in range(p + 1, last + 1):
            o = r * w + p - r + k
            a = flat[o]
            if a == 0.0:  # zero multiplier (1/4..1/2 of them, fill columns): no work
                continue
            big = max(big, abs(a))
            lval = a * inv
            flat[o] = lval
            if rhs is not None:
                rhs[r] -= lval * bp
            seg = flat[o + 1 + t0 : o + 1 + t1]  # unconditional: a branch here stops SIMD
            for t in range(t1 - t0):
                seg[t] -= lval * pivot_row[t]
        if not (abs(piv) >= PIVOT_THRESHOLD * big):
            return p
    return -1


@njit(cache=True)
def lu_extents(band, k):
    """Nonzero extents of the rows of a band LU factor (or of any band), (3, n) int64.

    Row r has its nonzeros in columns ``extents[0, r] .. r-1`` (L part; ``extents[0, r]
    = r`` where it has none), r, and ``extents[1, r] .. extents[2, r]`` (U part; ``r + 1,
    r`` where it has none): every other entry of the row is exactly zero."""
    n, w = band.shape
    flat = band.reshape(n * w)
    extents = np.empty((3, n), dtype=np.int64)
    for r in range(n):
        at = r * w + k - r  # flat index of column c of row r: at + c
        lo = max(r - k, 0)
        while lo < r and flat[at + lo] == 0.0:
            lo += 1
        ul = min(r + k, n - 1)
        while ul > r and flat[at + ul] == 0.0:
            ul -= 1
        uf = r + 1
        while uf < ul and flat[at + uf] == 0.0:
            uf += 1
        extents[0, r], extents[1, r], extents[2, r] = lo, uf, ul
    return extents


@njit(cache=True)
def _check_extents(extents, n):
    """Extents of the wrong shape would be read and written out of bounds (no check there)."""
    if extents.shape[0] != 3 or extents.shape[1] != n:
        raise ValueError("band LU extents must have shape (3, n), n the band's rows")


@njit(cache=True)
def full_extents(n, k):
    """Extents (3, n) of the full band (:func:`lu_extents`; every row sweeps it all)."""
    extents = np.empty((3, n), dtype=np.int64)
    for r in range(n):
        extents[0, r], extents[1, r], extents[2, r] = max(r - k, 0), r + 1, min(r + k, n - 1)
    return extents


@njit(cache=True, fastmath=True)
def _back_substitute(band, k, b, extents):
    n, w = band.shape
    flat = band.reshape(n * w)
    for r in range(n - 1, -1, -1):  # row r of U: columns uf .. ul
        uf = extents[1, r]
        m = extents[2, r] + 1 - uf
        seg = flat[r * w + k - r + uf : r * w + k - r + uf + m]
        bb = b[uf : uf + m]
        s = 0.0
        for t in range(m):
            s += seg[t] * bb[t]
        b[r] = (b[r] - s) / flat[r * w + k]
    return b


@njit(cache=True, fastmath=True)
def lu_back_substitute(band, k, b, extents=None):
    """Solve U x = y in place (y from :func:`lu_factor` with ``rhs``); with ``extents``
    (:func:`lu_extents`) each row sweeps only its nonzero range, else the full band."""
    if extents is None:
        return _back_substitute(band, k, b, full_extents(band.shape[0], k))
    _check_extents(extents, band.shape[0])
    return _back_substitute(band, k, b, extents)


@njit(cache=True, fastmath=True)
def _solve(band, k, b, extents):
    n, w = band.shape
    flat = band.reshape(n * w)
    for r in range(n):  # L y = b (unit lower), row r: columns lo .. r-1
        c0 = extents[0, r]
        seg = flat[r * w + k - r + c0 : r * w + k]
        bb = b[c0:r]
        s = 0.0
        for t in range(r - c0):
            s += seg[t] * bb[t]
        b[r] -= s
    return _back_substitute(band, k, b, extents)  # U x = y


@njit(cache=True, fastmath=True)
def lu_solve(band, k, b, extents=None):
    """Solve (L U) x = b in place for one right-hand side b (n,); with ``extents``
    (:func:`lu_extents`) each row sweeps only its nonzero range, else the full band."""
    if extents is None:
        return _solve(band, k, b, full_extents(band.shape[0], k))
    _check_extents(extents, band.shape[0])
    return _solve(band, k, b, extents)


@njit(cache=True, fastmath=True)
def _solve_transpose(band, k, b, extents):
    n, w = band.shape
    flat = band.reshape(n * w)
    nrhs = b.shape[0]
    for c in range(n):  # U^T y = b: row c of U feeds rows c+1 .. ul (from c+1, not uf:
        inv = 1.0 / flat[c * w + k]  # measured faster on the V6 films but the most cavitated)
        m = extents[2, c] - c
        seg = flat[c * w + k + 1 : c * w + k + 1 + m]
        for q in range(nrhs):
            xq = b[q, c] * inv
            b[q, c] = xq
            if xq == 0.0:  # (a branch per entry, not inside the SIMD loop)
                continue
            row = b[q, c + 1 : c + 1 + m]
            for t in range(m):
                row[t] -= seg[t] * xq
    for c in range(n - 1, -1, -1):  # L^T x = y: row c of L feeds rows lo .. c-1
        r0 = extents[0, c]
        seg = flat[c * w + k - c + r0 : c * w + k]
        for q in range(nrhs):
            xq = b[q, c]
            if xq == 0.0:
                continue
            row = b[q, r0:c]
            for t in range(c - r0):
                row[t] -= seg[t] * xq
    return b


@njit(cache=True, fastmath=True)
def lu_solve_transpose(band, k, b, extents=None):
    """Solve (L U)^T x = b in place for right-hand sides b (m, n) (one per row).

    All right-hand sides advance together, so each row of the factor is read once. A
    solution entry that is exactly zero feeds nothing (9-50 % of them in the U^T sweep of
    the V6 run's adjoint solves, more the larger the cavitated zone, whose fill columns
    carry no axial links): its update is skipped, which leaves every result bit for bit as
    the full update would (x - a 0 = x); so are the entries outside each row's
    ``extents`` (:func:`lu_extents`; without them the full band is swept)."""
    if extents is None:
        return _solve_transpose(band, k, b, full_extents(band.shape[0], k))
    _check_extents(extents, band.shape[0])
    return _solve_transpose(band, k, b, extents)


@njit(cache=True, fastmath=True)
def _solve_rows(band, k, b, start, extents):
    n, w = band.shape
    flat = band.reshape(n * w)
    nrhs = b.shape[0]
    first = n
    for q in range(nrhs):
        first = min(first, start[q])
    for r in range(first, n):  # L y = b; y[q] is zero before start[q]
        for q in range(nrhs):
            if r <= start[q]:
                continue
            c0 = max(extents[0, r], start[q])
            seg = flat[r * w + k - r + c0 : r * w + k]
            bb = b[q, c0:r]
            s = 0.0
            for t in range(r - c0):
                s += seg[t] * bb[t]
            b[q, r] -= s
    for r in range(n - 1, -1, -1):  # U x = y
        uf = extents[1, r]
        m = extents[2, r] + 1 - uf
        seg = flat[r * w + k - r + uf : r * w + k - r + uf + m]
        inv = 1.0 / flat[r * w + k]
        for q in range(nrhs):
            bb = b[q, uf : uf + m]
            s = 0.0
            for t in range(m):
                s += seg[t] * bb[t]
            b[q, r] = (b[q, r] - s) * inv
    return b


@njit(cache=True, fastmath=True)
def lu_solve_rows(band, k, b, start, extents=None):
    """Solve (L U) x = b in place for right-hand sides b (m, n), one per row.

    ``start[q]`` is the first nonzero of ``b[q]`` (the forward substitution begins there).
    All right-hand sides advance together, so each row of the factor is read once; with
    ``extents`` (:func:`lu_extents`) each row sweeps only its nonzero range."""
    if extents is None:
        return _solve_rows(band, k, b, start, full_extents(band.shape[0], k))
    _check_extents(extents, band.shape[0])
    return _solve_rows(band, k, b, start, extents)


@njit(cache=True)
def to_gbtrf(band, k):
    """LAPACK gbtrf storage (n, 3k+1) in C order (its transpose is the Fortran array)."""
    n = band.shape[0]
    g = np.zeros((n, 3 * k + 1))
    for r in range(n):
        for c in range(max(r - k, 0), min(r + k, n - 1) + 1):
            g[c, 2 * k + r - c] = band[r, c - r + k]
    return g
