"""numba kernels of the film state and the outputs: films and FV coefficients in one pass,
force resultants, and the adjoint form of the 4 x 8 force Jacobian (seed 000 eq. 15-21)."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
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


@njit(cache=True, nogil=True)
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


@njit(cache=True, nogil=True)
def film_coefficients(clearance, kin, cos3, sin3, zn, zf, delta3, row_width, dx, dz, mu0,
                      ubar, area, r_prev, inv_dt):
    """Films and FV coefficients of a rigid-surface film in one pass (no contact model).

    ``kin`` = (ex, ey, sx, sy, vx, vy, wsx, wsy); ``cos3``/``sin3``/``delta3`` stack the
    node, east-face and north-face values (the north ones in rows 0..nz-2). Same formulas
    as :func:`crankdyn.bearings.film.film`, :func:`~crankdyn.bearings.film.film_rate` and
    :func:`crankdyn.bearings.reynolds.assemble.coefficients_from_film`; ``inv_dt = 0``
    gives the quasi-static squeeze terms. Returns (h, gb, gz, cb, squeeze0, squeeze_r,
    hdot, min film), ``h`` (3, nz, nt) the node, east-face and north-face films stacked.
    """
    nz = zn.shape[0]
    h = _raw_films(clearance, kin, cos3, sin3, zn, zf, delta3)
    gb, gz, cb, sq0, sqr, hdot = _coefficients(h, kin, cos3, sin3, zn, row_width, dx, dz, mu0,
                                               ubar, area, r_prev, inv_dt)
    hmin = min(h[0].min(), h[1].min(), h[2, :nz - 1].min())
    return h, gb, gz, cb, sq0, sqr, hdot, hmin


@njit(cache=True, nogil=True)
def film_coefficients_contact(clearance, kin, cos3, sin3, zn, zf, delta3, row_width, dx, dz,
                              mu0, ubar, area, r_prev, inv_dt, contact):
    """:func:`film_coefficients` of a film with Greenwood--Tripp contact, in one pass.

    ``contact`` = (h0, sigma, scale, exponent, cutoff) of
    :func:`crankdyn.bearings.contact.contact_parameters`. The solver sees the regularised
    film (:func:`crankdyn.bearings.contact.regularised_film`) at nodes and faces; the
    asperity pressure (:func:`~crankdyn.bearings.contact.contact_pressure`) is evaluated
    from the raw nodal film. Returns (h, hr, dhr, gb, gz, cb, squeeze0, squeeze_r, hdot,
    pc, dpc, ok, n_contact): ``h`` the raw nodal film (nz, nt), ``hr`` = h_r(h) and
    ``dhr`` = dh_r/dh stacked (3, nz, nt) like ``h`` of :func:`film_coefficients`, ``ok``
    False where a regularised film is not finite and > 0, ``n_contact`` the number of
    nodes with asperity pressure.
    """
    nz, nt = zn.shape
    h0, sigma, scale, exponent, cutoff = contact
    h3 = _raw_films(clearance, kin, cos3, sin3, zn, zf, delta3)
    hr, dhr, lo, hi = _regularised_films(h3, 4.0 * h0 * h0)
    h = h3[0].copy()
    ok = lo > 0.0 and hi < np.inf  # h finite (a JournalState is): h_r is never NaN
    gb, gz, cb, sq0, sqr, hdot = _coefficients(hr, kin, cos3, sin3, zn, row_width, dx, dz, mu0,
                                               ubar, area, r_prev, inv_dt)
    pc = np.zeros((nz, nt))
    dpc = np.zeros((nz, nt))
    n_contact = 0
    for i in range(nz):
        for j in range(nt):
            gap = cutoff - h[i, j] / sigma  # contact.contact_pressure
            if gap > 0.0:
                gap_m1 = gap ** (exponent - 1.0)
                pc[i, j] = scale * gap_m1 * gap
                dpc[i, j] = -scale * exponent * gap_m1 / sigma
                n_contact += 1
    return h, hr, dhr, gb, gz, cb, sq0, sqr, hdot, pc, dpc, ok, n_contact


@njit(cache=True, nogil=True)
def _regularised_films(h, four_h0sq):
    """Regularised films h_r with dh_r/dh of the raw films ``h`` (3, nz, nt; nodes, east and
    north faces, :func:`crankdyn.bearings.contact.regularised_film`), with the smallest and
    largest h_r (the unused last north row is skipped)."""
    _, nz, nt = h.shape
    hr = np.zeros((3, nz, nt))
    dhr = np.zeros((3, nz, nt))
    lo, hi = np.inf, 0.0
    for f in range(3):
        rows = nz - 1 if f == 2 else nz
        for i in range(rows):
            for j in range(nt):
                x = h[f, i, j]
                root = np.sqrt(x * x + four_h0sq)
                v = 0.5 * (x + root)
                hr[f, i, j] = v
                dhr[f, i, j] = 0.5 * (1.0 + x / root)
                lo = min(lo, v)
                hi = max(hi, v)
    return hr, dhr, lo, hi


@njit(cache=True, nogil=True)
def _raw_films(clearance, kin, cos3, sin3, zn, zf, delta3):
    """Films at nodes, east and north faces (3, nz, nt), :func:`crankdyn.bearings.film.film`
    (the north rows < nz - 1; row nz - 1 of the north film is 0)."""
    nz, nt = zn.shape
    ex, ey, sx, sy = kin[0], kin[1], kin[2], kin[3]
    h = np.zeros((3, nz, nt))
    for f in range(3):
        rows = nz - 1 if f == 2 else nz
        for i in range(rows):
            for j in range(nt):
                zz = zf[i, j] if f == 2 else zn[i, j]
                hf = clearance - (ex + sx * zz) * cos3[f, i, j] - (ey + sy * zz) * sin3[f, i, j]
                h[f, i, j] = hf + delta3[f, i, j]
    return h


@njit(cache=True, nogil=True)
def _coefficients(h, kin, cos3, sin3, zn, row_width, dx, dz, mu0, ubar, area, r_prev, inv_dt):
    """FV coefficients (gb, gz, cb, squeeze0, squeeze_r) and squeeze rate hdot of the films
    ``h`` (3, nz, nt) the solver sees (:func:`film_coefficients`)."""
    nz, nt = zn.shape
    vx, vy, wsx, wsy = kin[4], kin[5], kin[6], kin[7]
    gb = np.empty((nz, nt))
    gz = np.empty((nz - 1, nt))
    cb = np.empty((nz, nt))
    sq0 = np.empty((nz, nt))
    sqr = np.empty((nz, nt))
    hdot = np.empty((nz, nt))
    kb = 12.0 * mu0 * dx
    kz = 12.0 * mu0 * dz
    for i in range(nz):
        w = row_width[i]
        for j in range(nt):
            he = h[1, i, j]
            gb[i, j] = he * he * he * w / kb
            cb[i, j] = ubar * w * he
            if i < nz - 1:
                hn = h[2, i, j]
                gz[i, j] = hn * hn * hn * dx / kz
            z = zn[i, j]
            hd = -(vx + wsx * z) * cos3[0, i, j] - (vy + wsy * z) * sin3[0, i, j]
            hdot[i, j] = hd
            a = area[i, j]
            if inv_dt == 0.0:
                sq0[i, j] = a * hd
                sqr[i, j] = a * hd
            else:
                hn0 = h[0, i, j]   # fill storage, see assemble.coefficients_from_film
                rp = r_prev[i, j]
                if hd > 0.0:       # opening film: fill at the new time
                    sq0[i, j] = a * (hd + hn0 * rp * inv_dt)
                    sqr[i, j] = a * (hd + hn0 * inv_dt)
                else:              # closing film: fill of the step before
                    sq0[i, j] = a * ((1.0 - rp) * hd + hn0 * rp * inv_dt)
                    sqr[i, j] = a * hn0 * inv_dt
    return gb, gz, cb, sq0, sqr, hdot


@njit(cache=True, nogil=True)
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


@njit(cache=True, nogil=True)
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


@njit(cache=True, nogil=True)
def contact_jacobian(area, cosb, sinb, z, dpc, sens):
    """(4, 4) derivative of the asperity resultants (Fx, Fy, Mx, My) by (ex, ey, sx, sy):
    :func:`resultants` of ``dpc * sens[d]`` (dp_c/dh dh/dx_d) for each column d."""
    out = np.zeros((4, 4))
    for d in range(4):
        out[:, d] = resultants(area, cosb, sinb, z, dpc * sens[d])
    return out
