"""Imported FE models: export a Structure, import it again, same reduced frequencies.

The reference is the original model itself: Matrix Market files written with 17 significant
digits and ASCII OP4 in double precision carry every float exactly, so the round trip must
agree to round-off (1e-10 relative in the reduced frequencies allows for the different
floating-point summation order of a re-sorted sparse matrix).
"""

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse as sp
from numpy.testing import assert_allclose

import crankdyn as cd
from crankdyn.errors import ConfigError
from crankdyn.fe import imported
from crankdyn.fe.crankshaft import build_crankshaft
from crankdyn.reduction import reduce_structure
from crankdyn.reduction.loads import default_load_vectors

pytestmark = pytest.mark.verification


def frequencies(structure, method, n=20, load_vectors=None):
    red = reduce_structure(structure, method=method, n_vectors=n, load_vectors=load_vectors)
    w2 = sla.eigh(red.stiffness, red.mass, eigvals_only=True)
    return np.sqrt(np.abs(w2[6:26])) / (2 * np.pi)  # flexible modes (free-free shaft)


@pytest.fixture(scope="module")
def beam():
    return build_crankshaft(cd.load("examples/v6_engine.toml"))


@pytest.mark.parametrize("op4", [False, True])
def test_beam_round_trip_same_ritz2_frequencies(beam, tmp_path, op4):
    pytest.importorskip("pyNastran")
    paths = imported.export_structure(beam, tmp_path, op4=op4)
    if op4:
        back = imported.load_op4(paths["op4"], paths["nodes"])
    else:
        back = imported.load_matrix_market(paths["mass"], paths["stiffness"], paths["nodes"])
    assert back.n_dof == beam.n_dof and set(back.node_sets) == set(beam.node_sets)
    assert abs(back.stiffness - beam.stiffness).max() == 0.0
    # The export carries matrices and nodes, not the beam model's offset point masses, so the
    # re-imported model's default centrifugal Ritz direction is the plain M r, not the exact
    # load of the offset masses (0.55 % apart in frequency): both reductions get the beam's.
    loads = default_load_vectors(beam)
    assert_allclose(frequencies(back, "ritz2", load_vectors=loads),
                    frequencies(beam, "ritz2", load_vectors=loads), rtol=1e-10)


@pytest.mark.slow  # ~10 s: mesh + two Guyan reductions of a 9.6k-DOF solid
def test_solid_round_trip_same_reduced_frequencies(tmp_path):
    pytest.importorskip("gmsh")
    from crankdyn.fe.crank_geometry import geometry_from_model
    from crankdyn.fe.solid import build_solid

    geom = geometry_from_model(cd.load("examples/v6_engine.toml"))
    solid = build_solid(geom, mesh_size=0.04, elements_per_circle=5)
    paths = imported.export_structure(solid, tmp_path)
    back = imported.load_imported({"mass": paths["mass"], "stiffness": paths["stiffness"],
                                   "nodes": paths["nodes"]})
    assert back.n_dof == solid.n_dof
    # Guyan onto the bearing and pin points keeps the test fast; it checks the matrices and
    # the point bookkeeping as well as any reduction would
    assert_allclose(frequencies(back, "guyan"), frequencies(solid, "guyan"), rtol=1e-10)


def write_nodes(path, rows):
    path.write_text("name,x,y,z,ux,uy,uz,rx,ry,rz\n" + "\n".join(rows) + "\n")
    return path


def test_import_bad_input(tmp_path):
    A = sp.identity(3, format="coo")
    import scipy.io

    scipy.io.mmwrite(str(tmp_path / "m.mtx"), A)
    good = ["bearing1.middle,0,0,0,0,1,2,,,"]
    with pytest.raises(ConfigError, match="needs the columns"):
        (tmp_path / "bad.csv").write_text("name,x,y\n,0,0\n")
        imported.load_matrix_market(tmp_path / "m.mtx", tmp_path / "m.mtx", tmp_path / "bad.csv")
    with pytest.raises(ConfigError, match=r"DOF index 5 out of range 0\.\.2"):
        imported.load_matrix_market(tmp_path / "m.mtx", tmp_path / "m.mtx",
                                    write_nodes(tmp_path / "n.csv", ["a,0,0,0,0,1,5,,,"]))
    with pytest.raises(ConfigError, match="1 of 3 DOF belong to no node"):
        imported.load_matrix_market(tmp_path / "m.mtx", tmp_path / "m.mtx",
                                    write_nodes(tmp_path / "n.csv", ["a,0,0,0,0,1,,,,"]))
    with pytest.raises(ConfigError, match="given to two nodes"):
        imported.load_matrix_market(tmp_path / "m.mtx", tmp_path / "m.mtx", write_nodes(
            tmp_path / "n.csv", ["a,0,0,0,0,1,2,,,", "b,0,0,1,2,,,,,"]))
    scipy.io.mmwrite(str(tmp_path / "k.mtx"), sp.coo_matrix(np.triu(np.ones((3, 3)))))
    with pytest.raises(ConfigError, match="stiffness: matrix is not symmetric"):
        imported.load_matrix_market(tmp_path / "m.mtx", tmp_path / "k.mtx",
                                    write_nodes(tmp_path / "n.csv", good))
    with pytest.raises(ConfigError, match="cannot read Matrix Market file"):
        imported.load_matrix_market(tmp_path / "none.mtx", tmp_path / "m.mtx",
                                    write_nodes(tmp_path / "n.csv", good))
    with pytest.raises(ConfigError, match="give 'mass' and 'stiffness'"):
        imported.load_imported({"nodes": tmp_path / "n.csv"})


@pytest.mark.parametrize("fmt", ["matrix-market", "op4", "dmig"])
def test_build_imported_crankshaft_from_model_spec(beam, tmp_path, fmt):
    from types import SimpleNamespace

    pytest.importorskip("pyNastran")
    paths = imported.export_structure(beam, tmp_path, op4=(fmt == "op4"), dmig=(fmt == "dmig"))
    one = paths.get("op4", paths.get("dmig"))
    files = (one, one) if one is not None else (paths["mass"], paths["stiffness"])
    spec = SimpleNamespace(format=fmt, mass_file=files[0], stiffness_file=files[1],
                           dof_map_file=paths["nodes"])
    model = SimpleNamespace(crankshaft=SimpleNamespace(imported=spec))
    back = imported.build_imported_crankshaft(model)
    # DMIG: 10-11 significant digits, so the terms agree to the format's round-off 5e-10
    # (nastran_dmig module docstring); Matrix Market and OP4 carry every bit
    tol = 5e-10 if fmt == "dmig" else 0.0
    assert back.meta["format"] == fmt
    for a, b in ((back.mass, beam.mass), (back.stiffness, beam.stiffness)):
        assert abs(a - b).max() <= tol * abs(b).max()
    with pytest.raises(ConfigError, match="must be 'matrix-market', 'op4' or 'dmig'"):
        imported.build_imported_crankshaft(SimpleNamespace(crankshaft=SimpleNamespace(
            imported=SimpleNamespace(**{**vars(spec), "format": "nastran"}))))
