"""The public ``reynolds.solve(..., deformation=)`` reuses one Solver per deformation content."""

from __future__ import annotations

import numpy as np
import pytest

from crankdyn.bearings import JournalBearing, JournalState, Oil, reynolds
from crankdyn.bearings.reynolds import api
from crankdyn.bearings.reynolds.solve import Solver
from crankdyn.errors import BearingError

OIL = Oil(viscosity=0.05)
BRG = JournalBearing(radius=0.05, length=0.04, clearance=5e-5)
GRID = (11, 60)
ST = JournalState(ex=0.0, ey=-3e-5, omega_journal=100.0)


def bump(scale: float = 1.0) -> np.ndarray:
    beta = np.linspace(0.0, 2.0 * np.pi, GRID[1], endpoint=False)
    return scale * 2e-6 * np.tile(1.0 + np.cos(beta), (GRID[0], 1))


@pytest.fixture
def built(monkeypatch):
    """Count the Solvers the api module builds (empty caches, restored afterwards)."""
    count = []
    monkeypatch.setattr(api, "_CACHE", type(api._CACHE)())
    monkeypatch.setattr(api, "_DEFORMED_CACHE", type(api._DEFORMED_CACHE)())

    class Counting(Solver):
        def __init__(self, *args, **kwargs):
            count.append(args)
            super().__init__(*args, **kwargs)

    monkeypatch.setattr(api, "Solver", Counting)
    return count


def test_equal_deformations_share_one_solver(built):
    first = reynolds.solve(BRG, OIL, ST, grid=GRID, cavitation="reynolds", deformation=bump())
    again = reynolds.solve(BRG, OIL, ST, grid=GRID, cavitation="reynolds",
                           deformation=bump().copy())  # equal content, another object
    assert len(built) == 1
    np.testing.assert_array_equal(again.pressure, first.pressure)
    other = reynolds.solve(BRG, OIL, ST, grid=GRID, cavitation="reynolds",
                           deformation=bump(1.5))
    assert len(built) == 2
    assert not np.allclose(other.pressure, first.pressure)
    # the cached solver gives what a fresh one gives
    fresh = Solver(BRG, OIL, GRID, "reynolds", bump()).solve(ST)
    np.testing.assert_array_equal(fresh.pressure, first.pressure)


def test_changing_the_callers_array_does_not_alter_the_cached_solver(built):
    delta = bump()
    first = reynolds.solve(BRG, OIL, ST, grid=GRID, cavitation="reynolds", deformation=delta)
    delta *= 2.0  # in place: a different content, so a different key
    doubled = reynolds.solve(BRG, OIL, ST, grid=GRID, cavitation="reynolds", deformation=delta)
    np.testing.assert_allclose(doubled.film - first.film, bump(), rtol=1e-12, atol=1e-18)
    back = reynolds.solve(BRG, OIL, ST, grid=GRID, cavitation="reynolds", deformation=bump())
    assert len(built) == 2  # the first solver came back from the cache, unchanged
    np.testing.assert_array_equal(back.pressure, first.pressure)


def test_deformed_cache_is_bounded_and_keeps_the_undeformed_solvers(built):
    plain = api.get_solver(BRG, OIL, GRID, "reynolds")
    for k in range(api._DEFORMED_CACHE_SIZE + 3):
        api.get_solver(BRG, OIL, GRID, "reynolds", bump(1.0 + k))
    assert len(api._DEFORMED_CACHE) == api._DEFORMED_CACHE_SIZE
    assert api.get_solver(BRG, OIL, GRID, "reynolds") is plain


def test_bad_deformation_is_rejected_and_not_cached(built):
    with pytest.raises(BearingError, match=r"deformation: must be finite, shape \(11, 60\)"):
        reynolds.solve(BRG, OIL, ST, grid=GRID, cavitation="reynolds",
                       deformation=np.zeros((11, 59)))
    assert len(api._DEFORMED_CACHE) == 0
