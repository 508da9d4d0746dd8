"""One entry point for the coupled system: :func:`reduce_structure` -> :class:`ReducedModel`.

Usage::

    from crankdyn.reduction import reduce_structure
    red = reduce_structure(structure, method="ritz2", n_vectors=20)
    red.mass, red.stiffness, red.damping        # m x m reduced matrices (dense; sparse for "none")
    red.points["bearing2.middle"]               # reduced indices of that point's 6 DOF
    f = red.unit_load("pin1", "uy")             # reduced load of a unit force at a point
    U = red.reconstruct(q)                      # full displacement of every node

Accuracy: use ``n_vectors=(20, 40)`` (20 per substructure, 40 at level 2) for frequencies
below 2 kHz within 1 % on the V6 examples (the model file's default, ``[reduction]``);
20/20 (CRANKSYM) gives 5.1 % (calibrated beam) to 16 % (solid). The harmonic response to
3 kHz within 1 % needs 20/50 with Table 1 as published, 20/28 with the block springs passed
as ``supports`` (support-aware level 2), 20/24 with supports and ``shifts=[900.0]``.
See :mod:`crankdyn.reduction.substructuring`.

The reduced coordinates start with the physical DOF of the retained points (in
:attr:`ReducedModel.points` order), so bearing and block elements attach to them directly;
generalised (Ritz or modal) coordinates follow.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np
import scipy.sparse as sp

from crankdyn.errors import ConfigError
from crankdyn.fe.structure import COMPONENTS, Structure
from crankdyn.reduction.base import Basis
from crankdyn.reduction.craig_bampton import craig_bampton
from crankdyn.reduction.guyan import guyan
from crankdyn.reduction.loads import bearing_points, default_load_vectors, pin_points, point_dofs
from crankdyn.reduction.substructuring import one_level_ritz, two_level_ritz

METHODS = ("ritz2", "ritz", "craig-bampton", "guyan", "none")


@dataclass(frozen=True, eq=False)
class ReducedModel:
    """A reduced crankshaft.

    Attributes
    ----------
    mass, stiffness, damping
        Reduced ``TᵀMT``, ``TᵀKT``, ``TᵀCT`` (``damping`` is ``None`` if the structure has none).
    basis
        The :class:`Basis` ``T`` (``n_dof x m``).
    points
        Point name (``"bearing{i}.{left,middle,right}"``, and ``"pin{j}"`` for Guyan and
        Craig–Bampton) -> reduced indices of its DOF, component order ``ux uy uz rx ry rz``.
    point_dofs
        The same points -> global DOF indices in the full structure.
    method
        The reduction method.
    info
        Sizes per level and the like.
    """

    mass: Any
    stiffness: Any
    damping: Any
    basis: Basis
    points: Mapping[str, np.ndarray]
    point_dofs: Mapping[str, np.ndarray]
    method: str
    info: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name in ("points", "point_dofs"):
            frozen = {}
            for key, value in getattr(self, name).items():
                arr = np.array(value, dtype=np.int64)
                arr.setflags(write=False)
                frozen[key] = arr
            object.__setattr__(self, name, MappingProxyType(frozen))
        object.__setattr__(self, "info", MappingProxyType(dict(self.info)))

    @property
    def n_reduced(self) -> int:
        """Number of reduced coordinates."""
        return self.basis.n_reduced

    def reconstruct(self, q: Any) -> np.ndarray:
        """Full displacement ``U = T q`` (``q``: ``m`` or ``m x k``)."""
        return self.basis.reconstruct(q)

    def project_load(self, F: Any) -> np.ndarray:
        """Reduced load ``TᵀF`` of a full load (``n_dof`` or ``n_dof x k``)."""
        return self.basis.project_load(F)

    def unit_load(self, point: str, component: str) -> np.ndarray:
        """Reduced load ``Tᵀe`` of a unit force (moment) ``component`` at a named point.

        Any point of the structure may be named (bearing points, ``pin{j}``, ``pulley``,
        ``flywheel``), retained or not.
        """
        row = self.basis.T[self._dof(point, component)]
        return row.toarray().ravel() if sp.issparse(row) else np.array(row).ravel()

    def _dof(self, point: str, component: str) -> int:
        table = self.info.get("all_point_dofs", {})
        if point not in table:
            raise ConfigError("point", f"unknown point {point!r}; known: {', '.join(table)}")
        comps = self.info["point_components"][point]
        if component not in comps:
            raise ConfigError("component", f"{point} has {comps}, got {component!r}")
        return int(table[point][comps.index(component)])


def reduce_structure(
    structure: Structure,
    method: str = "ritz2",
    n_vectors: int | tuple[int, int] = 20,
    load_vectors: Any = None,
    *,
    interface_inertia: bool = True,
    supports: Any = None,
    shifts: Any = (),
) -> ReducedModel:
    """Reduce a crankshaft :class:`Structure` for the coupled system.

    Parameters
    ----------
    structure
        The full model (beam, solid or imported); not modified.
    method
        ``"ritz2"`` (two-level load-dependent Ritz, CRANKSYM §3), ``"ritz"`` (the same
        basis type in one level, see :func:`~crankdyn.reduction.substructuring.one_level_ritz`),
        ``"craig-bampton"``
        (boundary = bearing and crankpin points, ``n_vectors`` fixed-interface modes),
        ``"guyan"`` (masters = bearing and crankpin points) or ``"none"`` (identity).
    n_vectors
        Ritz vectors per substructure and at level 2 (``ritz2``; a pair ``(level 1, level 2)``
        sets them apart), or normal modes (``craig-bampton``). Default 20 (CRANKSYM §3.2).
    load_vectors
        ``n_dof x k`` spatial loads for the Ritz vectors; default
        :func:`~crankdyn.reduction.loads.default_load_vectors` (crankpin force directions,
        centrifugal load, bearing reaction directions).
    interface_inertia
        ``ritz2`` only: add the rigid-body inertia loads to each substructure's loads (see
        :mod:`crankdyn.reduction.substructuring`).
    supports
        ``ritz2`` only: ``n_dof x n_dof`` stiffness of the supports acting on the retained
        bearing-point DOF (the block springs, :func:`~crankdyn.reduction.loads.point_springs`);
        given, the level-2 vectors are those of the crankshaft on these supports
        ("support-aware", far more accurate per vector; see
        :mod:`crankdyn.reduction.substructuring`). ``None``: Table 1 on the crankshaft with
        the bearing points fixed (CRANKSYM).
    shifts
        ``ritz2`` only: frequencies [Hz] of shift-invert blocks ``(K − (2πf)²M)⁻¹M X`` after
        the static block (``[reduction] shifts``); empty: Table 1's ``K⁻¹M X``.

    Raises
    ------
    ConfigError
        Unknown method, bad ``n_vectors`` or load shape, no bearing points.
    ReductionError
        A singular substructure, rank-deficient loads, or a basis failing its self-check.
    """
    shifts, counts = _check_options(method, n_vectors, supports, shifts)
    bearings = bearing_points(structure)
    names = bearings if method in ("ritz2", "ritz", "none") else bearings + pin_points(structure)
    dofs = point_dofs(structure, names)
    retained = np.concatenate([dofs[n] for n in names])
    basis, info = _basis(structure, method, names, retained, n_vectors, counts, load_vectors,
                         interface_inertia=interface_inertia, supports=supports, shifts=shifts)
    return _assemble(structure, basis, names, dofs, info)


def _check_options(method: str, n_vectors: Any, supports: Any,
                   shifts: Any) -> tuple[tuple, tuple]:
    """Validate the options of :func:`reduce_structure`: ``(shifts, vector counts)``."""
    if method not in METHODS:
        raise ConfigError("reduction.method", f"must be one of {METHODS}, got {method!r}")
    shifts = tuple(np.atleast_1d(np.asarray(shifts, dtype=object)).tolist())
    if (supports is not None or shifts) and method != "ritz2":
        raise ConfigError("reduction.shifts", f"supports and shifts apply to method 'ritz2' "
                          f"only, got method {method!r}")
    counts = (n_vectors,) if np.ndim(n_vectors) == 0 else tuple(n_vectors)
    if (len(counts) not in (1, 2) or (len(counts) == 2 and method != "ritz2")
            or not all(isinstance(c, int | np.integer) and c >= 1 for c in counts)):
        raise ConfigError("reduction.n_vectors", "must be an integer >= 1 (or, for ritz2, a "
                          f"pair of them), got {n_vectors!r}")
    return shifts, counts


def _basis(structure: Structure, method: str, names: list[str], retained: np.ndarray,
           n_vectors: Any, counts: tuple, load_vectors: Any, *, interface_inertia: bool,
           supports: Any, shifts: tuple) -> tuple[Basis, dict[str, Any]]:
    """The checked basis of ``method`` on the retained points ``names`` and its info."""
    M, K = structure.mass, structure.stiffness
    if method == "craig-bampton":
        return craig_bampton(M, K, boundary=retained, n_modes=int(n_vectors)), {}
    if method == "guyan":
        return guyan(K, master=retained, M=M), {}
    if method == "none":
        return Basis(T=sp.identity(structure.n_dof, format="csr"), method="none",
                     retained_dofs=retained, retained_columns=retained,
                     rank=structure.n_dof), {}
    F = _loads(structure, load_vectors)
    if method == "ritz2":
        T, _, info = two_level_ritz(structure, F, names, n_vectors,
                                    interface_inertia=interface_inertia, supports=supports,
                                    shifts=shifts)
    else:
        T, _, info = one_level_ritz(structure, F, names, int(counts[-1]),
                                    interface_inertia=interface_inertia)
    basis = Basis.checked(
        T, M, method=method, retained_dofs=retained, retained_columns=np.arange(retained.size),
        orthonormal=slice(retained.size, T.shape[1]), info=info,
    )
    return basis, info


def _loads(structure: Structure, load_vectors: Any) -> np.ndarray:
    if load_vectors is None:
        return default_load_vectors(structure)
    F = load_vectors.toarray() if sp.issparse(load_vectors) else np.array(load_vectors, float)
    if F.ndim == 1:
        F = F[:, None]
    if F.ndim != 2 or F.shape[0] != structure.n_dof or not np.all(np.isfinite(F)):
        raise ConfigError("load_vectors", f"must be finite, n_dof x k with n_dof = "
                          f"{structure.n_dof}; got shape {F.shape}")
    return F


def _assemble(structure, basis, names, dofs, info) -> ReducedModel:
    if basis.method == "none":
        Mr, Kr, Cr = structure.mass, structure.stiffness, structure.damping
        columns = {n: dofs[n] for n in names}
    else:
        # the bases are checked against the structure's mass: its TᵀMT is measured already
        measured = basis.mass_gram is not None
        Mr, Cr, Kr = basis.project(None if measured else structure.mass, structure.damping,
                                   structure.stiffness)
        Mr = np.array(basis.mass_gram) if measured else Mr
        start, columns = 0, {}
        for n in names:
            columns[n] = np.arange(start, start + dofs[n].size)
            start += dofs[n].size
    all_points = [*bearing_points(structure), *pin_points(structure)]
    extra = [n for n in ("pulley", "flywheel") if n in structure.node_sets]
    table = point_dofs(structure, all_points + extra)
    comps = {n: [c for c, d in zip(COMPONENTS, structure.node_dofs[structure.node(n)], strict=True)
                 if d >= 0] for n in table}
    info = {**info, "all_point_dofs": table, "point_components": comps}
    return ReducedModel(mass=Mr, stiffness=Kr, damping=Cr, basis=basis, points=columns,
                        point_dofs={n: dofs[n] for n in names}, method=basis.method, info=info)
