"""Craig–Bampton reduction: static constraint modes plus fixed-interface normal modes.

Craig & Bampton 1968, AIAA J. 6(7):1313; seed 003 uses it for its flexible rotors. The columns
of ``T`` are the constraint modes (one per boundary DOF, in the given order) followed by the
``n_modes`` lowest normal modes of the structure with the boundary fixed, M-normalised
(``Φ_iᵀ M_ii Φ_i = I``, checked). Rayleigh–Ritz on nested spaces: the reduced frequencies
approach the full ones from above and decrease monotonically as modes are added.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import scipy.linalg as sla
import scipy.sparse.linalg as spla

from crankdyn.errors import ConfigError, ReductionError
from crankdyn.reduction.base import (
    Basis,
    check_dofs,
    check_gram,
    check_square_pair,
    complement,
    submatrix,
    to_dense,
)
from crankdyn.reduction.factorize import Solver, factorize
from crankdyn.reduction.guyan import constraint_modes

#: Interiors up to this size are solved with dense LAPACK, larger ones with ARPACK.
DENSE_LIMIT = 600
#: How a singular interior stiffness is named in the error.
INTERIOR = "interior stiffness K_ii (boundary fixed)"


def craig_bampton(M: Any, K: Any, boundary: Any, n_modes: int = 20) -> Basis:
    """Craig–Bampton basis.

    Parameters
    ----------
    M, K
        ``n x n`` mass and stiffness (sparse or dense); not modified.
    boundary
        Global indices of the boundary (interface) DOF, kept physically.
    n_modes
        Number of fixed-interface normal modes (``0 <= n_modes <= n_interior``; 0 gives Guyan).

    Returns
    -------
    Basis
        ``T = [constraint modes | normal modes]``; ``info["interior_frequencies"]`` [Hz if SI].

    Raises
    ------
    ConfigError
        Boundary DOF out of range/repeated, or ``n_modes`` out of range.
    ReductionError
        Singular interior stiffness (the boundary does not restrain rigid-body motion), or
        normal modes failing their orthonormality check.
    """
    n = check_square_pair(M, K)
    boundary = check_dofs(boundary, n, "boundary")
    interior = complement(boundary, n)
    if not isinstance(n_modes, int | np.integer) or not 0 <= n_modes <= interior.size:
        raise ConfigError(
            "n_modes", f"must be an integer in 0..{interior.size} (interior DOF), got {n_modes}"
        )
    solve = (factorize(submatrix(K, interior, interior), what=INTERIOR) if interior.size
             else None)  # one factorisation for the constraint and the normal modes
    psi = constraint_modes(K, boundary, solve=solve)
    values, phi_i = fixed_interface_modes(M, K, interior, int(n_modes), solve=solve)
    phi = np.zeros((n, phi_i.shape[1]))
    phi[interior] = phi_i
    T = np.hstack([psi, phi])
    modes = slice(boundary.size, T.shape[1])
    return Basis.checked(
        T, M, method="craig-bampton", retained_dofs=boundary,
        retained_columns=np.arange(boundary.size), orthonormal=modes,
        info={"interior_frequencies": np.sqrt(np.maximum(values, 0.0)) / (2 * np.pi),
              "n_modes": int(n_modes)},
    )


def fixed_interface_modes(
    M: Any, K: Any, interior: np.ndarray, n_modes: int, *, solve: Solver | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Lowest ``n_modes`` eigenpairs of ``(K_ii, M_ii)``, M_ii-normalised and checked.

    ``solve``: a factorisation ``K_ii⁻¹`` already at hand (else ``K_ii`` is factorised here).
    """
    if n_modes == 0:
        return np.zeros(0), np.zeros((interior.size, 0))
    K_ii = submatrix(K, interior, interior)
    M_ii = submatrix(M, interior, interior)
    if solve is None:
        solve = factorize(K_ii, what=INTERIOR)
    if interior.size <= DENSE_LIMIT or n_modes >= interior.size - 1:
        values, vectors = sla.eigh(
            to_dense(K_ii), to_dense(M_ii), subset_by_index=[0, n_modes - 1]
        )
    else:
        op = spla.LinearOperator(K_ii.shape, matvec=solve, dtype=float)
        try:
            values, vectors = spla.eigsh(K_ii, k=n_modes, M=M_ii, sigma=0.0, OPinv=op)
        except spla.ArpackError as exc:
            raise ReductionError(f"fixed-interface eigenproblem did not converge ({exc})") from None
        order = np.argsort(values)
        values, vectors = values[order], vectors[:, order]
    norms = np.sqrt(np.einsum("ij,ij->j", vectors, np.asarray(M_ii @ vectors)))
    vectors = vectors / norms
    check_gram(vectors.T @ np.asarray(M_ii @ vectors), orthonormal=slice(None),
               what="fixed-interface modes")
    return values, vectors
