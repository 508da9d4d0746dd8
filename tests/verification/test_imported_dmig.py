"""Nastran DMIG import and export (crankdyn.fe.nastran_dmig, crankdyn.fe.imported.load_dmig).

Reference: the exported model itself. The large-field DMIG text carries 10 (negative) or 11
(positive) significant digits, so every term comes back with a relative error of at most
5e-10 (half a unit in the 10th digit). First-order perturbation theory bounds the relative
change of an eigenvalue of K x = λ M x under entrywise relative errors ε of K and M by
ε (xᵀ|K|x / xᵀKx + xᵀ|M|x / xᵀMx); the frequency changes by half of that. The tests compute
this bound from the model's own mode shapes (|K| is large against K on a stiff shaft: the
beam V6's factor is ~5e4) and allow 10 times it for the second-order and Guyan-basis terms
the first-order bound leaves out.
"""

import sys

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse as sp
from numpy.testing import assert_allclose

import crankdyn as cd
from crankdyn.errors import ConfigError
from crankdyn.fe import imported, nastran_dmig
from crankdyn.reduction import reduce_structure

pytestmark = pytest.mark.verification
pytest.importorskip("pyNastran")

#: Relative round-off of one DMIG term written by crankdyn (module docstring).
EPS = 5e-10


def flexible_modes(K, M, basis=None):
    """Frequencies [Hz] of the 20 lowest flexible modes and the round-off tolerance."""
    Kd, Md = (A.toarray() if sp.issparse(A) else A for A in (K, M))
    if basis is not None:
        Kd, Md = basis.T @ Kd @ basis, basis.T @ Md @ basis
    w2, Q = sla.eigh(0.5 * (Kd + Kd.T), 0.5 * (Md + Md.T), subset_by_index=(0, 25))
    return np.sqrt(np.abs(w2[6:])) / (2 * np.pi), Q[:, 6:]


def roundoff_rtol(K, M, X):
    """10 x the first-order bound of the relative frequency change (module docstring)."""
    def ratio(A):
        return np.einsum("ij,ij->j", X, abs(A) @ X) / np.einsum("ij,ij->j", X, A @ X)

    return 10 * EPS * 0.5 * float(np.max(ratio(K) + ratio(M)))


def guyan(structure):
    red = reduce_structure(structure, method="guyan")
    T = np.asarray(red.basis.T.toarray() if sp.issparse(red.basis.T) else red.basis.T)
    return red, T


def test_beam_dmig_round_trip(v6_structure, tmp_path):
    paths = imported.export_structure(v6_structure, tmp_path, dmig=True)
    back = imported.load_dmig(paths["dmig"], paths["dmig"], paths["nodes"])
    # node-major beam DOF are already in the sorted (grid, component) order
    np.testing.assert_array_equal(back.node_dofs, v6_structure.node_dofs)
    assert back.node_sets == v6_structure.node_sets
    for a, b in ((back.mass, v6_structure.mass), (back.stiffness, v6_structure.stiffness)):
        assert (a != 0).nnz == (b != 0).nnz
        error = abs(a - b).tocoo()
        assert np.all(error.data <= EPS * abs(b).tocsr()[error.row, error.col].A1)
    # full model: within the round-off bound (~1.2e-5; measured 4.7e-7)
    f0, X = flexible_modes(v6_structure.stiffness, v6_structure.mass)
    f1, _ = flexible_modes(back.stiffness, back.mass)
    rtol = roundoff_rtol(v6_structure.stiffness, v6_structure.mass, X)
    assert 1e-7 < rtol < 1e-3
    assert_allclose(f1, f0, rtol=rtol)
    # Guyan-reduced (measured 5.0e-7)
    red0, T = guyan(v6_structure)
    red1, _ = guyan(back)
    g0, Q = flexible_modes(red0.stiffness, red0.mass)
    g1, _ = flexible_modes(red1.stiffness, red1.mass)
    assert_allclose(g1, g0, rtol=roundoff_rtol(v6_structure.stiffness, v6_structure.mass, T @ Q))


def test_beam_dmig_ritz2_moves_within_its_own_error(v6_structure, tmp_path):
    """The free-free two-level Ritz basis amplifies the 5e-10 round-off of the text (the
    perturbed K is no longer exactly singular; measured: reduced frequencies move up to 0.6 %
    at mode 18, the rigid-body eigenvalues from 1e-5 to 16 rad²/s²); the Rayleigh-Ritz
    frequencies then move by about the reduction's own error against the full model (0.03 %
    at mode 1 to 19 % at mode 16, 20 vectors per level)."""
    paths = imported.export_structure(v6_structure, tmp_path, dmig=True)
    back = imported.load_dmig(paths["dmig"], paths["dmig"], paths["nodes"])
    full, _ = flexible_modes(v6_structure.stiffness, v6_structure.mass)
    r0 = reduce_structure(v6_structure, method="ritz2", n_vectors=20)
    r1 = reduce_structure(back, method="ritz2", n_vectors=20)
    f0, _ = flexible_modes(r0.stiffness, r0.mass)
    f1, _ = flexible_modes(r1.stiffness, r1.mass)
    # Rayleigh-Ritz values are upper bounds of the full model's (equal to 1e-6 for both)
    assert np.all(f0 >= full * (1 - 1e-6)) and np.all(f1 >= full * (1 - 1e-6))
    # the two bases differ, so their Ritz values may differ by the reduction's own error:
    # measured at most 1.08 x (f0 - full) (mode 3), allowed 2 x; an import error of 0.1 %
    # in M or K would fail at the first modes (reduction error 0.03-0.04 %)
    assert np.all(np.abs(f1 - f0) <= 2 * (f0 - full))


@pytest.mark.slow  # ~25 s: 9.6k-DOF solid, 40 MB of DMIG text parsed by pyNastran
def test_solid_dmig_round_trip_same_guyan_frequencies(tmp_path):
    pytest.importorskip("gmsh")
    from crankdyn.fe.crank_geometry import geometry_from_model
    from crankdyn.fe.solid import build_solid

    geom = geometry_from_model(cd.load("examples/v6_engine.toml"))
    solid = build_solid(geom, mesh_size=0.04, elements_per_circle=5)
    paths = imported.export_structure(solid, tmp_path, dmig=True)
    back = imported.load_imported({"dmig": paths["dmig"], "nodes": paths["nodes"]})
    assert back.n_dof == solid.n_dof and back.meta["format"] == "dmig"
    red0, T = guyan(solid)
    red1, _ = guyan(back)
    g0, Q = flexible_modes(red0.stiffness, red0.mass)
    g1, _ = flexible_modes(red1.stiffness, red1.mass)
    assert_allclose(g1, g0, rtol=roundoff_rtol(solid.stiffness, solid.mass, T @ Q))


def test_large_field_double_keeps_ten_digits():
    for value in (1.0, -1.0, 2.123456789012345e12, -9.87654321098765e-7, 1e-150, -3e200):
        text = nastran_dmig.format_large_double(value)
        assert len(text) <= 16 and "D" in text
        assert_allclose(float(text.replace("D", "E")), value, rtol=EPS if abs(
            np.log10(abs(value))) < 100 else 5e-9)  # 3-digit exponents leave 9 digits


def header(name, ifo, tin=2):
    return f"DMIG,{name},0,{ifo},{tin},0,,,3\n"


def column(name, g, c, *terms):
    """Free-field column entry: the first term in fields 6-9, then two terms a line."""
    groups = [f"{gi},{ci},{a}," for gi, ci, a in terms]
    lines = [f"DMIG,{name},{g},{c},,{groups[0]}"]
    lines += ["," + ",".join(groups[k:k + 2]) for k in range(1, len(groups), 2)]
    return "\n".join(lines) + "\n"


def small_model(tmp_path, text, rows=("a,0,0,0,0,1,2,,,",), name="m.pch"):
    (tmp_path / name).write_text(text)
    (tmp_path / "n.csv").write_text("name,x,y,z,ux,uy,uz,rx,ry,rz,grid\n" + "\n".join(rows) + "\n")
    return tmp_path / name, tmp_path / "n.csv"


def test_square_and_lower_triangle_and_grid_column(tmp_path):
    # 2 grids x 1 component + grid 7 component 3: K symmetric given by its lower triangle
    # (IFO 6), M square (IFO 1, given in full); free-field small format
    text = (header("MAAX", 1) + column("MAAX", 1, 1, (1, 1, 2.0), (5, 2, 0.5))
            + column("MAAX", 5, 2, (1, 1, 0.5), (5, 2, 3.0)) + column("MAAX", 7, 3, (7, 3, 1.0))
            + header("KAAX", 6) + column("KAAX", 1, 1, (1, 1, 4.0), (5, 2, -1.0), (7, 3, -2.0))
            + column("KAAX", 5, 2, (5, 2, 5.0)) + column("KAAX", 7, 3, (7, 3, 6.0)))
    pch, nodes = small_model(tmp_path, text, rows=("pin1,0,0,0,0,,,,,,", "b,0,0,1,,,,,,,5",
                                                     "c,0,0,2,,,,,,,7"))
    s = imported.load_dmig(pch, pch, nodes)
    # sorted (grid, component): (1,1) -> 0, (5,2) -> 1, (7,3) -> 2
    assert_allclose(s.mass.toarray(), [[2, 0.5, 0], [0.5, 3, 0], [0, 0, 1]], rtol=0, atol=0)
    assert_allclose(s.stiffness.toarray(), [[4, -1, -2], [-1, 5, 0], [-2, 0, 6]], rtol=0, atol=0)
    # grid 5 has component 2 only -> uy; grid 7 component 3 -> uz
    np.testing.assert_array_equal(s.node_dofs[1], [-1, 1, -1, -1, -1, -1])
    np.testing.assert_array_equal(s.node_dofs[2], [-1, -1, 2, -1, -1, -1])
    assert s.node_sets["pin1"] == (0,)


def test_scalar_point_is_indexed_in_the_sorted_order(tmp_path):
    # scalar point 9 (component 0) sorts after grid 1's components: rows (1,1), (1,2), (9,0)
    text = (header("MAAX", 6) + column("MAAX", 1, 1, (1, 1, 1.0)) + column("MAAX", 1, 2, (1, 2, 1.0))
            + column("MAAX", 9, 0, (9, 0, 0.25)) + header("KAAX", 6)
            + column("KAAX", 1, 2, (1, 2, 3.0), (9, 0, -1.0)) + column("KAAX", 9, 0, (9, 0, 1.0))
            + column("KAAX", 1, 1, (1, 1, 2.0)))
    pch, nodes = small_model(tmp_path, text, rows=("pulley,0,0,0,,,,,,,1",
                                                     "absorber.ring,0,0,0,,,,,,2,"))
    s = imported.load_dmig(pch, pch, nodes)
    assert_allclose(s.mass.diagonal(), [1.0, 1.0, 0.25], rtol=0)
    assert_allclose(s.stiffness.toarray(), [[2, 0, 0], [0, 3, -1], [0, -1, 1]], rtol=0)
    np.testing.assert_array_equal(s.node_dofs[1], [-1, -1, -1, -1, -1, 2])
    pch, nodes = small_model(tmp_path, text, rows=("a,0,0,0,,,,,,,1", "b,0,0,0,,,,,,,9"))
    with pytest.raises(ConfigError, match="9 is a scalar point; give its DOF index"):
        imported.load_dmig(pch, pch, nodes)


def test_dmig_bad_input(tmp_path):
    k_ok = header("KAAX", 6) + column("KAAX", 1, 1, (1, 1, 1.0)) + column("KAAX", 1, 2, (1, 2, 1.0)) \
        + column("KAAX", 1, 3, (1, 3, 1.0))
    m_ok = k_ok.replace("KAAX", "MAAX")
    pch, nodes = small_model(tmp_path, m_ok + k_ok)
    with pytest.raises(ConfigError, match=r"mass_file: .* has no DMIG matrix 'MXX'"):
        imported.load_dmig(pch, pch, nodes, mass="MXX")
    with pytest.raises(ConfigError, match="cannot read DMIG file"):
        imported.load_dmig(tmp_path / "none.pch", pch, nodes)
    rect = header("KAAX", 9) + column("KAAX", 1, 1, (1, 1, 1.0))
    pch, nodes = small_model(tmp_path, m_ok + rect)
    with pytest.raises(ConfigError, match=r"IFO = 9; a mass or stiffness matrix must be square"):
        imported.load_dmig(pch, pch, nodes)
    cplx = (header("KAAX", 6, tin=3) + "DMIG,KAAX,1,1,,1,1,1.0,0.5\n")
    pch, nodes = small_model(tmp_path, m_ok + cplx)
    with pytest.raises(ConfigError, match=r"TIN = 3; only real matrices"):
        imported.load_dmig(pch, pch, nodes)
    both = (header("KAAX", 6) + column("KAAX", 1, 1, (1, 1, 1.0), (1, 2, 0.3))
            + column("KAAX", 1, 2, (1, 2, 1.0), (1, 1, 0.2)) + column("KAAX", 1, 3, (1, 3, 1.0)))
    pch, nodes = small_model(tmp_path, m_ok + both)
    with pytest.raises(ConfigError, match=r"A\(i, j\) and A\(j, i\) with different values"):
        imported.load_dmig(pch, pch, nodes)
    agree = both.replace("(1, 1, 0.2)", "").replace(",1,1,0.2,", ",1,1,0.3,")
    pch, nodes = small_model(tmp_path, m_ok + agree)
    assert_allclose(imported.load_dmig(pch, pch, nodes).stiffness.toarray()[0, 1], 0.3, rtol=0)
    unsym = (header("KAAX", 1) + column("KAAX", 1, 1, (1, 1, 1.0), (1, 2, 0.3))
             + column("KAAX", 1, 2, (1, 2, 1.0)) + column("KAAX", 1, 3, (1, 3, 1.0)))
    pch, nodes = small_model(tmp_path, m_ok + unsym)
    with pytest.raises(ConfigError, match="stiffness: matrix is not symmetric"):
        imported.load_dmig(pch, pch, nodes)
    pch, nodes = small_model(tmp_path, m_ok + k_ok, rows=("a,0,0,0,,,,,,,9",))
    with pytest.raises(ConfigError, match=r"nodes\[0\]\.grid: grid 9 is not in the DMIG"):
        imported.load_dmig(pch, pch, nodes)
    pch, nodes = small_model(tmp_path, m_ok + k_ok, rows=("a,0,0,0,0,,,,,,1",))
    with pytest.raises(ConfigError, match="give a grid or DOF indices, not both"):
        imported.load_dmig(pch, pch, nodes)
    mm = tmp_path / "m.mtx"
    import scipy.io

    scipy.io.mmwrite(str(mm), sp.identity(3, format="coo"))
    with pytest.raises(ConfigError, match="grid numbers are only for DMIG"):
        imported.load_matrix_market(mm, mm, small_model(tmp_path, "", rows=("a,0,0,0,,,,,,,1",))[1])


def test_missing_pynastran_names_the_extra(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "pyNastran.bdf.bdf", None)  # import raises ImportError
    pch, nodes = small_model(tmp_path, "")
    with pytest.raises(ConfigError, match=r'pip install "crankdyn\[nastran\]"'):
        imported.load_dmig(pch, pch, nodes)


def test_export_does_not_modify_the_structure(v6_structure, tmp_path):
    before = (v6_structure.stiffness.copy(), v6_structure.mass.copy(), v6_structure.node_dofs.copy())
    imported.export_structure(v6_structure, tmp_path, dmig=True)
    assert abs(v6_structure.stiffness - before[0]).max() == 0 and abs(v6_structure.mass - before[1]).max() == 0
    np.testing.assert_array_equal(v6_structure.node_dofs, before[2])
