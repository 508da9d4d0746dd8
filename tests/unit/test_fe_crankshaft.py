"""Crankshaft beam builder: node sets, masses, symmetry, immutability, bad input."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

import crankdyn as cd
from crankdyn.errors import ConfigError
from crankdyn.fe import beam
from crankdyn.fe.crank_geometry import (
    Counterweight,
    CrankGeometry,
    Disk,
    Journal,
    Probe,
    ThrowGeometry,
    pin_direction,
)
from crankdyn.fe.crankshaft import build_beam_model, build_crankshaft, structure_from_geometry
from crankdyn.fe.lumped import rigid_body_modes

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
STEEL = beam.Material(E=2.1e11, G=8.1e10, rho=7850.0)


def _throw(angle, split=0.0, cws=()):
    return ThrowGeometry(angle=angle, radius=0.045, pin_diameter=0.055, pin_length=0.04,
                         web_width=0.09, web_thickness=0.02, split_angle=split,
                         counterweights=cws)


def _geometry(angles=(0.0,), split=0.0, **kw):
    journals = tuple(Journal(0.1 * i, 0.065, 0.02, 0.0) for i in range(len(angles) + 1))
    throws = tuple(_throw(a, split, (Counterweight(1.1, 0.05, 180.0, "both"),)) for a in angles)
    base = dict(material=STEEL, journals=journals, throws=throws, nose_length=0.05,
                nose_diameter=0.04, flange_length=0.05, flange_diameter=0.04)
    base.update(kw)
    return CrankGeometry(**base)


def _rigid_mass(structure):
    modes = rigid_body_modes(structure.coords, structure.node_dofs, structure.n_dof)
    return modes.T @ structure.mass @ modes


def test_node_sets_of_the_v6_example(v6_model):
    structure = build_crankshaft(v6_model)
    for i, journal in enumerate(v6_model.crankshaft.journals, start=1):
        land = v6_model.bearing_length(i - 1)
        for name, z in (("left", -land / 2), ("middle", 0.0), ("right", land / 2)):
            point = structure.coords[structure.node(f"bearing{i}.{name}")]
            assert_allclose(point, [0.0, 0.0, journal.position + z], atol=1e-12)
    radius = v6_model.engine.crank_radius
    for j, throw in enumerate(v6_model.crankshaft.throws, start=1):
        point = structure.coords[structure.node(f"pin{j}")]
        assert_allclose(point[:2], radius * pin_direction(throw.angle), atol=1e-12)
    for name in ("pulley", "flywheel", "probe.pulley_hub"):
        structure.node(name)
    start, end = v6_model.crankshaft.z_range
    assert_allclose(structure.coords[structure.node("pulley"), 2], start, atol=1e-12)
    assert_allclose(structure.coords[structure.node("flywheel"), 2], end, atol=1e-12)
    assert_allclose(structure.coords[structure.node("probe.pulley_hub"), 2], -0.070, atol=1e-12)


def test_total_mass_is_the_sum_of_the_parts(v6_model):
    structure = build_crankshaft(v6_model)
    parts = structure.meta["parts"]
    # the massless stubs carry 1e-12 of the steel density: rtol 1e-9
    assert_allclose(_rigid_mass(structure)[0, 0], sum(parts.values()), rtol=1e-9)
    cs = v6_model.crankshaft
    manual = (cs.nose.pulley.mass + cs.flange.flywheel.mass
              + sum(c.mass for t in cs.throws for c in t.counterweights))
    assert manual < sum(parts.values()) < manual + 40.0  # steel parts of a V6 crank: < 40 kg


def test_first_mass_moment_includes_pins_webs_and_counterweights():
    geom = _geometry((0.0, 120.0, 240.0), pulley=Disk(2.0, 0.01), flywheel=Disk(8.0, 0.15))
    rigid = _rigid_mass(structure_from_geometry(geom))
    rho = STEEL.rho
    expected = np.zeros(2)
    for t in geom.throws:
        direction = pin_direction(t.angle)
        pin = rho * np.pi / 4 * t.pin_diameter**2 * t.pin_length
        web = rho * t.web_thickness * (t.web_width * t.radius + np.pi * t.web_width**2 / 4)
        expected += (pin * t.radius + 2 * web * t.radius / 2) * direction
        expected -= sum(c.mass * c.radius for c in t.counterweights) * direction
    # m * (x_cg, y_cg) from R^T M R: [uy, rz] = m x_cg, [ux, rz] = -m y_cg (exact, round-off)
    assert_allclose([rigid[1, 5], -rigid[0, 5]], expected, rtol=1e-9, atol=1e-12)


def _reflection(structure, axis):
    """Signed permutation S of the DOFs for the mirror image through the plane normal to
    ``axis`` (0: x -> -x about x = 0; 2: z -> 2 zc - z about the mid-plane)."""
    coords = structure.coords.copy()
    if axis == 2:
        zc = 0.5 * (coords[:, 2].min() + coords[:, 2].max())
        coords[:, 2] = 2 * zc - coords[:, 2]
    else:
        coords[:, 0] = -coords[:, 0]
    distance = np.linalg.norm(structure.coords[None, :, :] - coords[:, None, :], axis=2)
    image = np.argmin(distance, axis=1)
    assert np.all(distance[np.arange(len(image)), image] < 1e-10)
    # translations flip along the axis; rotations (axial vectors) flip except about it
    sign = np.empty(6)
    sign[:3] = np.where(np.arange(3) == axis, -1.0, 1.0)
    sign[3:] = np.where(np.arange(3) == axis, 1.0, -1.0)
    S = np.zeros((structure.n_dof, structure.n_dof))
    for node, target in enumerate(image):
        S[6 * target + np.arange(6), 6 * node + np.arange(6)] = sign
    return S


@pytest.mark.parametrize("axis", [0, 2], ids=["x-mirror", "z-mirror"])
def test_single_throw_crank_is_symmetric(axis):
    structure = structure_from_geometry(_geometry((0.0,)))
    S = _reflection(structure, axis)
    for matrix in (structure.stiffness.toarray(), structure.mass.toarray()):
        # round-off of the element rotations only
        assert_allclose(S @ matrix @ S.T, matrix, atol=1e-11 * np.abs(matrix).max())


def test_split_pin_node_sets_and_angles():
    geom = _geometry((0.0, 120.0), split=30.0)
    structure = structure_from_geometry(geom)
    for j, angle in enumerate((0.0, 120.0), start=1):
        for half, delta in (("a", -15.0), ("b", 15.0)):
            point = structure.coords[structure.node(f"pin{j}{half}")]
            assert_allclose(point[:2], 0.045 * pin_direction(angle + delta), atol=1e-12)
        assert f"pin{j}" not in structure.node_sets
    assert_allclose(_rigid_mass(structure)[0, 0], sum(structure.meta["parts"].values()),
                    rtol=1e-9)


def test_probe_between_webs_snaps_to_the_axis():
    geom = _geometry((0.0,), probes=(Probe("gap", 0.062), Probe("nose", -0.03)))
    model, _ = build_beam_model(geom)
    gap = model.coords[model.node_sets["probe.gap"][0]]
    assert_allclose(gap[:2], 0.0, atol=0)
    # nearest axis node: the rear web's mid-plane at z = 0.1 - 0.01 - 0.01 (webs at 0.02, 0.08)
    assert_allclose(gap[2], 0.08, atol=1e-12)
    assert_allclose(model.coords[model.node_sets["probe.nose"][0]], [0, 0, -0.03], atol=1e-12)


def test_tuned_absorber_adds_one_torsional_dof():
    model = cd.load(EXAMPLES / "l5_engine.toml")
    structure = build_crankshaft(model)
    ring = structure.node("absorber.ring")
    assert list(structure.node_dofs[ring]) == [-1] * 5 + [structure.n_dof - 1]
    absorber = model.crankshaft.nose.absorber
    assert_allclose(structure.mass[-1, -1], absorber.ring_inertia, rtol=1e-14)
    k = absorber.ring_inertia * (2 * np.pi * absorber.tuning_frequency) ** 2
    assert_allclose(structure.stiffness[-1, -1], k, rtol=1e-14)


def test_builders_do_not_modify_inputs(v6_model):
    before = v6_model.model_dump()
    geom = _geometry((0.0, 90.0))
    geom_before = dataclasses.asdict(geom)
    build_crankshaft(v6_model)
    structure_from_geometry(geom)
    assert v6_model.model_dump() == before
    assert dataclasses.asdict(geom) == geom_before
    model, _ = build_beam_model(geom)
    with pytest.raises(ValueError, match="read-only"):
        model.coords[0, 0] = 1.0
    shaft = beam.uniform_shaft(material=STEEL)
    coords = shaft.coords.copy()
    beam.assemble(shaft)
    assert_allclose(shaft.coords, coords, rtol=0, atol=0)


def test_bad_crankshaft_input(v6_model):
    # model_copy skips validation: an "imported" crank without its files is caught by the builder
    imported = v6_model.model_copy(update={"crankshaft": v6_model.crankshaft.model_copy(
        update={"model": "imported"})})
    with pytest.raises(ConfigError, match=r"crankshaft\.imported: required"):
        build_crankshaft(imported)
    with pytest.raises(ConfigError, match="web_thickness"):
        _geometry((0.0,), journals=(Journal(0.0, 0.06, 0.02), Journal(0.07, 0.06, 0.02)))
    with pytest.raises(ConfigError, match="throws"):
        _geometry((0.0, 90.0), journals=(Journal(0.0, 0.06, 0.02), Journal(0.1, 0.06, 0.02)))
    with pytest.raises(ConfigError, match=r"bearings\[0\].length"):
        _geometry((0.0,), bearing_lengths=(0.03, 0.02))


def test_crankshaft_carries_rayleigh_damping_of_the_model(v6_model):
    structure = build_crankshaft(v6_model)
    a, b = beam.rayleigh_coefficients(v6_model.damping.frequencies, v6_model.damping.ratios)
    expected = a * structure.stiffness + b * structure.mass
    assert_allclose((structure.damping - expected).toarray(), 0.0,
                    atol=1e-14 * abs(expected).max())
    assert a > 0 and b > 0  # two equal ratios at two frequencies need both terms


def test_web_stiffness_factor_stiffens_only_the_webs():
    soft = structure_from_geometry(_geometry((0.0, 180.0)))
    stiff = structure_from_geometry(_geometry((0.0, 180.0), web_stiffness_factor=2.0))
    assert_allclose((stiff.mass - soft.mass).toarray(), 0.0, atol=0)  # mass unchanged
    kinds = np.array(soft.meta["element_kinds"])
    model = soft.meta["beam_model"]
    webs = np.flatnonzero(np.char.startswith(kinds.astype(str), "web"))
    # the calibrated web = the web beams and the overlap beams through the webs (the overlap
    # beams join the journal's and the pin's face nodes)
    overlaps = [b.nodes for b in soft.meta["offset_beams"] if b.kind.startswith("overlap")]
    assert len(overlaps) == 4  # two webs per throw, journal and pin overlap (r_j + r_p > r)
    web_nodes = [model.elements[e] for e in webs] + [np.array(n) for n in overlaps]
    web_dofs = np.unique(np.concatenate([6 * n[:, None] + np.arange(6)
                                         for n in web_nodes]).ravel())
    change = (stiff.stiffness - soft.stiffness).toarray()
    others = np.setdiff1d(np.arange(soft.n_dof), web_dofs)
    assert_allclose(change[np.ix_(others, others)], 0.0, atol=0)
    assert np.abs(change).max() > 0.1 * np.abs(soft.stiffness).max()


def test_moved_names_stay_importable_from_the_old_modules():
    # fe/crank_webs.py, fe/solid_mesh.py and fe/solid_ties.py hold code moved out of
    # fe/crankshaft.py and fe/solid.py: the old modules re-export the public names
    from crankdyn.fe import crank_webs, crankshaft

    for name in ("OffsetBeam", "offset_beam_stiffness", "STUB_FLEXIBLE"):
        assert getattr(crankshaft, name) is getattr(crank_webs, name)
    assert set(crankshaft.__all__) <= set(dir(crankshaft))
    pytest.importorskip("gmsh")
    from crankdyn.fe import solid, solid_mesh, solid_ties

    assert solid.mesh_geometry is solid_mesh.mesh_geometry
    assert solid.PENALTY == solid_ties.PENALTY
    assert set(solid.__all__) <= set(dir(solid))
