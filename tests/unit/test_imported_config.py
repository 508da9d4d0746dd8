"""``crankshaft.model = "imported"`` in the model file: validation and the DMIG path end to end.

The reference is the beam crankshaft exported to DMIG: the imported model's free-free
frequencies agree with the beam's to the text format's round-off (5e-10 per term, amplified
by at most ~5e4 on the V6 shaft: 1e-5, see tests/verification/test_imported_dmig.py).
"""

from pathlib import Path

import numpy as np
import pytest
import scipy.linalg as sla
from numpy.testing import assert_allclose

import crankdyn as cd
from crankdyn.errors import ConfigError
from crankdyn.fe import imported
from crankdyn.fe.crankshaft import build_crankshaft

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "v6_engine.toml"


def write_model(folder: Path, imported_table: str) -> Path:
    text = EXAMPLE.read_text().replace('[crankshaft]\nmodel = "beam"',
                                       '[crankshaft]\nmodel = "imported"', 1)
    assert 'model = "imported"' in text
    path = folder / "model.toml"
    path.write_text(text + "\n[crankshaft.imported]\n" + imported_table)
    return path


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    pytest.importorskip("pyNastran")
    beam = build_crankshaft(cd.load(EXAMPLE))
    folder = tmp_path_factory.mktemp("dmig")
    imported.export_structure(beam, folder, dmig=True)
    return beam, folder


def test_dmig_model_file_builds_the_exported_crankshaft(exported):
    beam, folder = exported
    # relative names are relative to the model file
    model = cd.load(write_model(folder, 'format = "dmig"\nmass_file = "matrices.pch"\n'
                                'stiffness_file = "matrices.pch"\ndof_map_file = "nodes.csv"\n'
                                'mass_name = "MAAX"\n'))
    back = build_crankshaft(model)
    assert back.meta["format"] == "dmig" and back.n_dof == beam.n_dof
    w0 = sla.eigh(beam.stiffness.toarray(), beam.mass.toarray(), eigvals_only=True,
                  subset_by_index=(6, 15))
    w1 = sla.eigh(back.stiffness.toarray(), back.mass.toarray(), eigvals_only=True,
                  subset_by_index=(6, 15))
    assert_allclose(np.sqrt(w1), np.sqrt(w0), rtol=1e-5)  # module docstring
    assert back.damping is not None  # Rayleigh damping of [damping] applies as for the beam


@pytest.mark.parametrize(("table", "match"), [
    ('format = "nastran"\nmass_file = "matrices.pch"\nstiffness_file = "matrices.pch"\n'
     'dof_map_file = "nodes.csv"\n', r"crankshaft\.imported\.format"),
    ('format = "dmig"\nmass_file = "none.pch"\nstiffness_file = "matrices.pch"\n'
     'dof_map_file = "nodes.csv"\n', r"crankshaft\.imported\.mass_file: file not found: .*none"),
    ('format = "dmig"\nmass_file = "matrices.pch"\nstiffness_file = "matrices.pch"\n',
     r"crankshaft\.imported\.dof_map_file"),
    ('format = "dmig"\nmass_file = "matrices.pch"\nstiffness_file = "matrices.pch"\n'
     'dof_map_file = "nodes.csv"\nstiffness_name = "K-AA"\n',
     r"crankshaft\.imported\.stiffness_name"),
    ('format = "matrix-market"\nmass_file = "matrices.pch"\nstiffness_file = "matrices.pch"\n'
     'dof_map_file = "nodes.csv"\nmass_name = "MAAX"\n',
     r"crankshaft\.imported\.mass_name: matrix names are for format 'op4' or 'dmig'"),
])
def test_bad_imported_tables(exported, table, match):
    _, folder = exported
    with pytest.raises(ConfigError, match=match):
        cd.load(write_model(folder, table))


def test_dmig_matrix_name_not_in_file(exported):
    _, folder = exported
    model = cd.load(write_model(folder, 'format = "dmig"\nmass_file = "matrices.pch"\n'
                                'stiffness_file = "matrices.pch"\ndof_map_file = "nodes.csv"\n'
                                'stiffness_name = "KGG"\n'))
    with pytest.raises(ConfigError, match=r"has no DMIG matrix 'KGG'; it has \['KAAX', 'MAAX'\]"):
        build_crankshaft(model)
