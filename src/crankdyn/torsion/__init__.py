"""Torsional vibration: lumped models, absorbers, engine orders (seed 002, CRANKSYM §7.1)."""

from crankdyn.torsion.absorbers import (
    add_cpva,
    add_dva,
    add_tmd,
    add_viscous_damper,
    den_hartog_optimum,
    houdaille_optimum,
    lock_ring,
    tune_dva_to_order,
)
from crankdyn.torsion.analysis import antiresonances, count_resonances
from crankdyn.torsion.build import BuiltTorsion, build_torsional_model
from crankdyn.torsion.compare import compare_absorbers
from crankdyn.torsion.condense import lumped_chain, section_stiffness, throw_inertia
from crankdyn.torsion.model import DampedModes, TorsionalModel
from crankdyn.torsion.orders import (
    Campbell,
    OrderExcitation,
    campbell,
    even_firing_delays,
    order_response,
    waterfall,
)
from crankdyn.torsion.rubber import RubberAbsorber, add_rubber_absorber, rubber_response
from crankdyn.torsion.study import WaterfallStudy, engine_waterfalls

__all__ = [
    "BuiltTorsion", "Campbell", "DampedModes", "OrderExcitation", "RubberAbsorber",
    "TorsionalModel", "WaterfallStudy", "add_cpva", "add_dva", "add_rubber_absorber", "add_tmd",
    "add_viscous_damper", "antiresonances", "build_torsional_model", "campbell",
    "compare_absorbers", "count_resonances", "den_hartog_optimum", "engine_waterfalls",
    "even_firing_delays", "houdaille_optimum", "lock_ring", "lumped_chain", "order_response",
    "rubber_response", "section_stiffness", "throw_inertia", "tune_dva_to_order", "waterfall",
]
