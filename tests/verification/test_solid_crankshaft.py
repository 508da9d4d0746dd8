"""Solid crankshaft (gmsh + scikit-fem P2 tetrahedra + MPC ties) checks.

References: Timoshenko cantilever deflection (closed form), the geometry's own mass
(crank_geometry.part_masses), and exact rigid-body invariance of the ties.
"""

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse.linalg as spla
from numpy.testing import assert_allclose

from crankdyn.errors import ConfigError
from crankdyn.fe.crank_geometry import part_masses
from crankdyn.reduction.loads import rigid_body_modes
from crankdyn.reduction.substructuring import split_at_bearings

pytestmark = pytest.mark.verification
pytest.importorskip("gmsh")
pytest.importorskip("skfem")

from crankdyn.fe import solid  # noqa: E402


@pytest.fixture(scope="module", params=["rbe2", "rbe3"])
def coarse(request, v6_geometry):
    # coarse mesh to keep the test fast: 5 edges around a circle, 40 mm elements
    return solid.build_solid(v6_geometry, mesh_size=0.04, elements_per_circle=5, tie=request.param)


def test_p2_cantilever_matches_timoshenko():
    from skfem import MeshTet

    L, b, h, E, nu, P = 1.0, 0.1, 0.1, 2.1e11, 0.3, 1000.0
    mesh = MeshTet.init_tensor(np.linspace(0, L, 21), np.linspace(0, b, 3), np.linspace(0, h, 3))
    K, M, coords = solid.assemble_p2(mesh.p.T, mesh.t.T, E, nu, 7850.0)
    fixed = np.flatnonzero(np.isclose(coords[:, 0], 0.0))
    tip = np.flatnonzero(np.isclose(coords[:, 0], L))
    free = np.setdiff1d(np.arange(K.shape[0]), (3 * fixed[:, None] + np.arange(3)).ravel())
    F = np.zeros(K.shape[0])
    F[3 * tip + 2] = P / tip.size
    u = np.zeros(K.shape[0])
    u[free] = spla.spsolve(K[free][:, free].tocsc(), F[free])
    G, inertia, A = E / (2 * (1 + nu)), b * h**3 / 12, b * h
    timoshenko = P * L**3 / (3 * E * inertia) + P * L / (5 / 6 * G * A)  # shear coefficient 5/6
    # measured −1.1 %: the fully clamped face also restrains Poisson contraction and shear
    # warping, which beam theory leaves free (the difference tends to −0.8 % on refinement)
    assert_allclose(u[3 * tip + 2].mean(), timoshenko, rtol=0.02)
    assert_allclose(M.sum() / 3, 7850.0 * L * b * h, rtol=1e-12)  # consistent mass: exact


def test_solid_mass_matches_geometry(v6_geometry, coarse):
    R = rigid_body_modes(coarse)
    MR = R.T @ (coarse.mass @ R)
    # part_masses: exact volumes. A cylinder faceted with n edges keeps sin(2π/n)/(2π/n) of
    # its cross-section (n = 5: 76 %) at the coarsest places; curvature sizing refines in
    # between. Measured −2.9 % here; the default mesh (12 edges) is within 1.1 %.
    assert_allclose(MR[0, 0], sum(part_masses(v6_geometry).values()), rtol=0.06)
    assert_allclose(MR[0, 0], MR[1, 1], rtol=1e-12)


def test_ties_are_exact_rigid_body_constraints(coarse):
    R = rigid_body_modes(coarse)
    # RBE2 (rigid) and RBE3 (penalty on the least-squares rigid motion) carry rigid motion
    # without strain: K R = 0 to round-off (relative to the largest stiffness entry)
    assert np.abs(coarse.stiffness @ R).max() < 1e-12 * np.abs(coarse.stiffness).max()


def test_mesh_displacement_recovers_tied_nodes(coarse):
    # a rigid rotation about z of the Structure's DOF gives every mesh node (tied or not)
    # the displacement e_z × x: the tie matrix reconstructs eliminated nodes exactly
    rz = rigid_body_modes(coarse)[:, 5]
    u = solid.mesh_displacement(coarse, rz)
    n_mesh = u.shape[0]
    x = coarse.coords[:n_mesh]
    assert_allclose(u, np.column_stack([-x[:, 1], x[:, 0], np.zeros(n_mesh)]), atol=1e-14)


def test_solid_point_sets_and_conforming_cuts(coarse):
    names = {f"bearing{i}.{s}" for i in range(1, 5) for s in ("left", "middle", "right")}
    assert names | {"pin1", "pin2", "pin3", "pulley", "flywheel"} <= set(coarse.node_sets)
    for name in names:
        assert coarse.dofs(coarse.node(name)).size == 6  # 6-DOF master node
        assert_allclose(coarse.coords[coarse.node(name), :2], 0.0, atol=1e-15)
    keep = np.concatenate([coarse.dofs(coarse.node(n)) for n in sorted(names)])
    retained, labels = split_at_bearings(coarse, keep)
    assert set(np.unique(labels[labels >= 0])) == {0, 1, 2, 3, 4}  # nose, 3 bays, tail
    # the mesh is cut at every bearing mid-plane: the only retained DOF are on the planes
    z_mid = [coarse.coords[coarse.node(f"bearing{i}.middle"), 2] for i in range(1, 5)]
    dof_node = np.full(coarse.n_dof, -1)
    for c in range(6):
        has = coarse.node_dofs[:, c] >= 0
        dof_node[coarse.node_dofs[has, c]] = np.flatnonzero(has)
    z = coarse.coords[dof_node[np.setdiff1d(retained, keep)], 2]
    assert np.all(np.min(np.abs(z[:, None] - np.array(z_mid)[None, :]), axis=1) < 1e-9)


def test_v6_default_mesh_reaches_25k_dof(v6_geometry):
    structure = solid.build_solid(v6_geometry)
    assert structure.n_dof >= 25_000  # issue 3: CRANKSYM's V6 had 26,886 DOF
    assert structure.meta["model"] == "solid"


def test_linear_tetrahedra_option_is_consistent(v6_geometry):
    p1 = solid.build_solid(v6_geometry, mesh_size=0.04, elements_per_circle=6, order=1)
    R = rigid_body_modes(p1)
    assert np.abs(p1.stiffness @ R).max() < 1e-12 * np.abs(p1.stiffness).max()
    assert p1.meta["order"] == 1


def test_solid_bad_input(v6_geometry):
    with pytest.raises(ConfigError, match=r"crankshaft\.tie: must be 'rbe2' or 'rbe3'"):
        solid.build_solid(v6_geometry, tie="glue")
    with pytest.raises(ConfigError, match=r"crankshaft\.elements_per_circle"):
        solid.build_solid(v6_geometry, elements_per_circle=2)
    with pytest.raises(ConfigError, match=r"crankshaft\.solid\.order: must be 1 or 2"):
        solid.build_solid(v6_geometry, order=3)


def solid_frequencies(structure, k=20):
    w2 = spla.eigsh(structure.stiffness, k=k, M=structure.mass, sigma=-1.0e4,
                    return_eigenvectors=False)
    return np.sqrt(np.abs(np.sort(w2))) / (2 * np.pi)


@pytest.mark.slow  # ~30 s: coarse solid, eigsh and a two-level reduction
def test_solid_ritz2_frequencies_below_2khz(v6_geometry):
    from crankdyn.reduction import reduce_structure

    structure = solid.build_solid(v6_geometry, mesh_size=0.04, elements_per_circle=5)
    f_full = solid_frequencies(structure)[6:]  # free-free: 6 rigid-body modes
    reduced = reduce_structure(structure, method="ritz2", n_vectors=(20, 40))
    w2 = sla.eigh(reduced.stiffness, reduced.mass, eigvals_only=True)
    f_red = np.sqrt(np.abs(w2))[6:] / (2 * np.pi)
    below = f_full < 2000.0
    # issue 3 acceptance: 1 % below 2 kHz; needs 40 level-2 vectors (20 give up to 16 % on
    # the default mesh)
    assert np.all(np.abs(f_red[: below.sum()] / f_full[below] - 1.0) <= 0.01)


@pytest.fixture(scope="module")
def split_geometry(v6_geometry):
    import dataclasses

    throws = tuple(dataclasses.replace(t, split_angle=30.0) for t in v6_geometry.throws)
    return dataclasses.replace(v6_geometry, throws=throws)


def test_split_pins_match_the_beam_points_and_mass(split_geometry):
    from crankdyn.fe.crankshaft import structure_from_geometry

    split = solid.build_solid(split_geometry, mesh_size=0.04, elements_per_circle=5)
    beam = structure_from_geometry(split_geometry)
    names = {f"pin{j}{h}" for j in (1, 2, 3) for h in "ab"}
    assert names <= set(split.node_sets) and not {"pin1", "pin2", "pin3"} & set(split.node_sets)
    for name in sorted(names):
        # the half-pins' centres, as in the beam model (exact: same formulas)
        assert_allclose(split.coords[split.node(name)], beam.coords[beam.node(name)],
                        atol=1e-15)
        assert split.dofs(split.node(name)).size == 6
    # half-pin a at angle - 15 deg, half-pin b at + 15 deg (throw 1: angle -30 deg):
    # centres 2 r sin(15 deg) apart in the xy plane
    a, b = (split.coords[split.node(n), :2] for n in ("pin1a", "pin1b"))
    r = split_geometry.throws[0].radius
    assert_allclose(np.linalg.norm(a - b), 2 * r * np.sin(np.radians(15.0)), rtol=1e-12)
    R = rigid_body_modes(split)
    # same tolerance and reason as test_solid_mass_matches_geometry (the split pin keeps
    # the pin's volume); the ties stay exact rigid-body constraints
    MR = R.T @ (split.mass @ R)
    assert_allclose(MR[0, 0], sum(part_masses(split_geometry).values()), rtol=0.06)
    assert np.abs(split.stiffness @ R).max() < 1e-12 * np.abs(split.stiffness).max()


def test_split_pins_that_do_not_overlap_raise(v6_geometry):
    import dataclasses

    # offset 2 r sin(split / 2) >= pin diameter: r = 42 mm, d = 57 mm -> split > 85.5 deg
    throws = (dataclasses.replace(v6_geometry.throws[0], split_angle=90.0), *v6_geometry.throws[1:])
    with pytest.raises(ConfigError, match=r"throws\[0\]\.split_angle: the half-pins do not "
                                          r"overlap"):
        solid.build_solid(dataclasses.replace(v6_geometry, throws=throws), mesh_size=0.04)
