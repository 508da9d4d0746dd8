"""Derived outputs of a converged film (force, moment, friction, flows) and its Jacobian."""

from __future__ import annotations

import numpy as np

from crankdyn.bearings.reynolds import film_kernels
from crankdyn.bearings.reynolds.assemble import residual
from crankdyn.bearings.reynolds.grid import FREE
from crankdyn.bearings.reynolds.solution import ReynoldsSolution


def assemble_solution(solver, st, films, hr, coef, res) -> tuple[ReynoldsSolution, np.ndarray]:
    """The :class:`ReynoldsSolution` of an active-set result and dp/dq (for the Jacobian).

    Only what a Newton iterate needs is computed here (pressure, force, moment, fill);
    the other outputs are evaluated by :class:`_Derived` when first read. ``films`` is the
    :class:`~crankdyn.bearings.reynolds.solve.FilmFields` of the state (the asperity
    pressure comes from there: computed once per film state).
    """
    g = solver.grid
    p, dpdq = solver.oil.pressure(res.p + solver._q_cav)
    force, moment = _force(solver, p)
    force_c = np.zeros(2)
    pc = films.pc
    if films.in_contact:
        force_c, moment_c = _force(solver, pc)
        force, moment = force + force_c, moment + moment_c
    fill = 1.0 - res.r if solver.cavitation == "jfo" else np.ones_like(p)
    h = films.h
    for arr in (p, fill, h):
        arr.setflags(write=False)
    derived = _Derived(solver, st, h, hr[0][0], p, res, fill, coef, pc)
    sol = ReynoldsSolution(
        state=st,
        cavitation=solver.cavitation,
        force=force,
        moment=moment,
        pressure=p,
        film=h,
        fill=fill,
        contact_force=force_c,
        iterations=res.iterations,
        beta=g.beta,
        z=g.z,
        cavitated_nodes=res.cav.copy(),
        complementarity_violations=res.violations,
        proposed_cavitated_nodes=(res.cav.copy() if res.next_cav is None
                                  else np.array(res.next_cav, dtype=bool)),
        _derived=derived,
    )
    return sol, dpdq


def _force(solver, p) -> tuple[np.ndarray, np.ndarray]:
    """Force and moment of the nodal pressure p on the journal (trapezoid sums)."""
    out = film_kernels.resultants(solver.grid.area, solver._cos[0], solver._sin[0], solver._zn, p)
    return out[:2], out[2:]


class _Derived:
    """Lazy outputs of one solution (held by it; the factorisation is not kept).

    Pickled (or deep-copied) it evaluates every output and keeps only the values, so a
    solution travels without its solver."""

    NAMES = ("extremes", "friction", "flows", "cavitated_fraction")

    def __init__(self, solver, st, h, h_r, p, res, fill, coef, pc) -> None:
        self.solver, self.st, self.h, self.h_r, self.p = solver, st, h, h_r, p
        self.pshift, self.r, self.cav = res.p, res.r, res.cav
        self.fill, self.coef, self.pc = fill, coef, pc
        self.values: dict | None = None

    def __call__(self, name: str):
        if self.values is not None:
            return self.values[name]
        return getattr(self, "_" + name)()

    def __getstate__(self) -> dict:
        return {"values": {name: self(name) for name in self.NAMES}}

    def __setstate__(self, state: dict) -> None:
        self.values = state["values"]

    def _extremes(self):
        g = self.solver.grid
        ptot = self.p if self.pc is None else self.p + self.pc
        hmin_idx = np.unravel_index(np.argmin(self.h), self.h.shape)
        pmax_idx = np.unravel_index(np.argmax(ptot), ptot.shape)
        return (
            float(self.h[hmin_idx]),
            (float(g.beta[hmin_idx[1]]), float(g.z[hmin_idx[0]])),
            float(ptot[pmax_idx]),
            (float(g.beta[pmax_idx[1]]), float(g.z[pmax_idx[0]])),
        )

    def _friction(self):
        pc = np.zeros_like(self.p) if self.pc is None else self.pc
        return _friction(self.solver, self.st, self.h_r, self.p, self.pshift, self.fill,
                         self.coef, pc)

    def _flows(self):
        g, coef = self.solver.grid, self.coef
        free = g.kind == FREE
        rnet, flux_b, _ = residual(coef, self.pshift, self.r, with_squeeze=free)
        n_sup = len(self.solver.brg.supplies)
        inflow = tuple(float(np.sum(rnet[g.kind == k + 1])) for k in range(n_sup))
        side = float(np.sum(coef.gz[0] * (self.pshift[1] - self.pshift[0])))
        side += float(np.sum(coef.gz[-1] * (self.pshift[-2] - self.pshift[-1])))
        circ = flux_b.sum(axis=0)
        circ.setflags(write=False)
        return inflow, side, circ

    def _cavitated_fraction(self):
        g, bm = self.solver.grid, self.solver.bands
        cav_area = np.zeros(self.p.shape)
        cav_area[bm.node_i, bm.node_j] = self.cav
        return float(np.sum(g.area * cav_area) / np.sum(g.area))


def _friction(solver, st, h_r, p, pshift, fill, coef, pc) -> tuple[float, float]:
    """Journal friction torque (Couette shear on the filled fraction + pressure-gradient
    shear, the latter integrated by parts: -(R/2) int p dh/dbeta) and dissipated power."""
    g, brg, oil = solver.grid, solver.brg, solver.oil
    radius = brg.radius
    dw = st.omega_journal - st.omega_shell
    zn = solver._zn
    dh_db = (st.ex + st.sx * zn) * solver._sin[0] - (st.ey + st.sy * zn) * solver._cos[0]
    if solver._delta is not None:
        d = solver._delta
        dh_db = dh_db + (np.roll(d, -1, axis=1) - np.roll(d, 1, axis=1)) / (2.0 * g.dbeta)
    mu = oil.mu(p)
    w = g.area
    couette = np.sum(w * mu * radius * dw * fill / h_r) * radius
    pressure_part = -0.5 * np.sum(w * p * dh_db)  # -(R/2) int p dh/dbeta dbeta dz
    torque = float(couette + pressure_part)
    dissipation = np.sum(w * mu * fill * (radius * dw) ** 2 / h_r)
    dp_b = p - np.roll(p, -1, axis=1)
    dq_b = pshift - np.roll(pshift, -1, axis=1)
    dissipation += np.sum(coef.gb * dq_b * dp_b)
    dissipation += np.sum(coef.gz * (pshift[:-1] - pshift[1:]) * (p[:-1] - p[1:]))
    if brg.contact is not None and dw != 0.0:
        tc = brg.contact.friction_coefficient * radius * float(np.sum(w * pc))
        torque += float(np.sign(dw)) * tc
        dissipation += abs(dw) * tc
    return torque, float(dissipation)


def jacobian(solver, st, films, hr, coef, res, r_prev, dt, dpdq) -> np.ndarray:
    """4 x 8 derivative of (Fx, Fy, Mx, My) w.r.t. (ex, ey, sx, sy, vx, vy, wsx, wsy).

    Adjoint form of the perturbation solve (seed 000 eq. 15-21): with the final system
    A du = -dR/dx and dF = G^T du, one back-substitution with the 4 rows of G (A^T lam = G)
    replaces 8 solves, then dF/dx_k = lam^T (-dR/dx_k) (:func:`film_kernels.adjoint_jacobian`).
    """
    g, bm = solver.grid, solver.bands
    free = keep_lam = solver._free
    if solver.cavitation == "jfo":
        keep_g = free & ~res.cav_grid
    elif solver.cavitation == "half-sommerfeld":
        keep_g = free & (res.p > 0.0)
    else:  # cavitated rows of the Swift-Stieber balance are not imposed: no adjoint there
        cav_g = np.zeros((g.nz, g.ntheta), dtype=bool)
        cav_g[bm.node_i, bm.node_j] = res.cav
        keep_g, keep_lam = free, free & ~cav_g
    weight = g.area * dpdq
    b = film_kernels.adjoint_rhs(weight, solver._cos[0], solver._sin[0], solver._zn, keep_g,
                                 bm.position, bm.n)
    res.factorisation.solve_transpose_rows(b)
    lam_grid = film_kernels.band_to_grid(b, bm.position, keep_lam)
    p = res.p if res.p_system is None else res.p_system
    ubar = solver._ubar(st)
    rp = solver._zeros if r_prev is None else r_prev
    inv_dt = 0.0 if dt is None else 1.0 / dt
    sn, se, sf = solver._sens
    hdot = films.hdot if dt else solver._zeros
    jac = film_kernels.adjoint_jacobian(
        lam_grid, p, res.r, rp, hdot, inv_dt, coef.gb, coef.gz, hr[1][0], hr[2][0], hr[1][1],
        hr[2][1], hr[0][1], se, sf, sn, g.row_width, g.area, ubar, coef.east_upwind,
    )
    if films.in_contact:  # the asperity pressure moves with the film: dp_c/dh dh/dx_d
        jac[:, :4] += film_kernels.contact_jacobian(g.area, solver._cos[0], solver._sin[0],
                                                    solver._zn, films.dpc, sn)
    return jac
