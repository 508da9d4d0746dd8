"""Fast Reynolds path (numba band LU, adjoint Jacobian kernel, lazy outputs) and held sets.

The reference numbers below were computed with the implementation before the speed-up
(LAPACK gbtrf / pbtrf, numpy assembly, eager outputs; crankdyn tree of 2026-12-14) at the
same states, grid and oil, by ``Solver(V6, OIL, (21, 121), cav).force_and_jacobian``. The
new path solves the same discrete equations another way (numba band LU with a threshold
pivot test instead of gbtrf, adjoint Jacobian summed by parts), so values agree to round-off:
forces are sums of +-1e6 Pa nodal terms cancelling to ~1e3 N, so relative differences of
~1e-13 are seen; rtol 1e-10 leaves three digits of margin and fails on any real change.

The transient JFO entry was recomputed (same call) when the fill storage became upwind in
time (the previous fill in the squeeze term where the film closes,
``assemble.coefficients_from_film``): it moved the force by 5e-10 and the Jacobian by 2e-10
relative at this state; the numba coefficients agree with the numpy
``coefficients_from_film`` to 2e-16 (checked when recomputing).
"""

from __future__ import annotations

import dataclasses
import pickle
import warnings

import numpy as np
import pytest
from numpy.testing import assert_allclose

from crankdyn.bearings import (
    GreenwoodTripp,
    JournalBearing,
    JournalState,
    reynolds,
)
from crankdyn.bearings.reynolds import band_lu, kernels
from crankdyn.bearings.reynolds import cavitation as cav_models
from crankdyn.errors import BearingError, SolverError
from v6_film_cases import DT, GRID, OIL, OMEGA, V6, C, far_from_dominant

S0 = JournalState(ex=3.0e-6, ey=-1.9e-5, sx=5e-6, sy=-2e-6, vx=1.5e-3, vy=-2.5e-3,
                  omega_journal=OMEGA)
S1 = JournalState(ex=3.6e-6, ey=-1.98e-5, sx=5.5e-6, sy=-2.5e-6, vx=1.6e-3, vy=-2.0e-3,
                  omega_journal=OMEGA)  # eccentricity ratio 0.80
S2 = JournalState(ex=-4.0e-6, ey=-2.2e-5, sy=3e-6, vx=-1e-3, vy=-3e-3,
                  omega_journal=OMEGA)  # eccentricity ratio 0.89

REFERENCE = {  # before the speed-up; "transient": S1 with previous = steady S0 and DT
    ("jfo", "transient"): {  # recomputed after the fill-storage form changed (see above)
        "force": [-672.1935942880973, 47742.49055034119, -1.6823326237375853,
                  -0.22335472810843507],
        "jacobian": [
            [-3278345539.019954, 4038371280.5084352, -140781.57762580406, 305957.33315191127,
             -2433060.9560197257, 4869138.984662584, -72.64019942931249, 230.78149628296993],
            [16669259182.256008, -70354006266.119, 704438.4964075489, -2911286.772641636,
             5528282.327912859, -55405882.29634312, 288.493240815297, -1709.1650730346937],
            [-904788.1467790167, 3406679.8537148926, -79910.96455635491, 497399.39899812726,
             -337.9319704349866, 2399.525255304704, -23.692939642081924, 219.7297919520414],
            [-172114.96409460471, 370336.5773886264, -28606.926089163775, 26488.63520593945,
             -90.00216911067498, 322.61693414963855, -15.983207859326324, 22.738727230769076],
        ],
        "iterations": 4, "cavitated": 435, "friction_power": 1493.1055456774523,
        "side_flow": 6.52009990886552e-06,
    },
    ("jfo", "steady"): {
        "force": [475731.5066611522, 1681284.9810463532, 84.40333799777545, -21.14072530956514],
        "jacobian": [
            [-159637787108.3529, -466186942461.6526, 6408335.175834576, 20817878.806679167,
             -57409728.0431989, -141620909.6059959, 1793.8211647958383, 5080.447418801365],
            [-323224431549.52673, -1836088820080.7673, 14541707.737723686, 96072258.40719308,
             -137559284.31484133, -663736625.366166, 4909.708279732806, 28387.384602048336],
            [-17494759.02068666, -112111461.40478113, 5702923.453301946, 28127656.954973783,
             -5117.964542689427, -31151.049269252573, 1197.3076321641813, 5793.286543569378],
            [7588382.084392746, 23829539.71713133, -2521065.3996706665, -7048246.625532283,
             1860.0732733049908, 4948.515826252394, -484.1461863211773, -1216.3697501391239],
        ],
        "iterations": 5, "cavitated": 591, "friction_power": 13391.259556830126,
        "side_flow": 7.784066782292113e-06,
    },
    ("reynolds", "transient"): {
        "force": [-681.5321479047532, 47732.99849289863, -1.6822623299041624,
                  -0.22326302678672827],
        "jacobian": [
            [-3276641199.632615, 4038221527.0460076, -140864.50916808794, 306015.9870096809,
             -2436465.654372775, 4867232.774731334, -72.34355510919897, 230.84408936839083],
            [16670493579.252092, -70353736656.22363, 704424.5739093835, -2911275.8819697984,
             5526380.027178412, -55408397.996220455, 288.55557264513993, -1709.1525706458679],
            [-904762.9142955919, 3406670.9373189993, -79940.68015172648, 497407.9137572943,
             -337.99454666583085, 2399.512692484256, -23.63224641481107, 219.82439718602052],
            [-172248.220272903, 370383.7295621274, -28581.132144799718, 26477.70778174161,
             -89.70556990114557, 322.679288721145, -16.06068427805233, 22.67794019120651],
        ],
        "iterations": 4, "cavitated": 291, "friction_power": 1505.9471402257357,
        "side_flow": 7.256691732152808e-06,
    },
    ("half-sommerfeld", "steady"): {
        "force": [475894.6295651327, 1677906.7756710728, 84.2633619176845, -21.14930968020633],
        "jacobian": [
            [-159549428964.34082, -466412365411.9788, 6413158.677969452, 20782164.95890324,
             -57444751.78224716, -141715808.9172669, 1794.6630437487331, 5067.603341790573],
            [-323094053086.13995, -1833702434229.9238, 14446356.22232115, 96739793.1832245,
             -135885688.56329018, -666513204.8916283, 4883.041864108676, 28678.561634475114],
            [-17335855.200007524, -112993975.72691223, 5707118.50859518, 28088538.58744966,
             -5036.940070342953, -31895.80273757989, 1197.44193889195, 5785.66028445639],
            [7597082.010404569, 23776727.390288226, -2519602.464613537, -7050523.641077513,
             1864.1222279163442, 4906.344577522768, -483.9024884674816, -1218.1908662300357],
        ],
        "iterations": 1, "cavitated": 501, "friction_power": 13410.854967147341,
        "side_flow": 8.913279985212062e-06,
    },
}


def _call(cavitation: str, case: str, **kw):
    solver = reynolds.Solver(V6, OIL, grid=GRID, cavitation=cavitation)
    if case == "steady":
        return solver, None, solver.force_and_jacobian(S2, **kw)
    prev = solver.solve(S0)
    return solver, prev, solver.force_and_jacobian(S1, prev, DT, **kw)


@pytest.mark.parametrize("key", list(REFERENCE))
def test_force_jacobian_and_outputs_equal_the_values_before_the_speed_up(key):
    ref = REFERENCE[key]
    _, _, (f, jac, sol) = _call(*key)
    assert_allclose(f, ref["force"], rtol=1e-10)
    ref_jac = np.array(ref["jacobian"])
    # entries of one row span 1e2..1e10 (mixed units): tolerance relative to the row's scale
    atol = 1e-10 * np.abs(ref_jac).max(axis=1, keepdims=True)
    assert np.all(np.abs(jac - ref_jac) <= atol + 1e-10 * np.abs(ref_jac))
    assert sol.iterations == ref["iterations"]
    assert int(sol.cavitated_nodes.sum()) == ref["cavitated"]
    # lazy outputs, evaluated on first access
    assert_allclose(sol.friction_power, ref["friction_power"], rtol=1e-10)
    assert_allclose(sol.side_flow, ref["side_flow"], rtol=1e-8)  # difference of end flows
    assert sol.complementarity_violations == 0


def test_transient_and_steady_steps_use_the_no_pivot_lu():
    # transient: the fill columns carry h/dt > |hdot|, so every column is diagonally
    # dominant; the steady squeeze case passes the threshold test too (min ratio ~0.96)
    solver = reynolds.Solver(V6, OIL, grid=GRID, cavitation="jfo")
    prev = solver.solve(S0)
    kind_t = solver._solve(S1, prev, DT)[1][3].factorisation.kind
    kind_s = solver._solve(S2, None, None)[1][3].factorisation.kind
    assert (kind_t, kind_s) == ("lu", "lu")


def test_far_from_dominant_fill_columns_fall_back_to_gbtrf_and_solve_exactly():
    # squeeze_r = -0.9 cb: a cavitated column's diagonal (cb + sr) is a tenth of its link,
    # the threshold test fails and LAPACK gbtrf (partial pivoting) factorises
    solver, coef = far_from_dominant((5, 12), east_upwind=True)
    bm, shape = solver.bands, (5, 12)
    cav0 = np.zeros(bm.n, dtype=bool)
    cav0[14:19] = True  # row i = 2, j = 2..6
    res = cav_models.jfo(coef, bm, np.zeros(shape), cav0, fixed_set=True)
    assert res.factorisation.kind == "gen"
    setup = kernels.jfo_setup(coef.gb, coef.gz, coef.cb, coef.squeeze0, coef.squeeze_r,
                              np.zeros(shape), bm.fixed_grid, True)
    band = kernels.assemble_jfo(bm.position, bm.fixed_grid, coef.gb, coef.gz, setup[1],
                                res.cav_grid, setup[3], setup[4], True, bm.k, bm.n)
    dense = np.zeros((bm.n, bm.n))
    for r in range(bm.n):
        for c in range(max(r - bm.k, 0), min(r + bm.k, bm.n - 1) + 1):
            dense[r, c] = band[r, c - r + bm.k]
    u = np.linalg.solve(dense, kernels.grid_to_band(setup[0], bm.position, bm.n))
    p, r = kernels.jfo_fields(u, res.cav_grid, bm.fixed_grid, bm.position, setup[2],
                              setup[5], np.zeros(shape))
    # a well-conditioned 36 x 36 system: both solvers agree to ~1e-15 of the solution
    assert_allclose(res.p, p, rtol=0, atol=1e-12 * np.abs(p).max())
    assert_allclose(res.r, r, rtol=0, atol=1e-12 * np.abs(r).max())


def test_no_pivot_band_lu_solves_and_transposed_solves_to_round_off():
    rng = np.random.default_rng(3)
    n, k = 60, 5
    dense = np.zeros((n, n))
    for r in range(n):
        for c in range(max(r - k, 0), min(r + k, n - 1) + 1):
            dense[r, c] = -rng.random()
    dense[np.arange(n), np.arange(n)] = 2.0 * k + 1.0  # column dominant: no swap needed
    band = np.zeros((n, 2 * k + 1 + band_lu.PAD))
    for r in range(n):
        for c in range(max(r - k, 0), min(r + k, n - 1) + 1):
            band[r, c - r + k] = dense[r, c]
    assert band_lu.lu_factor(band, k) == -1
    b = rng.random(n)
    x = band_lu.lu_solve(band, k, b.copy())
    xt = band_lu.lu_solve_transpose(band, k, np.vstack([b, 2 * b]))
    # condition number ~10: round-off ~1e-15, 1e-12 is the margin
    assert_allclose(dense @ x, b, rtol=0, atol=1e-12)
    assert_allclose(dense.T @ xt.T, np.column_stack([b, 2 * b]), rtol=0, atol=1e-12)
    swap = band.copy()
    swap[1, k - 1] = 1e3  # entry below the first pivot larger than it: gbtrf would swap
    assert band_lu.lu_factor(swap, k) == 0


@pytest.mark.parametrize("cavitation", ["jfo", "reynolds"])
def test_fixed_set_at_the_converged_set_equals_the_normal_solve(cavitation):
    solver, prev, (f, jac, sol) = _call(cavitation, "transient")
    f2, jac2, sol2 = solver.force_and_jacobian(S1, prev, DT, guess=sol, fixed_set=True)
    # same set, same matrix: one solve gives the same numbers (to the last bits)
    assert_allclose(f2, f, rtol=1e-12)
    assert_allclose(jac2, jac, rtol=1e-12, atol=1e-12 * np.abs(jac).max())
    assert sol2.iterations == 1 and sol2.complementarity_violations == 0
    assert np.array_equal(sol2.cavitated_nodes, sol.cavitated_nodes)


def test_fixed_set_with_a_perturbed_set_reports_violations_and_its_exact_jacobian():
    solver, prev, (_, _, sol) = _call("jfo", "transient")
    cav = sol.cavitated_nodes.copy()
    p_nodes = sol.pressure[1:-1].ravel()
    cav[np.argsort(p_nodes)[-40:]] = True  # the 40 highest-pressure nodes: surely wrong
    bad = dataclasses.replace(sol, cavitated_nodes=cav)
    f, jac, held = solver.force_and_jacobian(S1, prev, DT, guess=bad, fixed_set=True)
    assert held.iterations == 1 and held.complementarity_violations > 0
    assert np.array_equal(held.cavitated_nodes, cav)
    assert np.all(np.isfinite(f)) and not np.allclose(f, sol.generalized_force, rtol=1e-3)
    # at a held set the discrete map is smooth: central differences of held-set solves
    # (steps 1e-7 of the scales) match the analytic Jacobian to O(step^2) + round-off
    x0 = np.concatenate([S1.position, S1.velocity])
    steps = 1e-7 * np.array([C, C, C / 0.02, C / 0.02] + [C * OMEGA] * 2 + [C * OMEGA / 0.02] * 2)
    fd = np.zeros((4, 8))
    for k in (1, 2, 5):
        d = np.zeros(8)
        d[k] = steps[k]
        s_p = S1.with_position((x0 + d)[:4]).with_velocity((x0 + d)[4:])
        s_m = S1.with_position((x0 - d)[:4]).with_velocity((x0 - d)[4:])
        fp = solver.solve(s_p, prev, DT, guess=bad, fixed_set=True).generalized_force
        fm = solver.solve(s_m, prev, DT, guess=bad, fixed_set=True).generalized_force
        fd[:, k] = (fp - fm) / (2 * steps[k])
        scale = np.abs(jac).max(axis=1)
        assert np.all(np.abs(jac[:, k] - fd[:, k]) <= 1e-5 * scale)


def test_fixed_set_needs_a_set_to_hold():
    solver = reynolds.Solver(V6, OIL, grid=(11, 60), cavitation="jfo")
    with pytest.raises(BearingError, match="fixed_set"):
        solver.solve(S1, fixed_set=True)


def test_state_far_outside_the_clearance_raises_solver_error_without_warnings():
    # a diverging Newton iterate metres away: the regularised film (h + sqrt(h^2+4h0^2))/2
    # rounds to 0 and the conductances vanish; before, jfo divided by the zero diagonal
    brg = JournalBearing(radius=0.03365, length=0.02, clearance=C,
                         contact=GreenwoodTripp(sigma=0.4e-6, modulus=1.1e11))
    solver = reynolds.Solver(brg, OIL, grid=(11, 60), cavitation="jfo")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(SolverError, match="regularised film underflows"):
            solver.force_and_jacobian(JournalState(ex=10.0, ey=0.0, omega_journal=OMEGA))
        f, _, _ = solver.force_and_jacobian(JournalState(ex=1.02 * C, ey=0.0,
                                                         omega_journal=OMEGA))
    assert np.all(np.isfinite(f))


def test_vanishing_conductance_in_the_jfo_set_up_is_counted_not_divided():
    gb = np.full((5, 12), 1e-15)
    gz = np.full((4, 12), 1e-15)
    gb[2, 3:5] = 0.0
    gz[1:3, 4] = 0.0  # node (2, 4): all four faces closed
    zeros = np.zeros((5, 12))
    out = kernels.jfo_setup(gb, gz, zeros + 1e-9, zeros, zeros, zeros,
                            np.zeros((5, 12), dtype=bool), True)
    assert out[-1] == 1 and np.all(np.isfinite(out[2]))


def test_solve_does_not_write_into_its_arguments_and_outputs_are_read_only():
    solver = reynolds.Solver(V6, OIL, grid=(11, 60), cavitation="jfo")
    prev = solver.solve(S0)
    fill, cav = prev.fill.copy(), prev.cavitated_nodes.copy()
    sol = solver.solve(S1, prev, DT)
    assert np.array_equal(prev.fill, fill) and np.array_equal(prev.cavitated_nodes, cav)
    with pytest.raises(ValueError):
        sol.pressure[0, 0] = 1.0
    assert sol.min_film == pytest.approx(float(sol.film.min()), rel=0)


def test_a_pickled_solution_keeps_its_outputs_without_the_solver():
    solver = reynolds.Solver(V6, OIL, grid=(11, 60), cavitation="jfo")
    sol = solver.solve(S1)
    back = pickle.loads(pickle.dumps(sol))
    for name in ("min_film", "max_pressure", "friction_power", "side_flow",
                 "cavitated_fraction", "inflow"):
        assert getattr(back, name) == getattr(sol, name)
    assert_allclose(back.circumferential_flow, sol.circumferential_flow, rtol=0, atol=0)
    assert_allclose(back.generalized_force, sol.generalized_force, rtol=0, atol=0)


def test_lu_factorisation_solves_by_node_and_transposed_to_round_off():
    solver = reynolds.Solver(V6, OIL, grid=(11, 60), cavitation="jfo")
    prev = solver.solve(S0)
    _, (_, _, coef, res, _, _, _) = solver._solve(S1, prev, DT)
    bm, fac = solver.bands, res.factorisation
    assert fac.kind == "lu" and res.cav.any()
    setup = kernels.jfo_setup(coef.gb, coef.gz, coef.cb, coef.squeeze0, coef.squeeze_r,
                              solver._p_fixed, bm.fixed_grid, coef.east_upwind)
    band = kernels.assemble_jfo(bm.position, bm.fixed_grid, coef.gb, coef.gz, setup[1],
                                res.cav_grid, setup[3], setup[4], coef.east_upwind, bm.k, bm.n)
    dense = np.zeros((bm.n, bm.n))  # by node
    for r in range(bm.n):
        for c in range(max(r - bm.k, 0), min(r + bm.k, bm.n - 1) + 1):
            dense[r, c] = band[r, c - r + bm.k]
    dense = dense[np.ix_(bm.pos, bm.pos)]
    rng = np.random.default_rng(5)
    b, g4 = rng.random(bm.n), rng.random((bm.n, 4))
    # the matrix mixes conductances (~1e-16) and unit Dirichlet rows: residuals relative
    # to |A| |x| (backward error), round-off ~1e-15
    x, lam = fac.solve(b), fac.solve(g4, transpose=True)
    scale = np.abs(dense) @ np.abs(x)
    assert np.all(np.abs(dense @ x - b) <= 1e-12 * scale)
    scale_t = np.abs(dense.T) @ np.abs(lam)
    assert np.all(np.abs(dense.T @ lam - g4) <= 1e-12 * scale_t)
