"""Fused numba film state of a bearing with Greenwood--Tripp contact (issue 7 speed-up).

``Solver._film_state`` evaluates films, regularised films, squeeze rate, FV coefficients
and asperity pressure in one kernel (``film_kernels.film_coefficients_contact``). Reference:
the public numpy formulas it replaces (``film.film``, ``film.film_rate``,
``contact.regularised_film``, ``contact.contact_pressure``,
``assemble.coefficients_from_film``). Tolerance rtol 1e-13: the same IEEE operations in
the same order except x^3 (x*x*x vs pow) and 1/dt (multiplied vs divided), each <= 1 ulp,
and numpy's SIMD pow vs libm pow in the asperity pressure (<= 1 ulp): 1e-13 leaves two
orders of margin and fails on any change of formula. The asperity force and its part of the
Jacobian are checked against the resultant of ``contact_pressure`` and against central
finite differences of the force at a held cavitation set (the discrete map is then smooth).
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from crankdyn.bearings import (
    JournalState,
    reynolds,
)
from crankdyn.bearings.contact import contact_pressure, regularised_film
from crankdyn.bearings.film import film, film_rate
from crankdyn.bearings.reynolds import film_kernels
from crankdyn.bearings.reynolds.assemble import coefficients_from_film
from crankdyn.errors import SolverError
from v6_film_cases import CONTACT, DT, GRID, OIL, OMEGA, V6_CONTACT, C

V6 = V6_CONTACT  # this file's bearing: with the example's contact model
STATES = {
    "thick film": JournalState(ex=3e-6, ey=-1.2e-5, vx=1e-3, vy=-2e-3, omega_journal=OMEGA),
    "mid-plane contact": JournalState(ex=2e-6, ey=-2.48e-5, vx=-1e-3, vy=2e-3, wsx=0.05,
                                      omega_journal=OMEGA),
    # misaligned: 4 um film at mid-plane, 0.09 um (0.23 sigma) at the edge z = L/2
    "edge contact": JournalState(ex=0.5e-6, ey=-2.1e-5, sx=0.3e-4, sy=-3.9e-4, vx=1e-3,
                                 vy=-5e-4, wsy=-0.1, omega_journal=OMEGA),
    "beyond clearance": JournalState(ex=-3e-6, ey=2.55e-5, sy=3.4e-4, vy=1e-3,
                                     omega_journal=OMEGA),
}


def _close(actual, desired, rtol=1e-13):
    """Elementwise to rtol, entries near zero relative to the field's largest."""
    desired = np.asarray(desired)
    assert_allclose(actual, desired, rtol=rtol, atol=rtol * float(np.abs(desired).max()))


def _numpy_film_state(solver, st, r_prev, dt):
    """The unfused film state: public numpy formulas at nodes, east and north faces."""
    cs, sn, dl = solver._cos, solver._sin, solver._delta_faces
    h = (film(C, st, cs[0], sn[0], solver._zn, dl[0]), film(C, st, cs[1], sn[1], solver._zn, dl[1]),
         film(C, st, cs[2], sn[2], solver._zf, dl[2]))
    hr = tuple(regularised_film(CONTACT, x) for x in h)
    hdot = film_rate(st, cs[0], sn[0], solver._zn)
    coef = coefficients_from_film(solver.grid, OIL.viscosity, solver._ubar(st), hr[0][0],
                                  hr[1][0], hr[2][0], hdot, r_prev, dt)
    return h, hr, hdot, coef, contact_pressure(CONTACT, h[0])


@pytest.mark.parametrize("transient", [False, True])
@pytest.mark.parametrize("name", list(STATES))
def test_fused_contact_film_state_equals_the_numpy_formulas(name, transient):
    deformation = 1e-6 * np.cos(np.linspace(0, 2 * np.pi, GRID[1], endpoint=False))[None, :]
    solver = reynolds.Solver(V6, OIL, GRID, "jfo",
                             deformation=np.repeat(deformation, GRID[0], axis=0))
    st = STATES[name]
    rng = np.random.default_rng(7)
    r_prev = rng.uniform(0.0, 0.5, (GRID[0], GRID[1])) if transient else None
    dt = DT if transient else None
    films, hr, coef = solver._film_state(st, r_prev, dt)
    h, hr_ref, hdot, coef_ref, (pc, dpc) = _numpy_film_state(solver, st, r_prev, dt)
    _close(films.h, h[0])
    for k in range(3):
        _close(hr[k][0], hr_ref[k][0])
        _close(hr[k][1], hr_ref[k][1])
    _close(films.hdot, hdot)
    for f in ("gb", "gz", "cb", "squeeze0", "squeeze_r"):
        _close(getattr(coef, f), getattr(coef_ref, f))
    assert coef.east_upwind == coef_ref.east_upwind
    _close(films.pc, pc)
    _close(films.dpc, dpc)
    assert films.in_contact == (name != "thick film") == bool(np.any(pc > 0.0))


@pytest.mark.parametrize("name", ["mid-plane contact", "edge contact", "beyond clearance"])
def test_contact_force_is_the_resultant_of_the_asperity_pressure(name):
    solver = reynolds.Solver(V6, OIL, GRID, "jfo")
    sol = solver.solve(STATES[name])
    pc, _ = contact_pressure(CONTACT, sol.film)
    area, cosb, sinb = solver.grid.area, solver._cos[0], solver._sin[0]
    expected = [-np.sum(area * pc * cosb), -np.sum(area * pc * sinb)]
    # 1e-12: the kernel sums node by node, numpy pairwise (2541 terms of one sign)
    assert_allclose(sol.contact_force, expected, rtol=1e-12)
    assert np.hypot(*sol.contact_force) > 0.0
    assert sol.max_pressure >= float(pc.max())  # extremes include the asperity pressure


def _fd_jacobian(solver, st, prev, dt, held, steps):
    """Central differences of the generalized force at the held cavitation set."""
    x0 = np.array([st.ex, st.ey, st.sx, st.sy, st.vx, st.vy, st.wsx, st.wsy])
    cols = []
    for k, step in enumerate(steps):
        f = []
        for sign in (1.0, -1.0):
            x = x0.copy()
            x[k] += sign * step
            s = st.with_position(x[:4]).with_velocity(x[4:])
            f.append(solver.force_and_jacobian(s, prev, dt, guess=held, fixed_set=True)[0])
        cols.append((f[0] - f[1]) / (2.0 * step))
    return np.array(cols).T


@pytest.mark.parametrize("transient", [False, True])
@pytest.mark.parametrize("name", ["mid-plane contact", "edge contact"])
def test_contact_jacobian_matches_central_differences(name, transient):
    solver = reynolds.Solver(V6, OIL, GRID, "jfo")
    st = STATES[name]
    prev = solver.solve(st.with_position([st.ex * 0.98, st.ey * 0.98])) if transient else None
    dt = DT if transient else None
    _, jac, sol = solver.force_and_jacobian(st, prev, dt)
    steps = [2e-10, 2e-10, 2e-10 / 0.02, 2e-10 / 0.02, 1e-5, 1e-5, 1e-3, 1e-3]
    fd = _fd_jacobian(solver, st, prev, dt, sol, steps)
    # central differences at a held set: measured 0.6e-7..2.2e-6 of the row's largest entry
    # (per row: mixed units), the same for steps 1e-10..5e-10 m; 2e-5 leaves ten times that
    # and is below the asperity part of the Jacobian (>= 1.5e-4 of the row, checked below),
    # so a missing or wrong asperity term fails
    scale = np.abs(jac).max(axis=1, keepdims=True)
    assert np.all(np.abs(fd - jac) <= 2e-5 * scale)
    films = solver._film_state(st, None if prev is None else 1.0 - prev.fill, dt)[0]
    contact_part = film_kernels.contact_jacobian(solver.grid.area, solver._cos[0],
                                                 solver._sin[0], solver._zn, films.dpc,
                                                 solver._sens[0])
    assert np.all(np.abs(contact_part).max(axis=1) > 1e-4 * scale[:, 0])


def test_asperity_jacobian_matches_central_differences_of_the_asperity_resultants():
    solver = reynolds.Solver(V6, OIL, GRID, "jfo")
    st = STATES["edge contact"]
    area, cosb, sinb, zn = solver.grid.area, solver._cos[0], solver._sin[0], solver._zn

    def resultants(s):
        pc, _ = contact_pressure(CONTACT, film(C, s, cosb, sinb, zn, None))
        return film_kernels.resultants(area, cosb, sinb, zn, pc)

    x0 = np.array([st.ex, st.ey, st.sx, st.sy])
    fd = np.zeros((4, 4))
    for d, step in enumerate([1e-10, 1e-10, 1e-10 / 0.02, 1e-10 / 0.02]):
        e = np.zeros(4)
        e[d] = step
        fd[:, d] = (resultants(st.with_position(x0 + e))
                    - resultants(st.with_position(x0 - e))) / (2.0 * step)
    dpc = solver._film_state(st, None, None)[0].dpc
    jac_c = film_kernels.contact_jacobian(area, cosb, sinb, zn, dpc, solver._sens[0])
    # truncation ~ (step / (4 sigma - h))^2 E(E-1)/6 ~ (1e-10 / 1.5e-6)^2 * 6 ~ 3e-8
    assert_allclose(jac_c, fd, rtol=1e-6, atol=1e-6 * np.abs(fd).max())
    assert np.abs(jac_c).max() > 0.0


def test_regularised_film_underflow_raises_solver_error_on_the_fused_path():
    solver = reynolds.Solver(V6, OIL, GRID, "jfo")
    far = JournalState(ex=0.0, ey=-10.0, omega_journal=OMEGA)  # h_r = (h + |h|) / 2 = 0
    with pytest.raises(SolverError, match="regularised film underflows"):
        solver.solve(far)
