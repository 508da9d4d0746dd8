"""The Ritz basis holds the centrifugal load the engine applies (CRANKSYM §3.1, §3.3).

:func:`crankdyn.reduction.loads.default_load_vectors` gives the Ritz vectors the load
directions; the centrifugal one must be the load :func:`crankdyn.engine.loads.centrifugal_load`
applies in the coupled run (exact ``m ω² r`` of each offset point mass's centre of gravity,
moved to its node with its moment), not ``M r`` of the node positions, which differs from it
at every node carrying an offset point mass (counterweights, pin and web masses).

Check: with the static block ``K⁻¹F`` in every level (Table 1 step 3) and the supports only
on retained DOF, the reduced static response to a load in ``F`` equals the full one to
round-off (measured 4.3e-12 relative for ritz2 20/20 and ritz 20 on the V6 beam; 1.5e-12 for
the crankpin loads, tests/verification/test_reduction_substructuring.py). With the old
``M r`` column the same check gave 4.4e-3 (both methods). On the V6 the two loads differ at a
node by up to 103 % of the exact nodal force (V12 103 %, L5 109 %).
"""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from crankdyn.engine.loads import centrifugal_load
from crankdyn.reduction import reduce_structure
from crankdyn.reduction.loads import default_load_vectors, pin_points

pytestmark = pytest.mark.verification

BLOCK_STIFFNESS = 1.0e8  # N/m, examples/v6_engine.toml [block]
OMEGA = 4500.0 * math.pi / 30.0  # rad/s, examples/v6_engine.toml [operating]


def supported_stiffness(structure):
    """Dense K on the block springs (bearing middles x, y), an axial spring at bearing 1 and
    a weak torsional spring at bearing 4: all on retained DOF, so statics is representable."""
    K = structure.stiffness.toarray()
    springs = [(structure.dofs(structure.node(f"bearing{i}.middle"), (c,))[0], BLOCK_STIFFNESS)
               for i in range(1, 5) for c in ("ux", "uy")]
    springs.append((structure.dofs(structure.node("bearing1.middle"), ("uz",))[0], 1.0e8))
    springs.append((structure.dofs(structure.node("bearing4.right"), ("rz",))[0], 1.0e5))
    for dof, k in springs:
        K[dof, dof] += k
    return K


@pytest.mark.parametrize(("method", "n_vectors"), [("ritz2", 20), ("ritz", 20)])
def test_reduced_static_response_to_the_engine_centrifugal_load_is_exact(
        v6_structure, method, n_vectors):
    structure = v6_structure
    K = supported_stiffness(structure)
    load = centrifugal_load(structure, OMEGA)
    T = np.asarray(reduce_structure(structure, method=method, n_vectors=n_vectors).basis)
    exact = np.linalg.solve(K, load)
    approx = T @ np.linalg.solve(T.T @ K @ T, T.T @ load)
    # round-off of dense solves (measured 4.3e-12); the old M r column gave 4.4e-3
    error = np.linalg.norm(approx - exact) / np.linalg.norm(exact)
    assert error < 1e-9


def test_default_centrifugal_column_is_the_engine_load(v6_structure):
    structure = v6_structure
    F = default_load_vectors(structure)
    column = F[:, 2 * len(pin_points(structure))]
    load = centrifugal_load(structure, 1.0)  # per unit ω²
    # the column is the engine load scaled to unit max-norm (normalize_columns), no more
    assert_allclose(column, load / np.max(np.abs(load)), rtol=0, atol=1e-15)
    # the V6 has offset point masses, so this is not the plain M r of the node positions
    r = np.zeros(structure.n_dof)
    for axis in (0, 1):  # ux, uy columns of node_dofs; x, y of coords
        has = structure.node_dofs[:, axis] >= 0
        r[structure.node_dofs[has, axis]] = structure.coords[has, axis]
    plain = structure.mass @ r
    assert np.max(np.abs(plain - load)) > 0.1 * np.max(np.abs(load))
