"""Multipoint ties of the solid crankshaft: RBE2 (rigid, eliminated), RBE3 (penalty) and
RBE3-like point masses (counterweights); see :mod:`crankdyn.fe.solid` for the equations.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from crankdyn.errors import ConfigError
from crankdyn.fe.crank_geometry import CrankGeometry
from crankdyn.fe.lumped import skew
from crankdyn.fe.structure import Structure

__all__ = ["PENALTY", "Master", "tie_masters"]

#: Penalty factor of the RBE3 tie: ``k = PENALTY · E · R`` [N/m].
PENALTY = 1.0e3


@dataclass(frozen=True)
class Master:
    name: str
    point: np.ndarray
    slaves: np.ndarray  # mesh node indices
    tie: str
    radius: float
    mass: np.ndarray | None = None  # 6x6 at the master


def tie_masters(K: sp.csr_matrix, M: sp.csr_matrix, coords: np.ndarray, masters: list[Master],
                geom: CrankGeometry, meta: dict) -> Structure:
    n_mesh = coords.shape[0]
    M = M + sum((_distributed_mass(coords, m, n_mesh) for m in masters if m.tie == "mass"),
                sp.csr_matrix(M.shape))
    masters = [m for m in masters if m.tie != "mass"]
    n_full = 3 * n_mesh + 6 * len(masters)
    pad = sp.csr_matrix((6 * len(masters), 6 * len(masters)))
    K_full = sp.block_diag([K, pad], format="csr")
    M_full = sp.block_diag([M, pad], format="lil")
    master_dof = 3 * n_mesh + 6 * np.arange(len(masters))
    eliminated = np.zeros(n_full, dtype=bool)
    rows, cols, vals = [], [], []
    for k, master in enumerate(masters):
        dofs = master_dof[k] + np.arange(6)
        if master.mass is not None:
            M_full[np.ix_(dofs, dofs)] = M_full[np.ix_(dofs, dofs)].toarray() + master.mass
        if master.tie == "rbe3":
            K_full = K_full + _rbe3_penalty(coords, master, dofs, geom.material.E, n_full)
            continue
        for s in master.slaves:
            sd = 3 * s + np.arange(3)
            if eliminated[sd[0]]:
                raise ConfigError("crankshaft", f"node {s} is tied to two master points")
            eliminated[sd] = True
            link = np.hstack([np.eye(3), -skew(coords[s] - master.point)])
            r, c = np.nonzero(np.abs(link) > 0)
            rows.append(sd[r])
            cols.append(dofs[c])
            vals.append(link[r, c])
    return _eliminate(sp.csr_matrix(K_full), sp.csr_matrix(M_full), coords, masters,
                      eliminated, (rows, cols, vals), meta)


def _rigid_fit(coords: np.ndarray, slaves: np.ndarray, point: np.ndarray) -> np.ndarray:
    """``W`` (6 x 3n): least-squares rigid motion ``[u, θ]`` at ``point`` of the slave nodes."""
    d = coords[slaves] - point
    A = np.vstack([np.hstack([np.eye(3), -skew(x)]) for x in d])  # u_s ≈ A [u; θ]
    return np.linalg.solve(A.T @ A, A.T)


def _translation_dofs(nodes: np.ndarray) -> np.ndarray:
    """Mesh DOF (3 per node, node-major) of ``nodes``."""
    return (3 * nodes[:, None] + np.arange(3)).ravel()


def _distributed_mass(coords: np.ndarray, master: Master, n_mesh: int) -> sp.csr_matrix:
    if master.slaves.size < 3:
        raise ConfigError("crankshaft.counterweights", f"{master.name}: no web nodes to carry it")
    W = _rigid_fit(coords, master.slaves, master.point)
    dofs = _translation_dofs(master.slaves)
    block = W.T @ master.mass @ W
    r, c = np.meshgrid(dofs, dofs, indexing="ij")
    return sp.csr_matrix((block.ravel(), (r.ravel(), c.ravel())), shape=(3 * n_mesh,) * 2)


def _rbe3_penalty(coords, master: Master, dofs: np.ndarray, E: float, n_full: int):
    W = _rigid_fit(coords, master.slaves, master.point)
    slave_dofs = _translation_dofs(master.slaves)
    B = sp.lil_matrix((6, n_full))
    B[:, dofs] = np.eye(6)
    B[:, slave_dofs] = -W
    B = sp.csr_matrix(B)
    scale = np.r_[np.ones(3), np.full(3, master.radius**2)]
    return (B.T @ sp.diags(PENALTY * E * master.radius * scale) @ B).tocsr()


def _eliminate(K, M, coords, masters, eliminated, links, meta) -> Structure:
    n_full = K.shape[0]
    kept = np.flatnonzero(~eliminated)
    new = np.full(n_full, -1, dtype=np.int64)
    new[kept] = np.arange(kept.size)
    rows, cols, vals = (np.concatenate(x) if x else np.zeros(0) for x in links)
    P = sp.csr_matrix(
        (np.r_[np.ones(kept.size), vals], (np.r_[kept, rows.astype(np.int64)],
                                          np.r_[np.arange(kept.size), new[cols.astype(np.int64)]])),
        shape=(n_full, kept.size))
    Kr = (P.T @ K @ P).tocsr()
    Mr = (P.T @ M @ P).tocsr()
    Kr, Mr = 0.5 * (Kr + Kr.T), 0.5 * (Mr + Mr.T)
    n_mesh = coords.shape[0]
    node_dofs = np.full((n_mesh + len(masters), 6), -1, dtype=np.int64)
    full = np.arange(3 * n_mesh).reshape(-1, 3)
    node_dofs[:n_mesh, :3] = new[full]
    node_dofs[n_mesh:, :] = new[3 * n_mesh + np.arange(6 * len(masters))].reshape(-1, 6)
    node_dofs[:n_mesh][np.any(node_dofs[:n_mesh, :3] < 0, axis=1)] = -1  # tied mesh nodes
    all_coords = np.vstack([coords, [m.point for m in masters]])
    sets = {m.name: (n_mesh + k,) for k, m in enumerate(masters)}
    return Structure(mass=sp.csr_matrix(Mr), stiffness=sp.csr_matrix(Kr), coords=all_coords,
                     node_dofs=node_dofs, node_sets=sets, meta={**meta, "tie_matrix": P})
