"""Forced response: closed forms, energy balance, solver paths, orders, Campbell, waterfall."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from crankdyn.torsion import TorsionalModel
from crankdyn.torsion import absorbers as ab
from crankdyn.torsion import response as rsp
from crankdyn.torsion.condense import lumped_chain, throw_inertia
from crankdyn.torsion.orders import OrderExcitation, campbell, even_firing_delays, order_response
from crankdyn.torsion.study import engine_waterfalls


def branched(modal=None):
    """Seed 002 Variant 2 topology with extra dampers (non-proportional)."""
    return TorsionalModel(
        inertias=[1, 3, 1, 6, 2, 6],
        springs=[(0, 1, 1e6), (1, 4, 3e6), (2, 3, 1e6), (3, 4, 3e6), (4, 5, 2e6), (5, None, 1e6)],
        dampers=[(0, 1, 50.0), (5, None, 300.0), (2, 3, 20.0)], modal_damping=modal)


@pytest.mark.verification
def test_two_disk_forced_closed_form():
    # Torque T on disk 1 of J1-k-J2 (free-free), undamped: Θ1 = T (k - ω² J2) / D,
    # Θ2 = T k / D, D = ω² (ω² J1 J2 - k (J1 + J2)) (Cramer on the 2x2 system). rtol 1e-12.
    J1, J2, k, T = 2.0, 0.5, 1e5, 3.0
    m = TorsionalModel(inertias=[J1, J2], springs=[(0, 1, k)])
    w = np.array([10.0, 150.0, 600.0, 2000.0])
    X = m.harmonic_response(w, [T, 0.0])
    D = w**2 * (w**2 * J1 * J2 - k * (J1 + J2))
    assert_allclose(X[:, 0], T * (k - w**2 * J2) / D, rtol=1e-12)
    assert_allclose(X[:, 1], T * k / D, rtol=1e-12)
    # section torque k (Θ1 - Θ2) and shear stress T r / J_p of a 20 mm shaft
    m2 = TorsionalModel(inertias=[J1, J2], springs=[(0, 1, k)], section_diameters=[(0.02, 0.0)])
    X = m2.harmonic_response(w, [T, 0.0])
    tq = m2.section_torques(X)[:, 0]
    assert_allclose(tq, k * (X[:, 0] - X[:, 1]), rtol=1e-12)
    assert_allclose(m2.shear_stress(X)[:, 0], tq * 0.01 / (math.pi * 0.02**4 / 32), rtol=1e-12)


@pytest.mark.verification
@pytest.mark.parametrize("modal", [None, 0.03])
def test_energy_balance(modal):
    # Steady state: mean input power ½ Re(T · conj(iωΘ)) equals mean dissipation
    # ½ ω² Θᴴ C Θ (C incl. modal damping). Round-off only: rtol 1e-9.
    m = branched(modal)
    w = np.linspace(20.0, 2500.0, 300)
    T = np.array([0, 0, 0, 0, 0, 10.0 + 2.0j])
    X = m.harmonic_response(w, T)
    _, C, _ = m.reduced_matrices()
    p_in = 0.5 * np.real(np.conj(1j * w[:, None] * X) @ T)
    p_diss = 0.5 * w**2 * np.real(np.einsum("fi,ij,fj->f", X.conj(), C, X))
    assert_allclose(p_in, p_diss, rtol=1e-9)
    assert np.all(p_in > 0)


@pytest.mark.verification
def test_solver_paths_agree():
    # Modal superposition, batched dense and banded (RCM) solves of the same 60-inertia
    # chain with modal damping: the same equations, agreement to round-off (rtol 1e-9).
    n = 60
    m = lumped_chain([0.01 + 0.001 * i for i in range(n)], [5e4 + 100 * i for i in range(n - 1)],
                     modal_damping=0.02)
    w = np.linspace(5.0, 8000.0, 250)
    T = np.zeros(n)
    T[0] = 1.0
    modal = m.harmonic_response(w, T)
    M, C, K = m.reduced_matrices()
    F = np.broadcast_to(T.astype(complex), (w.size, n))
    assert_allclose(rsp._banded(M, C, K, w, F), modal, rtol=1e-9, atol=1e-12 * abs(modal).max())
    assert_allclose(rsp._dense_batched(M, C, K, w, F), modal, rtol=1e-9,
                    atol=1e-12 * abs(modal).max())


@pytest.mark.verification
def test_order_phasing_cancels_balanced_orders():
    # A rigid four-cylinder, 180° firing (1-3-4-2): orders 0.5, 1, 1.5 of equal cylinder
    # torques cancel in the sum (Σ e^{-iqα_c} = 0), order 2 adds up (major order, Den Hartog
    # 1956 §5.8). On a stiff shaft the free-body response to order 2 is 4 T / (-ω² ΣJ)
    # (rtol 1e-6: shaft flexibility ~ ω²J/k); for the balanced orders the angular momentum
    # Σ J Θ = -Σ T / ω² vanishes (only elastic twist ~ T/k remains), < 1e-12 of order 2's.
    J = [0.02] * 4
    m = lumped_chain(J, [1e9] * 3)
    exc = OrderExcitation(orders=[0.5, 1.0, 1.5, 2.0], amplitudes=[10.0] * 4, nodes=(0, 1, 2, 3),
                          angles=even_firing_delays([1, 3, 4, 2]))
    speeds = np.array([100.0, 200.0])
    X = order_response(m, exc, speeds)
    w2 = 2.0 * speeds
    assert_allclose(X[:, 3, 0], 4 * 10.0 / (-(w2**2) * 0.08), rtol=1e-6)  # shaft flexibility
    T = exc.torque_vectors(4)
    assert np.all(np.abs(T[:3].sum(axis=1)) < 1e-12 * 40.0)
    assert_allclose(abs(T[3].sum()), 40.0, rtol=1e-12)
    momentum = np.abs(X @ np.asarray(J))
    assert np.all(momentum[:, :3] < 1e-12 * momentum[:, 3:].max())


@pytest.mark.verification
def test_campbell_tracks_crossing_modes():
    # Two uncoupled parts: a disk on a ground spring (ω = 100 rad/s at every speed) and a
    # stiffly grounded rotor carrying a CPVA tuned to order 2, whose mode rises with speed
    # (≈ 2 Ω). The two modes cross exactly at Ω ≈ 50 rad/s. MAC tracking must keep each
    # column one mode (MAC > 0.99 between steps): the disk column stays 100 rad/s (rtol
    # 1e-9) and the pendulum column rises through it, where sorting would swap them.
    # At every speed the tracked set equals the sorted set (rtol 1e-12).
    base = TorsionalModel(inertias=[1.0, 10.0], springs=[(0, None, 1e4), (1, None, 1e8)])
    m = ab.add_cpva(base, 1, 1e-3, 2.0)
    speeds = np.linspace(10.0, 100.0, 91) + 0.123  # no speed at the exact crossing
    c = campbell(m, speeds)
    assert np.all(c.min_mac > 0.99)
    for s, speed in enumerate(speeds):
        assert_allclose(np.sort(c.frequencies[s]), m.natural_frequencies(speed), rtol=1e-12)
    disk = int(np.argmin(np.abs(c.frequencies[0] - 100.0)))
    pend = int(np.argmin(np.abs(c.frequencies[0] - 2.0 * speeds[0])))
    assert_allclose(c.frequencies[:, disk], 100.0, rtol=1e-9)
    assert np.all(np.diff(c.frequencies[:, pend]) > 0)
    assert c.frequencies[0, pend] < 100.0 < c.frequencies[-1, pend]
    # the pendulum on a nearly rigid rotor: ω = n Ω (J_a/J_rotor ~ 1e-4): rtol 1e-3
    assert_allclose(c.frequencies[:, pend], 2.0 * speeds, rtol=1e-3)
    cross = [x for x in c.crossings([2.0]) if x[1] == disk]
    assert len(cross) == 1 and abs(cross[0][2] - 50.0) < 0.1


@pytest.mark.verification
def test_engine_waterfalls_absorber_vs_locked():
    # Own L5-like chain (hub, 5 throws, flywheel on a soft driveline spring). Locked, the
    # first flexible mode (~366 Hz) crosses orders 3.5-6 inside 1000-6500 rpm; the rubber
    # absorber tuned near it must cut those resonance peaks to below a third (CRANKSYM
    # §7.1, Figs. 5-8: locked, "the peaks of the resonances are more pronounced"), while
    # orders 0.5-1, dominated by the 17 Hz driveline mode it cannot reach, stay within 2 %.
    j_throw = throw_inertia(0.004, 0.5, 0.6, 0.051, rod_ratio=0.33)
    inertias = [0.003] + [j_throw] * 5 + [0.13]
    k = [3.0e5] + [6.0e5] * 4 + [8.0e5]
    orders = np.arange(0.5, 6.01, 0.5)
    amps = 40.0 / orders  # N m per cylinder, falling with order (illustrative)
    speeds = np.linspace(1000, 6500, 56) * 2 * math.pi / 60
    ring = 0.0105
    locked_first = lumped_chain([inertias[0] + ring, *inertias[1:]], k,
                                ground_stiffness=2e3).natural_frequencies()[1]
    study = engine_waterfalls(inertias, k, hub=0, ring_inertia=ring,
                              tuning_frequency=0.9 * locked_first, loss_factor=0.25,
                              cylinder_nodes=(1, 2, 3, 4, 5), firing_order=(1, 2, 4, 5, 3),
                              orders=orders, amplitudes=amps, speeds=speeds, softening=0.3,
                              modal_damping=0.01, ground_stiffness=2e3)
    assert study.with_absorber.shape == study.ring_locked.shape == (56, orders.size)
    high, low = orders >= 3.5, orders <= 1.0
    assert study.with_absorber[:, high].max() < 0.33 * study.ring_locked[:, high].max()
    assert_allclose(study.with_absorber[:, low].max(0), study.ring_locked[:, low].max(0),
                    rtol=0.02)
    assert study.locked_model.n_inertias == len(inertias)
    assert_allclose(study.locked_model.inertias[0], inertias[0] + ring, rtol=1e-15)


@pytest.mark.verification
def test_per_speed_excitation_equals_scaled_response():
    # Linear model: harmonics that scale with speed (factor s_i) give s_i times the
    # constant-harmonic response at each speed (superposition; rtol 1e-12).
    m = lumped_chain([0.01, 0.02, 0.03], [1e5, 2e5], modal_damping=0.02)
    speeds = np.array([100.0, 200.0, 300.0])
    base = OrderExcitation(orders=[1.0, 2.0], amplitudes=[5.0, 3.0], nodes=(0, 1),
                           angles=[0.0, math.pi])
    scaled = [OrderExcitation(orders=[1.0, 2.0], amplitudes=[5.0 * f, 3.0 * f], nodes=(0, 1),
                              angles=[0.0, math.pi]) for f in (1.0, 2.0, 0.5)]
    X0 = order_response(m, base, speeds)
    X1 = order_response(m, scaled, speeds)
    assert_allclose(X1, X0 * np.array([1.0, 2.0, 0.5])[:, None, None], rtol=1e-12)


@pytest.mark.verification
def test_condenser_closed_forms():
    # Mean inertia of a throw: J_c + m_rot r² + m_rec r² (1/2 + λ²/8) (Ker Wilson vol. 1,
    # ch. 3); shaft G π D⁴ / (32 L); series 1/Σ(1/k). Exact arithmetic: rtol 1e-14.
    from crankdyn.torsion.condense import section_stiffness, series_stiffness

    r, lam = 0.051, 0.33
    assert_allclose(throw_inertia(0.004, 0.5, 0.6, r, rod_ratio=lam),
                    0.004 + 0.5 * r**2 + 0.6 * r**2 * (0.5 + lam**2 / 8), rtol=1e-14)
    assert_allclose(section_stiffness(0.1, 0.05, 0.02, 8e10),
                    8e10 * math.pi * (0.05**4 - 0.02**4) / 32 / 0.1, rtol=1e-14)
    assert_allclose(series_stiffness([1e5, 4e5]), 8e4, rtol=1e-14)
    m = lumped_chain([1.0, 2.0, 3.0], [1e5, 2e5], ground_stiffness=5e4)
    assert_allclose(m.stiffness_matrix(), [[1e5, -1e5, 0], [-1e5, 3e5, -2e5],
                                           [0, -2e5, 2.5e5]], rtol=1e-14)
