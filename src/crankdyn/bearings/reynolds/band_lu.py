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

Pairs of pivots (:func:`_pair_step`): the update is bound by loads and stores of the
target rows, not by arithmetic, so pivots p and p + 1 are eliminated together (row p + 1
first by pivot p, then one pass per target row with both multipliers): each target row is
read and written once per pair instead of once per pivot, and the pivot rows are read in
place (no copy). On the V6 orbit's JFO matrices this takes a quarter off the factor time
(benchmarks/reynolds_kernels.py). Only contraction to fused
multiply-adds is allowed (``fastmath={"contract"}``, no reassociation), and each update is
``(a - l1 u1) - l2 u2``, the order of two single steps, so the factor, the fused forward
substitution and the extents are bit for bit those of one pivot at a time
(tests/unit/test_bearings_reynolds_band_lu.py)."""

from __future__ import annotations

import numpy as np
from numba import njit

PAD = 8
PIVOT_THRESHOLD = 0.5  # u of the threshold pivoting test


@njit(cache=True, nogil=True, fastmath={"contract"})
def lu_factor(band, k, rhs=None, extents=None):
    """In-place LU without pivoting of the row-major band; -1 on success, else the first
    step whose pivot fails the threshold test (or is zero or not finite; the band and
    ``rhs`` are then partly eliminated: the caller factorises a fresh copy instead).

    With ``rhs`` (n,) the forward substitution L y = rhs is done in the same sweep (in
    place), leaving only :func:`lu_back_substitute` for the solution. With ``extents``
    (3, n) int64 the nonzero extents of the factor's rows are written there, as
    :func:`lu_extents` gives them (on success). Pivots are taken in pairs (module
    docstring, :func:`_pair_step`); a pivot whose successor's pivot is zero or not finite,
    and the last one of an odd n, go alone. Each update spans the pivot rows' nonzero U
    ranges only (widened to multiples of ``PAD``): the entries outside are exact zeros, so
    no bit changes. The threshold test takes the largest entry below each pivot from the
    multiplier loop itself, so a failing step is found after its updates (and those of
    its pair); the first failing step is returned either way. Contraction only
    (``fastmath={"contract"}``): the no-NaN/inf assumptions of full fastmath would let
    the compiler drop the ``isfinite`` test of the pivot."""
    n, w = band.shape
    flat = band.reshape(n * w)
    if extents is not None:
        _check_extents(extents, n)
    p = 0
    while p < n:
        pp = p * w + k
        piv = flat[pp]
        if piv == 0.0 or not np.isfinite(piv):
            return p
        uf, ul = _u_range(flat, pp, p, min(p + k, n - 1), extents, k)
        inv = 1.0 / piv
        bp = rhs[p] if rhs is not None else 0.0
        q = p + 1
        big = 0.0
        if q < n:  # row q depends on pivot p: eliminate it first
            big = _eliminate_row(flat, w, k, p, q, uf, ul, inv, bp, rhs)
        piv_q = flat[q * w + k] if q < n else 0.0
        if piv_q == 0.0 or not np.isfinite(piv_q):  # pivot p alone
            for r in range(p + 2, min(p + k, n - 1) + 1):
                big = max(big, _eliminate_row(flat, w, k, p, r, uf, ul, inv, bp, rhs))
            if not (abs(piv) >= PIVOT_THRESHOLD * big):
                return p
            p += 1
            continue
        qq = q * w + k
        uf_q, ul_q = _u_range(flat, qq, q, min(q + k, n - 1), extents, k)
        bq = rhs[q] if rhs is not None else 0.0
        big_p, big_q = _pair_step(flat, w, k, n, p, uf, ul, uf_q, ul_q, inv, 1.0 / piv_q,
                                  bp, bq, rhs)
        if not (abs(piv) >= PIVOT_THRESHOLD * max(big, big_p)):
            return p
        if not (abs(piv_q) >= PIVOT_THRESHOLD * big_q):
            return q
        p += 2
    return -1


@njit(cache=True, nogil=True, inline="always")
def _u_range(flat, pp, p, last, extents, k):
    """Nonzero U range ``uf, ul`` of row p, final once pivot p is reached (pp: flat index
    of its diagonal), as :func:`lu_extents` finds it; written to ``extents`` with the
    row's first L column where they are given."""
    ul = last
    while ul > p and flat[pp + ul - p] == 0.0:
        ul -= 1
    uf = p + 1
    while uf < ul and flat[pp + uf - p] == 0.0:
        uf += 1
    if extents is not None:
        lo = max(p - k, 0)
        while lo < p and flat[pp + lo - p] == 0.0:
            lo += 1
        extents[0, p] = lo
        extents[1, p] = uf
        extents[2, p] = ul
    return uf, ul


@njit(cache=True, nogil=True, inline="always")
def _eliminate_row(flat, w, k, p, r, uf, ul, inv, bp, rhs):
    """Eliminate entry (r, p) with pivot row p (U range uf .. ul, 1/pivot ``inv``,
    y_p = ``bp``): row r -= l row p, l = a_rp / a_pp stored at (r, p), and rhs[r] -= l
    y_p. Returns |a_rp| for the threshold test; a zero a_rp costs nothing."""
    o = r * w + p - r + k
    a = flat[o]
    if a == 0.0:
        return 0.0
    lval = a * inv
    flat[o] = lval
    if rhs is not None:
        rhs[r] -= lval * bp
    t0 = ((uf - p - 1) // PAD) * PAD
    t1 = ((ul - p + PAD - 1) // PAD) * PAD
    seg = flat[o + 1 + t0 : o + 1 + t1]
    prow = flat[p * w + k + 1 + t0 : p * w + k + 1 + t1]
    for t in range(t1 - t0):
        seg[t] -= lval * prow[t]
    return abs(a)


@njit(cache=True, nogil=True, inline="always")
def _pair_step(flat, w, k, n, p, uf, ul, uf_q, ul_q, inv_p, inv_q, bp, bq, rhs):
    """Pivots p and q = p + 1 on rows q+1 .. q+k, row q already eliminated by pivot p:
    for each row r both multipliers, l1 = a_rp / a_pp and l2 = (a_rq - l1 a_pq) / a_qq
    (the entry (r, q) after step p), then one pass r -= l1 row p + l2 row q over the
    union of the two U ranges right of column q, in the order of two single steps
    (``(a - l1 u1) - l2 u2``, two fused multiply-adds: bit for bit two single steps).
    Row q+k, out of pivot p's reach, is eliminated by pivot q alone. Returns the largest
    |a_rp| and |a_rq| after step p (the threshold tests of the two steps). Inlined into
    :func:`lu_factor` (as are the helpers above: not inlined, the calls cost ~10 % there)."""
    q = p + 1
    pp, qq = p * w + k, q * w + k
    lo_c, hi_c = q + k + 1, -1  # union of the U ranges of rows p, q right of column q
    if ul > q:
        lo_c, hi_c = max(uf, q + 1), ul
    if ul_q > q:
        lo_c, hi_c = min(lo_c, uf_q), max(hi_c, ul_q)
    t0, t1 = 0, 0
    if hi_c > q:
        t0 = ((lo_c - q - 1) // PAD) * PAD  # columns q+1+t0 .. q+t1
        t1 = ((hi_c - q + PAD - 1) // PAD) * PAD
    m = t1 - t0
    u1 = flat[pp + 2 + t0 : pp + 2 + t1]  # rows p and q are final: read in place
    u2 = flat[qq + 1 + t0 : qq + 1 + t1]
    a_pq = flat[pp + 1]
    big_p, big_q = 0.0, 0.0
    for r in range(q + 1, min(p + k, n - 1) + 1):
        o = r * w + q - r + k  # flat index of A[r, q]; A[r, p] at o - 1
        a1 = flat[o - 1]
        a2 = flat[o]
        if a1 == 0.0 and a2 == 0.0:
            continue
        l1 = a1 * inv_p
        flat[o - 1] = l1
        a2 = a2 - l1 * a_pq
        big_p = max(big_p, abs(a1))
        big_q = max(big_q, abs(a2))
        l2 = a2 * inv_q
        flat[o] = l2
        if rhs is not None:
            rhs[r] = (rhs[r] - l1 * bp) - l2 * bq
        seg = flat[o + 1 + t0 : o + 1 + t1]
        for t in range(m):
            seg[t] = (seg[t] - l1 * u1[t]) - l2 * u2[t]
    if q + k < n:  # the row that only pivot q reaches
        big_q = max(big_q, _eliminate_row(flat, w, k, q, q + k, uf_q, ul_q, inv_q, bq, rhs))
    return big_p, big_q


@njit(cache=True, nogil=True)
def lu_extents(band, k):
    """Nonzero extents of the rows of a band LU factor (or of any band), (3, n) int64.

    Row r has its nonzeros in columns ``extents[0, r] .. r-1`` (L part; ``extents[0, r]
    = r`` where it has none), r, and ``extents[1, r] .. extents[2, r]`` (U part; ``r + 1,
    r`` where it has none): every other entry of the row is exactly zero. The scan of
    each row is :func:`_u_range`'s, the one :func:`lu_factor` records."""
    n, w = band.shape
    flat = band.reshape(n * w)
    extents = np.empty((3, n), dtype=np.int64)
    for r in range(n):
        _u_range(flat, r * w + k, r, min(r + k, n - 1), extents, k)
    return extents


@njit(cache=True, nogil=True)
def _check_extents(extents, n):
    """Extents of the wrong shape would be read and written out of bounds (no check there)."""
    if extents.shape[0] != 3 or extents.shape[1] != n:
        raise ValueError("band LU extents must have shape (3, n), n the band's rows")


@njit(cache=True, nogil=True)
def _resolved(band, k, extents):
    """``extents`` checked against the band, or the full band's where None."""
    if extents is None:
        return full_extents(band.shape[0], k)
    _check_extents(extents, band.shape[0])
    return extents


@njit(cache=True, nogil=True)
def full_extents(n, k):
    """Extents (3, n) of the full band (:func:`lu_extents`; every row sweeps it all)."""
    extents = np.empty((3, n), dtype=np.int64)
    for r in range(n):
        extents[0, r], extents[1, r], extents[2, r] = max(r - k, 0), r + 1, min(r + k, n - 1)
    return extents


@njit(cache=True, nogil=True, fastmath=True)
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


@njit(cache=True, nogil=True, fastmath=True)
def lu_back_substitute(band, k, b, extents=None):
    """Solve U x = y in place (y from :func:`lu_factor` with ``rhs``); with ``extents``
    (:func:`lu_extents`) each row sweeps only its nonzero range, else the full band."""
    return _back_substitute(band, k, b, _resolved(band, k, extents))


@njit(cache=True, nogil=True, fastmath=True)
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


@njit(cache=True, nogil=True, fastmath=True)
def lu_solve(band, k, b, extents=None):
    """Solve (L U) x = b in place for one right-hand side b (n,); with ``extents``
    (:func:`lu_extents`) each row sweeps only its nonzero range, else the full band."""
    return _solve(band, k, b, _resolved(band, k, extents))


@njit(cache=True, nogil=True, fastmath=True)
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


@njit(cache=True, nogil=True, fastmath=True)
def lu_solve_transpose(band, k, b, extents=None):
    """Solve (L U)^T x = b in place for right-hand sides b (m, n) (one per row).

    All right-hand sides advance together, so each row of the factor is read once. A
    solution entry that is exactly zero feeds nothing (9-50 % of them in the U^T sweep of
    the V6 run's adjoint solves, more the larger the cavitated zone, whose fill columns
    carry no axial links): its update is skipped, which leaves every result bit for bit as
    the full update would (x - a 0 = x); so are the entries outside each row's
    ``extents`` (:func:`lu_extents`; without them the full band is swept)."""
    return _solve_transpose(band, k, b, _resolved(band, k, extents))


@njit(cache=True, nogil=True, fastmath=True)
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


@njit(cache=True, nogil=True, fastmath=True)
def lu_solve_rows(band, k, b, start, extents=None):
    """Solve (L U) x = b in place for right-hand sides b (m, n), one per row.

    ``start[q]`` is the first nonzero of ``b[q]`` (the forward substitution begins there).
    All right-hand sides advance together, so each row of the factor is read once; with
    ``extents`` (:func:`lu_extents`) each row sweeps only its nonzero range."""
    return _solve_rows(band, k, b, start, _resolved(band, k, extents))


@njit(cache=True, nogil=True)
def to_gbtrf(band, k):
    """LAPACK gbtrf storage (n, 3k+1) in C order (its transpose is the Fortran array)."""
    n = band.shape[0]
    g = np.zeros((n, 3 * k + 1))
    for r in range(n):
        for c in range(max(r - k, 0), min(r + k, n - 1) + 1):
            g[c, 2 * k + r - c] = band[r, c - r + k]
    return g
