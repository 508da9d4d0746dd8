"""CRANKSYM §7.1-style study: pulley waterfall of an in-line engine with a rubber tuned
absorber, and with its ring locked to the hub, from plain per-throw arrays.

The lead's ``examples/l5_engine.toml`` supplies the arrays (throw inertias from
:func:`crankdyn.torsion.condense.throw_inertia`, section stiffnesses from the FE crankshaft
or :func:`crankdyn.torsion.condense.section_stiffness`) and the order torques
(``crankdyn.engine.harmonics`` or given amplitudes).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from crankdyn.torsion.absorbers import lock_ring
from crankdyn.torsion.condense import lumped_chain
from crankdyn.torsion.model import TorsionalModel
from crankdyn.torsion.orders import OrderExcitation, even_firing_delays, waterfall
from crankdyn.torsion.rubber import add_rubber_absorber, rubber_response


@dataclass(frozen=True)
class WaterfallStudy:
    """Waterfalls [rad, single amplitude] at the pulley, shape (n_speeds, n_orders)."""

    speeds: np.ndarray  # rad/s
    orders: np.ndarray
    with_absorber: np.ndarray
    ring_locked: np.ndarray
    model: TorsionalModel  # with the absorber ring (last inertia)
    locked_model: TorsionalModel

    @property
    def speeds_rpm(self) -> np.ndarray:
        return self.speeds * 60.0 / (2.0 * math.pi)


def engine_waterfalls(inertias: Sequence[float], stiffnesses: Sequence[float], *,
                      hub: int, ring_inertia: float, tuning_frequency: float,
                      loss_factor: float, cylinder_nodes: Sequence[int],
                      firing_order: Sequence[int], orders: Sequence[float],
                      amplitudes: np.ndarray, phases: np.ndarray | None = None,
                      speeds: np.ndarray, response_node: int | None = None,
                      softening: float = 0.0, loss_factor_large: float | None = None,
                      amplitude_ref: float = math.radians(0.1),
                      ground_stiffness: float | None = None,
                      modal_damping: float | None = None,
                      section_dampers: Sequence[float] | None = None) -> WaterfallStudy:
    """Pulley waterfall with the tuned rubber absorber (describing function) and with the
    ring locked to the hub (CRANKSYM §7.1, Figs. 5-8).

    ``inertias`` nose to flywheel (``hub`` = the absorber hub / pulley inertia), ``stiffnesses``
    between consecutive ones; ``tuning_frequency`` [rad/s]; ``amplitudes`` [N m] per order (and
    cylinder); ``speeds`` [rad/s]; ``response_node`` defaults to the ring (the pulley).
    """
    base = lumped_chain(inertias, stiffnesses, ground_stiffness=ground_stiffness,
                        modal_damping=modal_damping, dampers=section_dampers)
    model, rubber = add_rubber_absorber(base, hub, ring_inertia, tuning_frequency, loss_factor,
                                        softening=softening, loss_factor_large=loss_factor_large,
                                        amplitude_ref=amplitude_ref)
    exc = OrderExcitation(orders=np.asarray(orders), amplitudes=np.asarray(amplitudes),
                          phases=phases, nodes=tuple(cylinder_nodes),
                          angles=even_firing_delays(firing_order))
    ring = model.n_inertias - 1
    node = ring if response_node is None else int(response_node)

    def solver(m, omegas, torques, speed):
        return rubber_response(m, rubber, omegas, torques, speed=speed)[0]

    wf = waterfall(model, exc, speeds, node, solver=solver)
    locked = lock_ring(model, hub, ring)
    wf_locked = waterfall(locked, exc, speeds, hub if node == ring else node)
    return WaterfallStudy(speeds=np.asarray(speeds, dtype=float), orders=exc.orders,
                          with_absorber=wf, ring_locked=wf_locked, model=model,
                          locked_model=locked)
