"""Nastran OP4 import: each file and the node table read once; errors name the right key."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
import scipy.sparse as sp
from numpy.testing import assert_array_equal

from crankdyn.errors import ConfigError
from crankdyn.fe import imported

pytest.importorskip("pyNastran")
from pyNastran.op2.result_objects.matrix import Matrix
from pyNastran.op4 import op4 as op4_module

MASS = np.diag([2.0, 3.0, 4.0])
STIFFNESS = np.array([[2.0, -1.0, 0.0], [-1.0, 2.0, -1.0], [0.0, -1.0, 2.0]])
UNSYMMETRIC = np.triu(np.ones((3, 3)))


def write_op4(path, **matrices):
    mats = {name: Matrix(name, 6, sp.coo_matrix(A)) for name, A in matrices.items()}
    op4_module.OP4().write_op4(str(path), mats, is_binary=False, precision="double")
    return path


@pytest.fixture
def files(tmp_path):
    nodes = tmp_path / "nodes.csv"
    nodes.write_text("name,x,y,z,ux,uy,uz,rx,ry,rz\nbearing1.middle,0,0,0,0,1,2,,,\n")
    return SimpleNamespace(
        nodes=nodes,
        both=write_op4(tmp_path / "both.op4", MAA=MASS, KAA=STIFFNESS),
        mass=write_op4(tmp_path / "m.op4", MAA=MASS),
        stiffness=write_op4(tmp_path / "k.op4", KAA=STIFFNESS),
        bad=write_op4(tmp_path / "bad.op4", MAA=MASS, KAA=UNSYMMETRIC),
        bad_k=write_op4(tmp_path / "bad_k.op4", KAA=UNSYMMETRIC),
    )


@pytest.fixture
def reads(monkeypatch):
    """Count the OP4 and node-table reads."""
    calls = {"op4": [], "nodes": 0}
    read_op4, read_nodes = op4_module.read_op4, imported.read_nodes

    def counting_op4(path, *args, **kwargs):
        calls["op4"].append((path, tuple(kwargs.get("matrix_names") or ())))
        return read_op4(path, *args, **kwargs)

    def counting_nodes(*args, **kwargs):
        calls["nodes"] += 1
        return read_nodes(*args, **kwargs)

    monkeypatch.setattr(op4_module, "read_op4", counting_op4)
    monkeypatch.setattr(imported, "read_nodes", counting_nodes)
    return calls


def model(mass_file, stiffness_file, nodes):
    spec = SimpleNamespace(format="op4", mass_file=mass_file, stiffness_file=stiffness_file,
                           dof_map_file=nodes)
    return SimpleNamespace(crankshaft=SimpleNamespace(imported=spec))


def test_one_file_is_read_once(files, reads):
    structure = imported.build_imported_crankshaft(model(files.both, files.both, files.nodes))
    assert reads["op4"] == [(str(files.both), ("MAA", "KAA"))]
    assert reads["nodes"] == 1
    assert_array_equal(structure.mass.toarray(), MASS)  # OP4 double precision: exact
    assert_array_equal(structure.stiffness.toarray(), STIFFNESS)


def test_two_files_are_read_once_each(files, reads):
    structure = imported.build_imported_crankshaft(
        model(files.mass, files.stiffness, files.nodes))
    assert reads["op4"] == [(str(files.mass), ("MAA",)), (str(files.stiffness), ("KAA",))]
    assert reads["nodes"] == 1
    assert_array_equal(structure.mass.toarray(), MASS)
    assert_array_equal(structure.stiffness.toarray(), STIFFNESS)
    assert structure.meta["format"] == "op4"


def test_unsymmetric_stiffness_names_the_stiffness(files):
    with pytest.raises(ConfigError, match=r"^crankshaft\.imported\.stiffness_file: matrix is "
                       r"not symmetric \(max \|A-Aᵀ\| 1\.000e\+00\); the stiffness must be"):
        imported.build_imported_crankshaft(model(files.mass, files.bad_k, files.nodes))
    with pytest.raises(ConfigError, match=r"^crankshaft\.imported\.stiffness_file: matrix is "
                       r"not symmetric"):
        imported.build_imported_crankshaft(model(files.bad, files.bad, files.nodes))
    with pytest.raises(ConfigError, match=r"^crankshaft\.stiffness: matrix is not symmetric"):
        imported.load_op4(files.bad, files.nodes)
    with pytest.raises(ConfigError, match=r"^crankshaft\.imported\.mass_file: matrix is not "
                       r"symmetric .*the mass must be"):
        spec = model(files.bad_k, files.stiffness, files.nodes)
        spec.crankshaft.imported.mass_name = "KAA"  # the unsymmetric matrix read as the mass
        imported.build_imported_crankshaft(spec)


def test_missing_matrix_names_the_file_key(files):
    with pytest.raises(ConfigError, match=r"^crankshaft\.imported\.stiffness_file: .*k\.op4 "
                       r"lacks matrix \['KAX'\]; has \['KAA'\]"):
        spec = model(files.mass, files.stiffness, files.nodes)
        spec.crankshaft.imported.stiffness_name = "KAX"
        imported.build_imported_crankshaft(spec)
    with pytest.raises(ConfigError, match=r"^crankshaft\.op4: .* lacks matrix \['KAX'\]"):
        imported.load_op4(files.both, files.nodes, stiffness="KAX")
