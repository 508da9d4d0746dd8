"""Guyan (static) condensation onto master DOF.

``U_s = −K_ss⁻¹ K_sm U_m`` (Guyan 1965, AIAA J. 3(2):380): exact for static loads applied at the
master DOF, an approximation in dynamics (the Guyan mass ``TᵀMT``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import scipy.sparse as sp

from crankdyn.reduction.base import Basis, check_dofs, complement, condense, submatrix
from crankdyn.reduction.factorize import Solver, factorize


def guyan(K: Any, master: Any, *, M: Any = None) -> Basis:
    """Static condensation basis.

    Parameters
    ----------
    K
        ``n x n`` stiffness (sparse or dense); not modified.
    master
        Global indices of the master (retained) DOF; column ``j`` of ``T`` is the static
        constraint mode of ``master[j]``.
    M
        Optional mass, used only to check the rank of ``TᵀMT`` (``TᵀT`` otherwise; ``TᵀKT``
        would be singular for a free-free ``K``).

    Returns
    -------
    Basis
        ``T`` (``n x len(master)``), identity on the master rows.

    Raises
    ------
    ConfigError
        Master DOF out of range, repeated or empty.
    ReductionError
        If the slave stiffness ``K_ss`` is singular (the masters do not restrain the slaves).
    """
    n = int(K.shape[0])
    master = check_dofs(master, n, "master")
    T = constraint_modes(K, master)
    return Basis.checked(
        T, sp.identity(n, format="csr") if M is None else M, method="guyan", retained_dofs=master,
        retained_columns=np.arange(master.size), info={"n_master": int(master.size)},
    )


def constraint_modes(
    K: Any, boundary: np.ndarray, what: str = "interior (slave) stiffness K_ss", *,
    solve: Solver | None = None,
) -> np.ndarray:
    """``n x n_b`` static constraint modes: unit at one boundary DOF, ``−K_ii⁻¹K_ib`` inside.

    ``solve``: a factorisation ``K_ii⁻¹`` of the interior stiffness already at hand (else
    ``K_ii`` is factorised here, a singular one reported naming ``what``).
    """
    n = int(K.shape[0])
    interior = complement(boundary, n)
    T = np.zeros((n, boundary.size))
    T[boundary, np.arange(boundary.size)] = 1.0
    if interior.size:
        if solve is None:
            solve = factorize(submatrix(K, interior, interior), what=what)
        T[interior] = condense(solve, submatrix(K, interior, boundary))
    return T
