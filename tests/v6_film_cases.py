"""The V6 main bearing of examples/v6_engine.toml, a dynamically loaded journal orbit and
the JFO system of a transient step on it, shared by the Reynolds tests (importable from
every test folder: pytest puts this one, the conftest's, on ``sys.path``; not collected)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from crankdyn.bearings import (
    CircumferentialGroove,
    GreenwoodTripp,
    JournalBearing,
    JournalState,
    Oil,
)

C, L = 25e-6, 0.02  # clearance [m], length [m]
V6 = JournalBearing(  # without a contact model
    radius=0.03365, length=L, clearance=C,
    grooves=(CircumferentialGroove(z=0.0, width=0.003, pressure=3e5, arc=(0.0, math.pi)),),
)
#: the example's asperity contact: roughness 0.4 um, composite modulus steel on steel-backed
CONTACT = GreenwoodTripp(sigma=0.4e-6, modulus=1.008e11)
V6_CONTACT = dataclasses.replace(V6, contact=CONTACT)
OIL = Oil(viscosity=0.008, pressure_viscosity=1.5e-8)
OMEGA = 4500 * 2 * math.pi / 60  # 4500 rpm [rad/s]
DT = math.radians(1.0) / OMEGA  # 1 degree at 4500 rpm
GRID = (21, 121)


def orbit_state(n: int, omega: float = OMEGA) -> JournalState:
    """Journal state at step ``n`` of a loaded orbit: eccentricity ratio 0.45-0.85, tilted,
    moving (velocities by central differences of the position)."""
    def pos(t):
        eps = 0.65 + 0.2 * math.sin(3 * t)
        ang = -0.5 * math.pi + 0.8 * math.sin(t)
        return np.array([eps * C * math.cos(ang), eps * C * math.sin(ang)])

    t = OMEGA * n * DT
    x, v = pos(t), (pos(t + 1e-6) - pos(t - 1e-6)) / 2e-6 * OMEGA
    tilt = np.array([0.1, -0.05]) * C / L * math.cos(t)
    return JournalState(ex=x[0], ey=x[1], sx=tilt[0], sy=tilt[1], vx=v[0], vy=v[1],
                        omega_journal=omega)


def jfo_fields(coef, bands, p_fixed):
    """The :class:`lowrank.JfoFields` of the FV coefficients ``coef`` on ``bands`` (a band
    map) with the fixed pressures ``p_fixed``, and the JFO right-hand side in banded order."""
    from crankdyn.bearings.reynolds import kernels, lowrank

    rhs_g, diag, _, cav_diag, cav_link, _, _ = kernels.jfo_setup(
        coef.gb, coef.gz, coef.cb, coef.squeeze0, coef.squeeze_r, p_fixed, bands.fixed_grid,
        coef.east_upwind)
    fields = lowrank.JfoFields(bands.position, bands.fixed_grid, coef.gb, coef.gz, diag,
                               cav_diag, cav_link, coef.east_upwind, bands.k, bands.n)
    return fields, kernels.grid_to_band(rhs_g, bands.position, bands.n)


def jfo_system(solver, state: JournalState, previous):
    """The JFO system of ``solver``'s transient step (``DT``) to ``state`` from the solution
    ``previous``: ``(fields, rhs, cavitated, bands)`` -- :func:`jfo_fields`, the converged
    cavitated set (nz, nt) and the band map."""
    from crankdyn.bearings.reynolds import cavitation

    _, _, coef = solver._film_state(state, 1.0 - previous.fill, DT)
    res = cavitation.jfo(coef, solver.bands, solver._p_fixed, previous.cavitated_nodes)
    return (*jfo_fields(coef, solver.bands, solver._p_fixed), res.cav_grid, solver.bands)


def far_from_dominant(grid: tuple[int, int], east_upwind: bool, rng=None):
    """A plain bearing's JFO solver on a small ``grid`` and random coefficients whose fill
    columns are far from diagonally dominant (``squeeze_r = -0.9 cb``: a cavitated column's
    diagonal is a tenth of its link), so the no-pivot band LU refuses them and LAPACK gbtrf
    factorises. ``rng`` draws the coefficients (default: seed 7). Returns (solver,
    coefficients)."""
    from crankdyn.bearings import reynolds
    from crankdyn.bearings.reynolds.assemble import Coefficients

    solver = reynolds.Solver(JournalBearing(radius=0.03, length=0.02, clearance=C), OIL,
                             grid=grid, cavitation="jfo")
    nz, nt = grid
    rng = np.random.default_rng(7) if rng is None else rng
    coef = Coefficients(gb=1.0 + rng.random(grid), gz=1.0 + rng.random((nz - 1, nt)),
                        cb=np.ones(grid), squeeze0=rng.random(grid) - 0.5,
                        squeeze_r=np.full(grid, -0.9), east_upwind=east_upwind)
    return solver, coef
