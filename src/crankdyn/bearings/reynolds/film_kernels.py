"""numba kernels of the film state and the outputs: films and FV coefficients in one pass,
force resultants, and the adjoint form of the 4 x 8 force Jacobian (seed 000 eq. 15-21)."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def adjoint_rhs(weight, cosb, sinb, z, keep, position, n):
    """Rows (Fx, Fy, Mx, My) of dF/dP in banded order, (4, n): ``weight`` A dp/dq at
    the nodes where ``keep``, zero elsewhere (cf. :func:`resultants`)."""
    nz, nt = weight.shape
    b = np.zeros((4, n))
    for i in range(1, nz - 1):
        for j in range(nt):
            if keep[i, j]:
                r = position[i, j]
                wn = weight[i, j]
                b[0, r] = -wn * cosb[i, j]
                b[1, r] = -wn * sinb[i, j]
                b[2, r] = wn * z[i, j] * sinb[i, j]
                b[3, r] = -wn * z[i, j] * cosb[i, j]
    return b


@njit(cache=True)
def band_to_grid(b, position, keep):
    """(m, n) banded vectors to (m, nz, nt) grid fields, zero where not ``keep``."""
    nz, nt = keep.shape
    out = np.zeros((b.shape[0], nz, nt))
    for i in range(1, nz - 1):
        for j in range(nt):
            if keep[i, j]:
                r = position[i, j]
                for q in range(b.shape[0]):
                    out[q, i, j] = b[q, r]
    return out


@njit(cache=True)
def film_coefficients(clearance, kin, cos3, sin3, zn, zf, delta3, row_width, dx, dz, mu0,
                      ubar, area, r_prev, inv_dt):
    """Films and FV coefficients of a rigid-surface film in one pass (no contact model).

    ``kin`` = (ex, ey, sx, sy, vx, vy, wsx, wsy); ``cos3``/``sin3``/``delta3`` stack the
    node, east-face and north-face values (the north ones in rows 0..nz-2). Same formulas
    as :func:`crankdyn.bearings.film.film`, :func:`~crankdyn.bearings.film.film_rate` and
    :func:`crankdyn.bearings.reynolds.assemble.coefficients_from_film`; ``inv_dt = 0``
    gives the quasi-static squeeze terms. Returns (h, gb, gz, cb, squeeze0, squeeze_r,
    min film), ``h`` (3, nz, nt) the node, east-face and north-face films stacked.
    """
    nz, nt = zn.shape
    ex, ey, sx, sy, vx, vy, wsx, wsy = kin
    h = np.empty((3, nz, nt))
    gb = np.empty((nz, nt))
    gz = np.empty((nz - 1, nt))
    cb = np.empty((nz, nt))
    sq0 = np.empty((nz, nt))
    sqr = np.empty((nz, nt))
    kb = 12.0 * mu0 * dx
    kz = 12.0 * mu0 * dz
    hmin = np.inf
    for i in range(nz):
        w = row_width[i]
        for j in range(nt):
            z = zn[i, j]
            for f in range(3):
                if f == 2 and i == nz - 1:
                    continue
                zz = zf[i, j] if f == 2 else z
                hf = clearance - (ex + sx * zz) * cos3[f, i, j] - (ey + sy * zz) * sin3[f, i, j]
                hf += delta3[f, i, j]
                h[f, i, j] = hf
                hmin = min(hmin, hf)
            he = h[1, i, j]
            gb[i, j] = he * he * he * w / kb
            cb[i, j] = ubar * w * he
            if i < nz - 1:
                hn = h[2, i, j]
                gz[i, j] = hn * hn * hn * dx / kz
            hdot = -(vx + wsx * z) * cos3[0, i, j] - (vy + wsy * z) * sin3[0, i, j]
            a = area[i, j]
            if inv_dt == 0.0:
                sq0[i, j] = a * hdot
                sqr[i, j] = a * hdot
            else:
                hn0 = h[0, i, j]   # fill storage, see assemble.coefficients_from_film
                rp = r_prev[i, j]
                if hdot > 0.0:     # opening film: fill at the new time
                    sq0[i, j] = a * (hdot + hn0 * rp * inv_dt)
                    sqr[i, j] = a * (hdot + hn0 * inv_dt)
                else:              # closing film: fill of the step before
                    sq0[i, j] = a * ((1.0 - rp) * hdot + hn0 * rp * inv_dt)
                    sqr[i, j] = a * hn0 * inv_dt
    return h, gb, gz, cb, sq0, sqr, hmin


@njit(cache=True)
def adjoint_jacobian(lam, p, r, rp, hdot, inv_dt, gb, gz, hr_e, hr_n, dhr_e, dhr_n, dhr_node,
                     se, sf, sn, row_width, area, ubar, east_upwind):
    """``-sum_n lam_n dR_n/dx_d``: the 4 x 8 force Jacobian from the adjoint ``lam``.

    ``lam`` (4, nz, nt) is zero off the free interior nodes. Face fluxes are summed by
    parts (a face flux leaves one control volume and enters its neighbour), so each face
    is visited once. Positions (d < 4) move the films: conductances, Couette fluxes and,
    with ``inv_dt > 0``, the fill storage ``h (r - r_prev) / dt``; velocities only the
    squeeze ``A hdot (1 - r)``, in a transient step ``A hdot (1 - r_prev)`` where the film
    closes (``hdot <= 0``, see ``assemble.coefficients_from_film``).
    """
    nz, nt = p.shape
    jac = np.zeros((4, 8))
    fb, fz, fs, fv = np.zeros(4), np.zeros(4), np.zeros(4), np.zeros(4)
    for i in range(nz):
        w = row_width[i]
        for j in range(nt):
            je = j + 1 if j < nt - 1 else 0
            r_up = r[i, j] if east_upwind else r[i, je]
            kb = 3.0 * gb[i, j] / hr_e[i, j] * (p[i, j] - p[i, je])
            cbb = ubar * w * (1.0 - r_up)
            has_n = i < nz - 1
            kz = 0.0
            if has_n:
                kz = 3.0 * gz[i, j] / hr_n[i, j] * (p[i, j] - p[i + 1, j])
            st = area[i, j] * dhr_node[i, j] * (rp[i, j] - r[i, j]) * inv_dt
            closing = inv_dt > 0.0 and hdot[i, j] <= 0.0
            sv = area[i, j] * (1.0 - (rp[i, j] if closing else r[i, j]))
            for d in range(4):  # this node's faces and volume, per direction
                fb[d] = (kb + cbb) * se[d, i, j] * dhr_e[i, j]
                fz[d] = kz * sf[d, i, j] * dhr_n[i, j] if has_n else 0.0
                fs[d] = st * sn[d, i, j]
                fv[d] = sv * sn[d, i, j]
            for a in range(4):
                la = lam[a, i, j]
                db = la - lam[a, i, je]
                dz = la - lam[a, i + 1, j] if has_n else 0.0
                for d in range(4):
                    jac[a, d] -= fb[d] * db + fz[d] * dz + fs[d] * la
                    jac[a, 4 + d] -= fv[d] * la
    return jac


@njit(cache=True)
def resultants(area, cosb, sinb, z, p):
    """(Fx, Fy, Mx, My) of the nodal pressure p on the journal: the trapezoid sums
    -sum A p cos, -sum A p sin, sum A p z sin, -sum A p z cos (z the node's axial place)."""
    out = np.zeros(4)
    nz, nt = p.shape
    for i in range(nz):
        for j in range(nt):
            wp = area[i, j] * p[i, j]
            out[0] -= wp * cosb[i, j]
            out[1] -= wp * sinb[i, j]
            out[2] += wp * z[i, j] * sinb[i, j]
            out[3] -= wp * z[i, j] * cosb[i, j]
    return out
