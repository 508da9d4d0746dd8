"""Transient JFO inside a time integration: Jacobian with fill history, chained steps."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from crankdyn.bearings import reynolds
from v6_film_cases import DT, OIL, OMEGA, V6, C, L, orbit_state

# the V6 main bearing of examples/v6_engine.toml (coarser grid to keep the test fast)
GRID = (13, 72)
_orbit = orbit_state  # a dynamically loaded journal: eccentricity 0.45..0.85, line of
#                       centres swinging


def test_transient_jfo_jacobian_equals_central_differences_at_fixed_history():
    solver = reynolds.Solver(V6, OIL, grid=GRID, cavitation="jfo")
    prev = solver.solve(_orbit(0))
    prev = solver.solve(_orbit(1), previous=prev, dt=DT)  # a fill field with history
    st = _orbit(2)
    f, jac, sol = solver.force_and_jacobian(st, previous=prev, dt=DT)
    assert 0.05 < sol.cavitated_fraction < 0.95 and np.min(sol.fill) < 0.9
    x0 = np.concatenate([st.position, st.velocity])
    steps = 1e-7 * np.array([C, C, C / L, C / L] + [C * OMEGA] * 2 + [C * OMEGA / L] * 2)
    fd = np.zeros((4, 8))
    for k in range(8):
        d = np.zeros(8)
        d[k] = steps[k]
        fp = solver.solve(st.with_position((x0 + d)[:4]).with_velocity((x0 + d)[4:]), prev, DT)
        fm = solver.solve(st.with_position((x0 - d)[:4]).with_velocity((x0 - d)[4:]), prev, DT)
        assert np.array_equal(fp.cavitated_nodes, sol.cavitated_nodes)  # same active set
        fd[:, k] = (fp.generalized_force - fm.generalized_force) / (2 * steps[k])
    # at the converged active set the transient map (fill storage h (r - r_prev)/dt and
    # upwind fill transport included) is smooth; central differences with steps 1e-7 of the
    # scales are exact to O(step^2) + round-off ~1e-8: 1e-5 of each row's largest entry
    scale = np.abs(jac).max(axis=1, keepdims=True)
    assert np.all(np.abs(jac - fd) <= 1e-5 * scale)
    assert_allclose(f, sol.generalized_force, rtol=0, atol=0)


def test_forty_chained_steps_converge_and_do_not_depend_on_the_warm_start():
    solver = reynolds.Solver(V6, OIL, grid=GRID, cavitation="jfo")
    prev = solver.solve(_orbit(0))
    full_film = dataclasses.replace(prev, cavitated_nodes=np.zeros_like(prev.cavitated_nodes))
    iterations = []
    for n in range(1, 41):
        st = _orbit(n)
        # two "Newton iterates" near st, then the converged state, as an integrator calls it
        for shift in (2e-3 * C, 1e-3 * C, 0.0):
            f, jac, sol = solver.force_and_jacobian(
                st.with_position([st.ex + shift, st.ey - shift]), prev, DT
            )
            assert np.all(np.isfinite(f)) and np.all(np.isfinite(jac))
            iterations.append(sol.iterations)
        assert np.all((sol.fill >= 0.0) & (sol.fill <= 1.0 + 1e-12))
        if n % 10 == 0:  # a cold start (all full film) converges to the same solution
            cold = solver.solve(st, prev, DT, guess=full_film)
            assert_allclose(cold.generalized_force, sol.generalized_force, rtol=1e-12, atol=0)
        prev = sol
    # warm starts from the step before / the previous iterate: few active-set iterations
    assert max(iterations) <= 6
    assert np.mean(iterations) < 2.5


def test_guess_of_another_grid_is_refused():
    import pytest

    from crankdyn.errors import BearingError

    other = reynolds.Solver(V6, OIL, grid=(11, 60), cavitation="jfo").solve(_orbit(0))
    solver = reynolds.Solver(V6, OIL, grid=GRID, cavitation="jfo")
    with pytest.raises(BearingError, match="guess"):
        solver.force_and_jacobian(_orbit(1), guess=other)
    with pytest.raises(BearingError, match="previous"):
        solver.solve(_orbit(1), previous="not a solution", dt=DT)


def test_fill_storage_is_upwind_in_time_and_keeps_cavitated_columns_dominant():
    """Backward step of the fill storage d(theta h)/dt = h (theta - theta_prev)/dt
    + theta* hdot with theta* the new fill where the film opens and the previous fill where
    it closes (assemble.coefficients_from_film). Where it closes this is conservative with
    the film one step back along the velocity, A [theta h - theta_prev (h - hdot dt)] / dt
    exactly (algebra: checked to round-off); the coefficient of r is > 0 everywhere, also
    where the film closes within one step (hdot < -h/dt)."""
    from crankdyn.bearings.reynolds.assemble import coefficients_from_film

    solver = reynolds.Solver(V6, OIL, grid=GRID, cavitation="jfo")
    g = solver.grid
    rng = np.random.default_rng(3)
    h = C * (0.3 + rng.random((g.nz, g.ntheta)))
    hdot = 3.0 * h / DT * (rng.random((g.nz, g.ntheta)) - 0.7)   # -2.1 .. 0.9 h per step
    r_prev, r = 0.5 * rng.random(h.shape), 0.5 * rng.random(h.shape)
    coef = coefficients_from_film(g, OIL.viscosity, 1.0, h, h, h[:-1], hdot, r_prev, DT)
    storage = coef.squeeze0 - coef.squeeze_r * r
    theta, theta_prev = 1 - r, 1 - r_prev
    closing = g.area * (theta * h - theta_prev * (h - hdot * DT)) / DT
    opening = g.area * (h * (theta - theta_prev) / DT + theta * hdot)
    exact = np.where(hdot > 0, opening, closing)
    assert_allclose(storage, exact, rtol=1e-12, atol=1e-12 * np.abs(exact).max())
    assert np.all(coef.squeeze_r > 0.0)
    assert np.any(hdot < -h / DT)      # the case where the implicit form loses dominance


@pytest.mark.parametrize("speed", [1.0, 2.0, 4.0])
@pytest.mark.parametrize("direction", [-1.2, 0.3, 2.0])
def test_fast_squeeze_converges_with_fill_in_range(speed, direction):
    """A journal moving ``speed`` clearances per 1 deg step from a cavitated history (towards
    the shell at -1.2 and 0.3 rad, away at 2.0): the active set converges and the fill stays
    in [0, 1]. Measured before the upwind-in-time storage: SolverError (set cycling) at
    speeds 1 and 2 towards the shell; fill down to -5 with theta_prev throughout."""
    solver = reynolds.Solver(V6, OIL, grid=GRID, cavitation="jfo")
    prev = solver.solve(_orbit(0))
    v = speed * C / DT
    fast = _orbit(1).with_velocity([v * math.cos(direction), v * math.sin(direction)])
    sol = solver.solve(fast, prev, DT)
    assert sol.iterations <= 10
    assert np.all((sol.fill >= 0.0) & (sol.fill <= 1.0 + 1e-12))
    assert np.all(np.isfinite(sol.generalized_force))
