"""Finite-volume coefficients, residual and banded matrices of the Reynolds equation.

Discretisation (chosen instead of seed 000's bilinear elements with hourglass control, see
:mod:`crankdyn.bearings.reynolds`): vertex-centred finite volumes on the uniform (z, beta)
grid. Mass balance of the control volume of node n (net outflow, seed 001 eq. 1 with the
fill fraction theta = 1 - r)::

    R_n = sum_faces g_f (P_n - P_nb)                       Poiseuille, g = h_f^3 w / (12 mu0 d)
        + sum_faces +-Ubar w h_f (1 - r_upwind)            Couette, Ubar = R (w_j + w_s) / 2
        + A_n [hdot_n (1 - r_n) - h_n (r_n - r_prev,n) / dt] squeeze (theta hdot + h dtheta/dt)

with the film evaluated exactly at each face midpoint (second order), P the reduced pressure
(Barus) minus its cavitation value, and the fill carried upwind (first order, only where the
film is cavitated). ``R`` is affine in (P, r): ``R = K P + B r + c``; ``K`` is a symmetric
M-matrix (five-point, periodic in beta).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from crankdyn.bearings.reynolds.grid import FREE, Grid


@dataclass(frozen=True, eq=False)
class Coefficients:
    """Face conductances, Couette face fluxes and squeeze terms of one film state."""

    gb: np.ndarray  # (nz, ntheta) conductance of the face east of node (i, j)
    gz: np.ndarray  # (nz-1, ntheta) conductance of the face between rows i and i+1
    cb: np.ndarray  # (nz, ntheta) Couette flux Ubar w_i h_e through the east face
    squeeze0: np.ndarray  # (nz, ntheta) constant squeeze part A (hdot + h r_prev / dt)
    squeeze_r: np.ndarray  # (nz, ntheta) coefficient of r: A (hdot + h / dt)
    east_upwind: bool  # True when Ubar >= 0 (fill comes from node j into face j+1/2)


def coefficients_from_film(
    grid: Grid,
    mu0: float,
    ubar: float,
    h_node: np.ndarray,
    h_east: np.ndarray,
    h_north: np.ndarray,
    hdot: np.ndarray,
    r_prev: np.ndarray | None,
    dt: float | None,
) -> Coefficients:
    """Coefficients of the FV balance for the given (regularised) films."""
    w = grid.row_width[:, None]
    gb = h_east**3 * w / (12.0 * mu0 * grid.dx)
    gz = h_north**3 * grid.dx / (12.0 * mu0 * grid.dz)
    cb = ubar * w * h_east
    area = grid.area
    if dt is None:
        squeeze0 = squeeze_r = area * hdot  # read-only (quasi-static: theta hdot)
    else:
        # fill storage of one backward step, d(theta h)/dt ~ h (theta - theta_prev)/dt
        # + theta* hdot, with theta* the new fill where the film opens (hdot > 0) and the
        # previous fill where it closes: then the coefficient of r, A (max(hdot, 0) + h/dt),
        # is > 0 everywhere and every cavitated column diagonally dominant (theta* = theta
        # throughout loses that where the film closes within a step, hdot < -h/dt, and the
        # active set cycles; theta* = theta_prev throughout drives the fill of a fast
        # opening film below 0). Where the film closes the form is conservative with the
        # film one step back along the velocity, A [theta h - theta_prev (h - hdot dt)] / dt.
        rp = 0.0 if r_prev is None else r_prev
        opening = hdot > 0.0
        squeeze0 = area * (np.where(opening, 1.0, 1.0 - rp) * hdot + h_node * rp / dt)
        squeeze_r = area * (np.where(opening, hdot, 0.0) + h_node / dt)
    return Coefficients(gb, gz, cb, squeeze0, squeeze_r, ubar >= 0.0)


def residual(
    coef: Coefficients, p: np.ndarray, r: np.ndarray, with_squeeze: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Net outflow R of every control volume, and the face fluxes (beta, z).

    ``with_squeeze`` masks the nodes whose squeeze term is counted (all when None).
    """
    r_up = r if coef.east_upwind else np.roll(r, -1, axis=1)
    flux_b = coef.gb * (p - np.roll(p, -1, axis=1)) + coef.cb * (1.0 - r_up)
    flux_z = coef.gz * (p[:-1] - p[1:])
    res = flux_b - np.roll(flux_b, 1, axis=1)
    res[:-1] += flux_z
    res[1:] -= flux_z
    sq = coef.squeeze0 - coef.squeeze_r * r
    if with_squeeze is not None:
        sq = np.where(with_squeeze, sq, 0.0)
    return res + sq, flux_b, flux_z


@dataclass(frozen=True, eq=False)
class BandMap:
    """Index maps from stencil links of interior nodes to banded storage (built once).

    Interior nodes are numbered row-major over (i = 1..nz-2, j); ``pos[node]`` is the
    banded position. ``links`` are (row node, column node) pairs of the E, W, N, S links;
    ``sym_flat`` their flat offsets in pbtrf (lower) storage (the JFO matrix is assembled
    by :func:`crankdyn.bearings.reynolds.kernels.assemble_jfo`).
    """

    n: int
    k: int
    pos: np.ndarray
    node_i: np.ndarray
    node_j: np.ndarray
    links: tuple[tuple[np.ndarray, np.ndarray], ...]
    fixed: np.ndarray  # (n,) bool by node: Dirichlet supply node
    sym_lower: tuple[np.ndarray, ...]
    sym_flat: tuple[np.ndarray, ...]
    sym_diag: np.ndarray
    position: np.ndarray  # (nz, ntheta) banded position of interior nodes (grid.position)
    fixed_grid: np.ndarray  # (nz, ntheta) bool: Dirichlet supply node (end rows False)


def build_band_map(grid: Grid) -> BandMap:
    """Stencil link lists of ``grid``'s interior nodes."""
    nz, nt = grid.nz, grid.ntheta
    k = grid.half_band
    ii, jj = np.meshgrid(np.arange(1, nz - 1), np.arange(nt), indexing="ij")
    ii, jj = ii.ravel(), jj.ravel()
    node = (ii - 1) * nt + jj
    east = (ii - 1) * nt + (jj + 1) % nt
    west = (ii - 1) * nt + (jj - 1) % nt
    up = ii < nz - 2
    dn = ii > 1
    links = (
        (node, east),
        (node, west),
        (node[up], node[up] + nt),
        (node[dn], node[dn] - nt),
    )
    pos = grid.position[ii, jj]
    fixed = grid.kind[ii, jj] != FREE
    sym_lower, sym_flat = [], []
    for row, col in links:
        pr, pc = pos[row], pos[col]
        if np.any(np.abs(pr - pc) > k):
            raise AssertionError("band ordering broken")
        low = pr > pc
        sym_lower.append(low)
        sym_flat.append(pc[low] * (k + 1) + pr[low] - pc[low])
    return BandMap(
        grid.n_unknowns,
        k,
        pos,
        ii,
        jj,
        links,
        fixed,
        tuple(sym_lower),
        tuple(sym_flat),
        pos * (k + 1),
        np.ascontiguousarray(grid.position),
        np.ascontiguousarray(grid.kind > 0),
    )


def stencil_values(coef: Coefficients, bm: BandMap) -> tuple[np.ndarray, tuple[np.ndarray, ...]]:
    """Diagonal (by node) and E, W, N, S link values (by link) of K."""
    i, j = bm.node_i, bm.node_j
    nt = coef.gb.shape[1]
    ge = coef.gb[i, j]
    gw = coef.gb[i, (j - 1) % nt]
    gn = coef.gz[i, j]
    gs = coef.gz[i - 1, j]
    up = i < coef.gb.shape[0] - 2
    dn = i > 1
    return ge + gw + gn + gs, (-ge, -gw, -gn[up], -gs[dn])


def symmetric_band(
    bm: BandMap, diag: np.ndarray, offs: tuple[np.ndarray, ...], fixed: np.ndarray
) -> np.ndarray:
    """LAPACK pbtrf lower storage, shape (k+1, n), of K with ``fixed`` nodes set to identity."""
    n, k = bm.n, bm.k
    g = np.zeros((n, k + 1))
    flat = g.reshape(-1)
    flat[bm.sym_diag] = np.where(fixed, 1.0, diag)
    for t, (row, col) in enumerate(bm.links):
        low = bm.sym_lower[t]
        keep = ~(fixed[row[low]] | fixed[col[low]])
        flat[bm.sym_flat[t]] = np.where(keep, offs[t][low], 0.0)
    return g.T
