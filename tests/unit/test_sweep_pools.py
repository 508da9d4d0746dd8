"""Sweep pools: serial, processes and Dask give the same results in case order; failures
carry the case label; physical and closed-form checks of a modal sweep."""

import concurrent.futures as cf
import multiprocessing
import sys

import numpy as np
import pytest
from numpy.testing import assert_allclose

from crankdyn.errors import ConfigError, SolverError
from crankdyn.sweep import combine, run_cases, vary

#: ``modal`` options: 8 modes on bearings; shift_hz = 100 keeps K - sigma M well conditioned
#: (with the default 1 Hz shift the flexible free-free frequencies of this model carry
#: relative errors up to ~1e-5 against a dense eigensolver; measured, see the sweep report).
ON_BEARINGS = {"n": 8, "supports": "bearings", "shift_hz": 100.0}


@pytest.fixture(scope="module")
def block_cases(v6_model):
    stiffness = ["100000 N/mm", "400000 N/mm"]  # seed 000 Fig. 10 value and four times it
    return vary(v6_model, {"block.vertical_stiffness": stiffness,
                           "block.horizontal_stiffness": stiffness}, zip=True)


@pytest.fixture(scope="module")
def executor():
    """One warm spawn worker shared by the tests that need no pool of their own."""
    with cf.ProcessPoolExecutor(max_workers=1,
                                mp_context=multiprocessing.get_context("spawn")) as pool:
        yield pool


@pytest.fixture(scope="module")
def serial_modes(block_cases):
    return run_cases(block_cases, job="modal", **ON_BEARINGS)


def _first_bending(result):
    index = next(i for i, kind in enumerate(result.mode_types) if kind.startswith("bending"))
    return result.frequencies_hz[index]


def failing_job(model, **options):
    """A module-level job (process pools can send it) that fails numerically."""
    raise SolverError("Newton did not converge", angle=12.0, bearing=3, residual=2.5e-3)


def test_serial_and_processes_agree(block_cases, serial_modes):
    seen = []
    parallel = run_cases(block_cases, job="modal", pool="processes", workers=2,
                         progress=lambda done, total: seen.append((done, total)), **ON_BEARINGS)
    assert seen == [(1, 2), (2, 2)]
    for a, b in zip(serial_modes, parallel, strict=True):
        assert a.mode_types == b.mode_types
        flexible = ~a.rigid
        # same code and data; only ARPACK's random start vector differs between processes,
        # so the converged frequencies agree to the eigensolver tolerance (tol=1e-12)
        assert_allclose(b.frequencies_hz[flexible], a.frequencies_hz[flexible], rtol=1e-9)


def test_stiffer_block_raises_first_bending_frequency(block_cases, serial_modes):
    soft, stiff = (_first_bending(r) for r in serial_modes)
    assert block_cases[1].model.block.vertical_stiffness == 4.0e8
    assert block_cases[1].model.block.horizontal_stiffness == 4.0e8
    # stiffer supports raise every frequency (Rayleigh quotient, K grows by a positive
    # semi-definite term); the first bending mode rises clearly, not by round-off
    assert stiff > 1.05 * soft
    vertical = [r.frequencies_hz[r.mode_types.index("bending-vertical")] for r in serial_modes]
    assert vertical[1] > 1.05 * vertical[0]


def test_density_factor_four_halves_free_free_frequencies(v6_model):
    # every mass of the shaft scales by 4: the beam density and all lumped masses/inertias;
    # K is unchanged so omega = sqrt(k/m) halves exactly (K phi = w^2 M phi).
    changes = {
        "crankshaft.material.rho": [7100.0, 4 * 7100.0],
        "crankshaft.nose.pulley.mass": [2.4, 4 * 2.4],
        "crankshaft.nose.pulley.polar_inertia": [0.011, 4 * 0.011],
        "crankshaft.flange.flywheel.mass": [9.0, 4 * 9.0],
        "crankshaft.flange.flywheel.polar_inertia": [0.16, 4 * 0.16],
        "crankshaft.throws[*].counterweights[*].mass": [0.9, 4 * 0.9],
    }
    base, heavy = vary(v6_model, changes, zip=True)
    assert base.model == v6_model  # the first row reproduces the example
    light_modes, heavy_modes = run_cases([base, heavy], job="modal", n=12, shift_hz=100.0)
    flexible = ~light_modes.rigid
    assert flexible.sum() == 6
    # 1e-9: eigensolver tolerance 1e-12 on w^2, well above round-off of the 4x scaling
    assert_allclose(heavy_modes.frequencies_hz[flexible],
                    0.5 * light_modes.frequencies_hz[flexible], rtol=1e-9)
    table = combine([light_modes, heavy_modes], [base, heavy])
    assert table.crankshaft_material_rho.attrs["units"] == "kg/m^3"
    assert table.frequency.attrs["units"] == "Hz"
    assert table.sizes == {"case": 2, "mode": 12, "family": 4}


def test_serial_failure_names_the_case(block_cases):
    with pytest.raises(SolverError, match=r"^case1 \(block\.vertical_stiffness='400000 N/mm', "
                       r"block\.horizontal_stiffness='400000 N/mm'\): Newton did not converge; crank angle 12\.000 deg; bearing 3") as info:
        run_cases(block_cases[::-1], job=failing_job)
    assert info.value.angle == 12.0 and info.value.bearing == 3
    assert isinstance(info.value.__cause__, SolverError)


def test_process_failures_keep_type_message_and_label(block_cases, executor):
    with pytest.raises(ConfigError, match=r"^n: must be >= 1 and < \d+ \(free DOF\), got "
                       r"100000 \[in case0 \(block\.vertical_stiffness='100000 N/mm', .*\)\]"):
        run_cases(block_cases, job="modal", pool="processes", workers=2, n=100000)
    with pytest.raises(SolverError, match=r"^case0 .*: TypeError: .*unexpected keyword "
                       r"argument 'colour'"):
        run_cases(block_cases, job="modal", pool=executor, colour="red")
    with pytest.raises(SolverError, match=r"^case0 .*Newton did not converge; crank angle"):
        run_cases(block_cases, job=failing_job, pool=executor)


def test_warm_executor_can_be_reused(block_cases, serial_modes, executor):
    first = run_cases(block_cases[:1], job="modal", pool=executor, **ON_BEARINGS)
    again = run_cases(block_cases[1:], job="modal", pool=executor, **ON_BEARINGS)
    for got, want in zip(first + again, serial_modes, strict=True):
        assert_allclose(got.frequencies_hz[~want.rigid], want.frequencies_hz[~want.rigid],
                        rtol=1e-9)


def test_bad_pool_arguments(block_cases):
    with pytest.raises(ConfigError, match=r"^pool: must be one of \['serial', 'processes', "
                       r"'dask'\] or an executor, got 'threads'"):
        run_cases(block_cases, job="modal", pool="threads")
    with pytest.raises(ConfigError, match=r"^workers: must be an integer >= 1, got 0"):
        run_cases(block_cases, job="modal", pool="processes", workers=0)
    with pytest.raises(ConfigError, match=r"^address: only for pool = 'dask'"):
        run_cases(block_cases, job="modal", address="tcp://localhost:8786")
    with pytest.raises(ConfigError, match=r"^job: a process or Dask pool needs a module-level"):
        run_cases(block_cases, job=lambda model: None, pool="processes")
    with pytest.raises(ConfigError, match=r"^cases\[1\]: must be a Case or a Model, got str"):
        run_cases([block_cases[0], "v6.toml"], job="modal")
    assert run_cases([], job="modal", pool="processes") == []


def test_missing_dask_says_how_to_install(block_cases, monkeypatch):
    monkeypatch.setitem(sys.modules, "dask", None)
    monkeypatch.setitem(sys.modules, "dask.distributed", None)
    with pytest.raises(ConfigError, match=r"pip install \"crankdyn\[sweep\]\""):
        run_cases(block_cases, job="modal", pool="dask")


def test_dask_pool_matches_serial(block_cases, serial_modes):
    pytest.importorskip("dask.distributed")
    got = run_cases(block_cases, job="modal", pool="dask", workers=2, **ON_BEARINGS)
    for a, b in zip(serial_modes, got, strict=True):
        assert a.mode_types == b.mode_types
        assert_allclose(b.frequencies_hz[~a.rigid], a.frequencies_hz[~a.rigid], rtol=1e-9)
    np.testing.assert_array_equal([r.supports for r in got], ["bearings", "bearings"])


def test_dask_scheduler_address_and_client_as_pool(block_cases, serial_modes):
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        by_address = run_cases(block_cases, job="modal", pool="dask",
                               address=cluster.scheduler_address, **ON_BEARINGS)
        with distributed.Client(cluster) as client:
            by_client = run_cases(block_cases, job="modal", pool=client, **ON_BEARINGS)
            with pytest.raises(ConfigError, match=r"^n: must be >= 1 .*\[in case1 "):
                run_cases(block_cases[1:], job="modal", pool=client, n=100000)
    for got in (by_address, by_client):
        for a, b in zip(serial_modes, got, strict=True):
            assert_allclose(b.frequencies_hz[~a.rigid], a.frequencies_hz[~a.rigid], rtol=1e-9)
