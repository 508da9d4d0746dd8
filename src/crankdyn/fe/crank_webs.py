"""Calibrated web beams of the beam crankshaft (:mod:`crankdyn.fe.crankshaft`).

The web of a throw is two beams on the same nodes (a stiff massless one with the root-zone
factor of :func:`~crankdyn.fe.crank_geometry.web_plate_factor`, an inert one with the true
rectangle's mass), half-disc end masses, massless journal / pin stubs into the web's
mid-plane and, where the journal and pin sections overlap, a rigidly offset overlap beam
along z. The calibration and its accuracy against the solid model are described in the
docstring of :mod:`crankdyn.fe.crankshaft`.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np
import scipy.sparse as sp

from crankdyn.fe import beam
from crankdyn.fe.crank_geometry import CrankGeometry, ThrowGeometry, web_plate_factor
from crankdyn.fe.lumped import PointMass, rigid_offset
from crankdyn.fe.sections import Material, Section, circle_overlap

if TYPE_CHECKING:
    from crankdyn.fe.crankshaft import _Mesh

__all__ = ["STUB_FLEXIBLE", "OffsetBeam", "add_overlap", "add_stub", "add_web", "half_disc",
           "massless", "offset_beam_stiffness"]

_EZ = np.array([0.0, 0.0, 1.0])


#: Fraction of a journal / pin stub inside a web (face to mid-plane) that is flexible.
STUB_FLEXIBLE = 0.5


def massless(material: Material) -> Material:
    return Material(E=material.E, G=material.G, rho=1e-12 * material.rho)


def add_stub(mesh: _Mesh, face: int, mid: int, section: Section, material: Material) -> None:
    """Massless stub from a face node into the web's mid-plane node: the journal's / pin's
    section over the outer ``STUB_FLEXIBLE`` of the way, a rigid link over the rest."""
    a, b = mesh.coords[face], mesh.coords[mid]
    points = np.array([a, a + STUB_FLEXIBLE * (b - a)])
    mesh.links.append(OffsetBeam((face, mid), points, section, massless(material),
                                 np.array([1.0, 0.0, 0.0]), "stub"))


def half_disc(node: int, rho: float, width: float, thickness: float, outward: np.ndarray,
               name: str) -> PointMass:
    """Half-disc web end beyond a web beam end, CG 4R/(3 pi) outward (module docstring)."""
    radius = width / 2
    mass = rho * thickness * math.pi * radius**2 / 2
    c = 4 * radius / (3 * math.pi)
    tangent = np.cross(_EZ, outward)
    in_plane = mass * (radius**2 / 4 + thickness**2 / 12)
    inertia = (in_plane * np.outer(outward, outward)
               + (in_plane - mass * c**2) * np.outer(tangent, tangent)
               + mass * (radius**2 / 2 - c**2) * np.outer(_EZ, _EZ))
    return PointMass(node, mass, tuple(c * outward), inertia, name=name)


def add_web(mesh: _Mesh, axis_node: int, pin_point: np.ndarray, throw: ThrowGeometry,
         thickness: float, geom: CrankGeometry, label: str, journal_diameter: float) -> int:
    """Radial web from an axis node to a new node at ``pin_point``; returns the pin node."""
    f = geom.web_stiffness_factor
    stiff = Material(E=f * geom.material.E, G=f * geom.material.G, rho=1e-12 * geom.material.rho)
    inert = Material(E=1e-9 * geom.material.E, G=1e-9 * geom.material.G, rho=geom.material.rho)
    section = beam.rectangular(thickness, throw.web_width)  # b along local y = z (thickness)
    k = web_plate_factor(throw.radius, journal_diameter, throw.pin_diameter)
    plate = replace(section, Iz=k * section.Iz, J=k * section.J)  # Iz: out of the web plane
    nodes = mesh.line(axis_node, pin_point, geom.elements_per_web, plate, f"web.{label}",
                      stiff, ref=_EZ)
    for a, b in itertools.pairwise(nodes):
        mesh.element(a, b, section, f"web.{label}.mass", inert, ref=_EZ)
    radial = (pin_point - mesh.coords[axis_node]) / throw.radius
    rho = geom.material.rho
    mesh.masses.append(half_disc(axis_node, rho, throw.web_width, thickness, -radial,
                                  f"web.{label}.journal_end"))
    mesh.masses.append(half_disc(nodes[-1], rho, throw.web_width, thickness, radial,
                                  f"web.{label}.pin_end"))
    return nodes[-1]


@dataclass(frozen=True)
class OffsetBeam:
    """A massless beam element between ``points`` whose ends are rigidly offset from
    ``nodes`` (u_end = u_node + theta_node x (point - node))."""

    nodes: tuple[int, int]
    points: np.ndarray
    section: Section
    material: Material
    ref: np.ndarray
    kind: str


def add_overlap(mesh: _Mesh, geom: CrankGeometry, throw: ThrowGeometry, journal_diameter: float,
             direction: np.ndarray, a: int, b: int, label: str) -> None:
    """Overlap beam along z through a web, where the journal and pin sections overlap."""
    lens = circle_overlap(journal_diameter / 2, throw.pin_diameter / 2, throw.radius)
    if lens is None:
        return
    f = geom.web_stiffness_factor
    material = Material(E=f * geom.material.E, G=f * geom.material.G, rho=geom.material.rho)
    centre = lens.centroid * np.asarray(direction)
    points = np.array([np.r_[centre, mesh.coords[a][2]], np.r_[centre, mesh.coords[b][2]]])
    radial = np.r_[direction, 0.0]
    mesh.links.append(OffsetBeam((a, b), points, lens.section(), material, radial,
                                 f"overlap.{label}"))


def offset_beam_stiffness(links: tuple[OffsetBeam, ...], coords: np.ndarray,
                          n_dof: int) -> sp.csr_matrix:
    """Global stiffness of the offset beams (6 DOF per node, node-major)."""
    rows, cols, vals = [], [], []
    for link in links:
        rot, length = beam.element_frame(link.points[0], link.points[1], link.ref)
        k, _ = beam.element_matrices(link.section, link.material, length)
        T = np.kron(np.eye(4), rot)
        offset = sp.block_diag([rigid_offset(link.points[end] - coords[node])
                                for end, node in enumerate(link.nodes)]).toarray()
        k_nodes = offset.T @ (T.T @ k @ T) @ offset
        dofs = np.concatenate([6 * n + np.arange(6) for n in link.nodes])
        rows.append(np.repeat(dofs, 12))
        cols.append(np.tile(dofs, 12))
        vals.append(k_nodes.ravel())
    if not rows:
        return sp.csr_matrix((n_dof, n_dof))
    K = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                      shape=(n_dof, n_dof))
    return ((K + K.T) * 0.5).tocsr()
