"""Loads on the crankshaft over the cycle, in the rotating frame (seed 000 §3.3).

Per cylinder: the rod force on its crankpin (gas + reciprocating inertia through the rod,
plus the rod's rotating mass m_B r ω²). On the shaft: the centrifugal load m r ω² of every
element and lumped mass (Coriolis neglected), the belt load on the pulley (fixed in the block
frame, so it turns in the rotating frame) and the mean-torque reaction at the flywheel.

Rotating frame (ξ, η, z) = fixed frame at crank angle 0; a fixed-frame vector ``f`` has
rotating components ``R(θ)ᵀ f`` with ``R`` the rotation by θ about +z.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from crankdyn.engine.kinematics import cylinder_forces
from crankdyn.engine.layout import Cylinder
from crankdyn.engine.model import Engine
from crankdyn.errors import ConfigError

if TYPE_CHECKING:  # the Structure is only read (duck-typed): engine does not import fe
    from crankdyn.fe.structure import Structure


def rotation(theta: np.ndarray) -> np.ndarray:
    """``(n, 2, 2)`` rotations by ``theta`` about +z (rotating -> fixed components)."""
    c, s = np.cos(theta), np.sin(theta)
    return np.stack((np.stack((c, -s), -1), np.stack((s, c), -1)), -2)


def to_fixed(theta: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    """Fixed-frame components of rotating-frame vectors ``(n_angles, ..., 2)``."""
    rot = rotation(np.asarray(theta, dtype=float))
    extra = vectors.ndim - 2
    rot = rot.reshape(rot.shape[:1] + (1,) * extra + (2, 2))
    return np.einsum("...ij,...j->...i", rot, vectors)


def to_rotating(theta: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    """Rotating-frame components of fixed-frame vectors ``(n_angles, ..., 2)``."""
    return to_fixed(-np.asarray(theta, dtype=float), vectors)


@dataclass(frozen=True, eq=False)
class CrankpinLoads:
    """Per-cylinder loads over crank angle (first axis: angle, second: cylinder).

    ``force`` ``(n, n_cyl, 2)`` is the force on each crankpin in the rotating frame (ξ, η)
    [N]; ``radial``/``tangential`` its components along and normal to the throw [N];
    ``pressure`` [Pa]; ``side_thrust`` liner on piston [N]; ``torque``, ``gas_torque``,
    ``inertia_torque`` about +z [N m].
    """

    angles: np.ndarray
    speed: float
    cylinders: tuple[Cylinder, ...]
    pressure: np.ndarray
    radial: np.ndarray
    tangential: np.ndarray
    force: np.ndarray
    side_thrust: np.ndarray
    torque: np.ndarray
    gas_torque: np.ndarray
    inertia_torque: np.ndarray

    @property
    def total_torque(self) -> np.ndarray:
        """Sum over cylinders [N m]."""
        return self.torque.sum(axis=1)

    def pin_forces(self) -> dict[str, np.ndarray]:
        """Rotating-frame force on each crankpin node set (rods on one pin summed) [N]."""
        out: dict[str, np.ndarray] = {}
        for k, cyl in enumerate(self.cylinders):
            out[cyl.pin] = out.get(cyl.pin, 0.0) + self.force[:, k, :]
        return out


def crankpin_loads(engine: Engine, speed: float, angles: np.ndarray) -> CrankpinLoads:
    """Loads of every cylinder at crank angles ``angles`` [rad], constant speed [rad/s]."""
    theta = np.asarray(angles, dtype=float)
    cylinders = engine.layout.cylinders()
    fields: dict[str, list[np.ndarray]] = {k: [] for k in (
        "pressure", "radial", "tangential", "force", "side_thrust", "torque", "gas_torque",
        "inertia_torque")}
    for index, cyl in enumerate(cylinders):
        local = theta + cyl.pin_angle - cyl.axis_angle
        p = engine.gas.pressure(index, theta - cyl.firing_angle)
        f = cylinder_forces(engine.geometry, engine.piston_mass, engine.conrod, local, p, speed,
                            engine.gas.crankcase_pressure)
        e_r = np.array([-np.sin(cyl.pin_angle), np.cos(cyl.pin_angle)])
        e_t = np.array([-e_r[1], e_r[0]])  # e_z x e_r
        fields["force"].append(np.outer(f.radial, e_r) + np.outer(f.tangential, e_t))
        for key, value in (("pressure", p), ("radial", f.radial), ("tangential", f.tangential),
                           ("side_thrust", f.side_thrust), ("torque", f.torque),
                           ("gas_torque", f.gas_torque), ("inertia_torque", f.inertia_torque)):
            fields[key].append(value)
    stacked = {k: np.stack(v, axis=1) for k, v in fields.items()}
    return CrankpinLoads(angles=theta, speed=float(speed), cylinders=cylinders, **stacked)


@dataclass(frozen=True, eq=False)
class LoadHistory:
    """Nodal loads over crank angle as ``F(θ_i) = directions @ amplitudes[i]``.

    ``directions`` ``(n_dof, k)``: spatial load vectors (unit nodal forces / moments, or the
    whole centrifugal load at the run's speed), usable as the load matrix ``F`` of
    :func:`crankdyn.reduction.ritz_vectors`; ``amplitudes`` ``(n_angles, k)`` [N, N m or 1];
    ``labels`` name each column (``"pin3.xi"``, ``"centrifugal"``, ``"pulley.eta"``,
    ``"flywheel.rz"``). All in the rotating frame.
    """

    angles: np.ndarray
    directions: np.ndarray
    amplitudes: np.ndarray
    labels: tuple[str, ...]

    def vector(self, index: int) -> np.ndarray:
        """Load vector at ``angles[index]`` [N, N m]."""
        return self.directions @ self.amplitudes[index]

    def vectors(self) -> np.ndarray:
        """All load vectors, ``(n_dof, n_angles)``."""
        return self.directions @ self.amplitudes.T


def centrifugal_load(structure: Structure, speed: float) -> np.ndarray:
    """Centrifugal nodal loads m r ω² of the whole shaft in the rotating frame [N, N m].

    Elements: ``ω² M d`` with ``d`` the in-plane position field ``(x, y, 0)`` at the nodes
    (exact for beams, whose shape functions hold that field along their axes). Lumped
    masses listed in ``structure.meta["beam_model"].point_masses`` are replaced by the exact
    force ``m ω² (x, y)`` of their centre of gravity, moved to their node with its moment.
    The one definition: :func:`crankdyn.reduction.loads.centrifugal_load` (the Ritz load
    direction) is this at ω = 1, so the reduced basis holds the load the run applies.
    A structure without ``beam_model`` (solid, imported) gets ``ω² M d`` alone.
    """
    d = np.zeros(structure.n_dof)
    for col in (0, 1):  # ux, uy columns of node_dofs; x, y of coords
        dofs = structure.node_dofs[:, col]
        has = dofs >= 0
        d[dofs[has]] = structure.coords[has, col]
    load = structure.mass @ d
    beam_model = structure.meta.get("beam_model")
    for pm in getattr(beam_model, "point_masses", ()):
        dofs = structure.dofs(pm.node)
        node_d = d[dofs]
        offset = np.asarray(pm.offset)
        centre = structure.coords[pm.node] + offset
        force = pm.mass * np.array([centre[0], centre[1], 0.0])
        exact = np.concatenate((force, np.cross(offset, force)))
        load[dofs] += exact - pm.matrix() @ node_d
    return speed**2 * load


def _unit(structure: Structure, node: int, component: str) -> np.ndarray:
    vec = np.zeros(structure.n_dof)
    vec[structure.dofs(node, (component,))[0]] = 1.0
    return vec


def check_pin_angles(structure: Structure, cylinders: tuple[Cylinder, ...]) -> None:
    """Raise ConfigError if a pin node does not lie where the layout puts that crankpin."""
    for cyl in cylinders:
        x, y = structure.coords[structure.node(cyl.pin), :2]
        expected = np.array([-np.sin(cyl.pin_angle), np.cos(cyl.pin_angle)])
        radius = float(np.hypot(x, y))
        if radius == 0.0:
            continue  # a straight test shaft: pins on the axis
        if np.dot([x, y], expected) / radius < np.cos(np.radians(0.5)):
            raise ConfigError(
                "crankshaft.throws",
                f"node set {cyl.pin} lies at {np.degrees(np.arctan2(-x, y)):.2f} deg (from +y "
                f"about +z) but the engine layout puts cylinder {cyl.name}'s pin at "
                f"{np.degrees(cyl.pin_angle):.2f} deg",
            )


def crankshaft_loads(structure: Structure, engine: Engine, speed: float,
                     angles: np.ndarray, pins: CrankpinLoads | None = None) -> LoadHistory:
    """Rotating-frame loads on ``structure``'s nodes over crank angles ``angles`` [rad].

    Columns: ξ and η at every crankpin node set, the centrifugal load (amplitude 1), ξ and η
    at ``pulley`` (if a belt is given) and ``rz`` at ``flywheel`` carrying minus the cycle-
    mean engine torque (if the set exists). ``pins`` reuses computed crankpin loads.
    """
    theta = np.asarray(angles, dtype=float)
    pins = crankpin_loads(engine, speed, theta) if pins is None else pins
    check_pin_angles(structure, pins.cylinders)
    columns, amplitudes, labels = [], [], []
    for name, force in pins.pin_forces().items():
        node = structure.node(name)
        for k, comp in enumerate(("xi", "eta")):
            columns.append(_unit(structure, node, ("ux", "uy")[k]))
            amplitudes.append(force[:, k])
            labels.append(f"{name}.{comp}")
    columns.append(centrifugal_load(structure, speed))
    amplitudes.append(np.ones_like(theta))
    labels.append("centrifugal")
    if engine.belt is not None:
        node = structure.node("pulley")
        belt = to_rotating(theta, np.broadcast_to(engine.belt.vector, (theta.size, 2)))
        for k, comp in enumerate(("xi", "eta")):
            columns.append(_unit(structure, node, ("ux", "uy")[k]))
            amplitudes.append(belt[:, k])
            labels.append(f"pulley.{comp}")
    if "flywheel" in structure.node_sets:
        columns.append(_unit(structure, structure.node("flywheel"), "rz"))
        amplitudes.append(np.full_like(theta, -mean_torque(engine, speed)))
        labels.append("flywheel.rz")
    return LoadHistory(theta, np.stack(columns, axis=1), np.stack(amplitudes, axis=1),
                       tuple(labels))


def mean_torque(engine: Engine, speed: float, n_per_cycle: int = 2880) -> float:
    """Cycle-mean engine torque [N m] (indicated; inertia torque averages out)."""
    theta = np.linspace(0.0, engine.layout.cycle, n_per_cycle, endpoint=False)
    return float(crankpin_loads(engine, speed, theta).total_torque.mean())
