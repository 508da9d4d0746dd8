"""numba kernels of the JFO solve: set-up, banded assembly, set update, banded LU.

Banded LU without pivoting
--------------------------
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
"""

from __future__ import annotations

import numpy as np
from numba import njit

PAD = 8
PIVOT_THRESHOLD = 0.5  # u of the threshold pivoting test


@njit(cache=True)
def jfo_setup(gb, gz, cb, squeeze0, squeeze_r, p_fixed, fixed, east_upwind):
    """Right-hand side and scaled fill columns of the JFO system on the grid.

    Returns ``(rhs, diag, sigma, cav_diag, cav_link, degenerate, bad)`` (nz, nt) arrays
    (interior rows filled): ``rhs = -c`` with ``c`` the balance at P = p_fixed, r = 0 (zero
    on Dirichlet nodes), ``diag`` the diagonal of K, the column scale ``sigma`` of a
    cavitated node and its scaled fill column; ``bad`` counts free nodes whose K diagonal
    is not finite and positive (a vanishing film conductance), where no column is formed.
    """
    nz, nt = gb.shape
    rhs = np.zeros((nz, nt))
    diag = np.zeros((nz, nt))
    sigma = np.ones((nz, nt))
    cav_diag = np.zeros((nz, nt))
    cav_link = np.zeros((nz, nt))
    degenerate = np.zeros((nz, nt), dtype=np.bool_)
    bad = 0
    for i in range(1, nz - 1):
        for j in range(nt):
            jw = j - 1 if j > 0 else nt - 1
            je = j + 1 if j < nt - 1 else 0
            fb = gb[i, j] * (p_fixed[i, j] - p_fixed[i, je]) + cb[i, j]
            fbw = gb[i, jw] * (p_fixed[i, jw] - p_fixed[i, j]) + cb[i, jw]
            fzn = gz[i, j] * (p_fixed[i, j] - p_fixed[i + 1, j])
            fzs = gz[i - 1, j] * (p_fixed[i - 1, j] - p_fixed[i, j])
            if not fixed[i, j]:
                rhs[i, j] = -((fb - fbw + fzn) - fzs + squeeze0[i, j])
            d = gb[i, j] + gb[i, jw] + gz[i, j] + gz[i - 1, j]
            diag[i, j] = d
            if not (d > 0.0 and d < np.inf):
                degenerate[i, j] = True
                if not fixed[i, j]:
                    bad += 1
                continue
            face = abs(cb[i, j]) if east_upwind else abs(cb[i, jw])
            sr = squeeze_r[i, j]
            denom = face + abs(sr)
            if denom / d <= 1e-300:  # (a product 1e-300 d would be subnormal: slow)
                degenerate[i, j] = True
                cav_diag[i, j] = d
                continue
            s = denom / d
            sigma[i, j] = s
            cav_diag[i, j] = (face + sr) / s
            cav_link[i, j] = -face / s
    return rhs, diag, sigma, cav_diag, cav_link, degenerate, bad


@njit(cache=True)
def assemble_jfo(pos, fixed, gb, gz, diag, cav, cav_diag, cav_link, east_upwind, k, n):
    """Row-major band (n, 2k+1+PAD) of the JFO matrix from the grid fields.

    ``pos`` (nz, nt) banded positions; ``fixed``, ``cav`` (nz, nt) bool; ``gb`` (nz, nt) and
    ``gz`` (nz-1, nt) conductances, ``diag`` the diagonal of K; ``cav_diag``, ``cav_link``
    the scaled fill column of each cavitated node. Dirichlet nodes get identity rows and
    columns; a cavitated neighbour's fill column reaches a row only downstream of it.
    """
    nz, nt = gb.shape
    band = np.zeros((n, 2 * k + 1 + PAD))
    for i in range(1, nz - 1):
        for j in range(nt):
            row = pos[i, j]
            if fixed[i, j]:
                band[row, k] = 1.0
                continue
            band[row, k] = cav_diag[i, j] if cav[i, j] else diag[i, j]
            jw = j - 1 if j > 0 else nt - 1
            je = j + 1 if j < nt - 1 else 0
            if not fixed[i, je]:  # east neighbour: downstream of it when Ubar < 0
                if cav[i, je]:
                    val = 0.0 if east_upwind else cav_link[i, je]
                else:
                    val = -gb[i, j]
                band[row, pos[i, je] - row + k] = val
            if not fixed[i, jw]:  # west neighbour: downstream of it when Ubar >= 0
                if cav[i, jw]:
                    val = cav_link[i, jw] if east_upwind else 0.0
                else:
                    val = -gb[i, jw]
                band[row, pos[i, jw] - row + k] = val
            if i < nz - 2 and not fixed[i + 1, j] and not cav[i + 1, j]:
                band[row, pos[i + 1, j] - row + k] = -gz[i, j]
            if i > 1 and not fixed[i - 1, j] and not cav[i - 1, j]:
                band[row, pos[i - 1, j] - row + k] = -gz[i - 1, j]
    return band


@njit(cache=True, fastmath=True)
def lu_factor(band, k, rhs=None):
    """In-place LU without pivoting of the row-major band; -1 on success, else the first
    step whose pivot fails the threshold test (or is zero or not finite).

    With ``rhs`` (n,) the forward substitution L y = rhs is done in the same sweep (in
    place), leaving only :func:`lu_back_substitute` for the solution."""
    n, w = band.shape
    flat = band.reshape(n * w)
    pivot_row = np.zeros(k + PAD)
    for p in range(n):
        pp = p * w + k
        piv = flat[pp]
        last = min(p + k, n - 1)
        big = 0.0
        for r in range(p + 1, last + 1):
            big = max(big, abs(flat[r * w + p - r + k]))
        if not (abs(piv) >= PIVOT_THRESHOLD * big) or piv == 0.0 or not np.isfinite(piv):
            return p
        if big == 0.0:  # nothing below the pivot (a Dirichlet node)
            continue
        inv = 1.0 / piv
        width = ((last - p + PAD - 1) // PAD) * PAD
        for t in range(width):
            pivot_row[t] = flat[pp + 1 + t]
        bp = rhs[p] if rhs is not None else 0.0
        for r in range(p + 1, last + 1):
            o = r * w + p - r + k
            if flat[o] == 0.0:  # zero multiplier (1/4..1/2 of them, fill columns): no work
                continue
            lval = flat[o] * inv
            flat[o] = lval
            if rhs is not None:
                rhs[r] -= lval * bp
            seg = flat[o + 1 : o + 1 + width]  # unconditional: a branch here stops SIMD
            for t in range(width):
                seg[t] -= lval * pivot_row[t]
    return -1


@njit(cache=True, fastmath=True)
def lu_back_substitute(band, k, b):
    """Solve U x = y in place (y from :func:`lu_factor` with ``rhs``)."""
    n, w = band.shape
    flat = band.reshape(n * w)
    for r in range(n - 1, -1, -1):
        m = min(r + k, n - 1) - r
        seg = flat[r * w + k + 1 : r * w + k + 1 + m]
        bb = b[r + 1 : r + 1 + m]
        s = 0.0
        for t in range(m):
            s += seg[t] * bb[t]
        b[r] = (b[r] - s) / flat[r * w + k]
    return b


@njit(cache=True, fastmath=True)
def lu_solve(band, k, b):
    """Solve (L U) x = b in place for one right-hand side b (n,)."""
    n, w = band.shape
    flat = band.reshape(n * w)
    for r in range(n):  # L y = b (unit lower), row r: columns r-k .. r-1
        c0 = max(r - k, 0)
        m = r - c0
        seg = flat[r * w + k - r + c0 : r * w + k]
        bb = b[c0:r]
        s = 0.0
        for t in range(m):
            s += seg[t] * bb[t]
        b[r] -= s
    return lu_back_substitute(band, k, b)  # U x = y


@njit(cache=True, fastmath=True)
def lu_solve_transpose(band, k, b):
    """Solve (L U)^T x = b in place for right-hand sides b (m, n) (one per row).

    All right-hand sides advance together, so each row of the factor is read once. A
    solution entry that is exactly zero feeds nothing (9-50 % of them in the U^T sweep of
    the V6 run's adjoint solves, more the larger the cavitated zone, whose fill columns
    carry no axial links): its update is skipped, which leaves every result bit for bit as
    the full update would (x - a 0 = x)."""
    n, w = band.shape
    flat = band.reshape(n * w)
    nrhs = b.shape[0]
    for c in range(n):  # U^T y = b: row c of U feeds rows c+1 .. c+k
        inv = 1.0 / flat[c * w + k]
        m = min(c + k, n - 1) - c
        seg = flat[c * w + k + 1 : c * w + k + 1 + m]
        for q in range(nrhs):
            xq = b[q, c] * inv
            b[q, c] = xq
            if xq == 0.0:  # (a branch per entry, not inside the SIMD loop)
                continue
            row = b[q, c + 1 : c + 1 + m]
            for t in range(m):
                row[t] -= seg[t] * xq
    for c in range(n - 1, -1, -1):  # L^T x = y: row c of L feeds rows c-k .. c-1
        r0 = max(c - k, 0)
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
def lu_solve_rows(band, k, b, start):
    """Solve (L U) x = b in place for right-hand sides b (m, n), one per row.

    ``start[q]`` is the first nonzero of ``b[q]`` (the forward substitution begins there).
    All right-hand sides advance together, so each row of the factor is read once."""
    n, w = band.shape
    flat = band.reshape(n * w)
    nrhs = b.shape[0]
    first = n
    for q in range(nrhs):
        first = min(first, start[q])
    for r in range(first, n):  # L y = b
        c0 = max(r - k, 0)
        seg = flat[r * w + k - r + c0 : r * w + k]
        for q in range(nrhs):
            if r <= start[q]:
                continue
            bb = b[q, c0:r]
            s = 0.0
            for t in range(r - c0):
                s += seg[t] * bb[t]
            b[q, r] -= s
    for r in range(n - 1, -1, -1):  # U x = y
        m = min(r + k, n - 1) - r
        seg = flat[r * w + k + 1 : r * w + k + 1 + m]
        inv = 1.0 / flat[r * w + k]
        for q in range(nrhs):
            bb = b[q, r + 1 : r + 1 + m]
            s = 0.0
            for t in range(m):
                s += seg[t] * bb[t]
            b[q, r] = (b[q, r] - s) * inv
    return b


@njit(cache=True)
def to_gbtrf(band, k):
    """LAPACK gbtrf storage (n, 3k+1) in C order (its transpose is the Fortran array)."""
    n = band.shape[0]
    g = np.zeros((n, 3 * k + 1))
    for r in range(n):
        for c in range(max(r - k, 0), min(r + k, n - 1) + 1):
            g[c, 2 * k + r - c] = band[r, c - r + k]
    return g


@njit(cache=True)
def grid_to_band(field, position, n):
    """Interior-node values of a grid field in banded order (n,)."""
    nz, nt = field.shape
    out = np.zeros(n)
    for i in range(1, nz - 1):
        for j in range(nt):
            out[position[i, j]] = field[i, j]
    return out


@njit(cache=True)
def jfo_new_set(u, cav, fixed, position):
    """Active-set update of the JFO iteration: a full-film node with P < 0 cavitates, a
    cavitated one with r < 0 (u > 0) refills. Returns the new set and how many changed."""
    nz, nt = cav.shape
    new = np.zeros((nz, nt), dtype=np.bool_)
    changed = 0
    for i in range(1, nz - 1):
        for j in range(nt):
            if fixed[i, j]:
                continue
            x = u[position[i, j]]
            c = cav[i, j]
            nw = x <= 0.0 if c else x < 0.0
            new[i, j] = nw
            if nw != c:
                changed += 1
    return new, changed


@njit(cache=True)
def jfo_fields(u, cav, fixed, position, sigma, degenerate, p_fixed):
    """Grid fields (P, r) of the JFO unknowns u (banded order) at the set ``cav``."""
    nz, nt = cav.shape
    p = p_fixed.copy()
    r = np.zeros((nz, nt))
    for i in range(1, nz - 1):
        for j in range(nt):
            if fixed[i, j]:
                continue
            x = u[position[i, j]]
            if not cav[i, j]:
                p[i, j] = p_fixed[i, j] + x
            elif not degenerate[i, j]:
                r[i, j] = -x / sigma[i, j]
    return p, r
