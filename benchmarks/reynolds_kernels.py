"""Per-kernel microbenchmark of the band LU of the Reynolds JFO solver (bearings/reynolds/band_lu).

What it measures: the wall time of one call of each kernel of
:mod:`crankdyn.bearings.reynolds.band_lu` on real V6 JFO matrices (the main bearing of
examples/v6_engine.toml, 21 x 121 grid: n = 2299 unknowns, half-bandwidth k = 38), at the
lowest and the highest cavitated fraction met along a loaded 1-degree-step orbit:

- ``lu_factor``: factor with the fused forward substitution and the row extents (as the
  solver calls it, :func:`cavitation._jfo_factor`);
- ``lu_back_substitute``, ``lu_solve`` (one right-hand side), ``lu_solve_rows`` (8 column
  deltas of cavitation-boundary nodes, as the low-rank update solves them),
  ``lu_solve_transpose`` (4 right-hand sides, two zero on the first half), all with extents;
- the peers: LAPACK ``dgbtrf`` (partial pivoting, the fallback; its Fortran-order input
  as :func:`cavitation._jfo_factor` passes it) on the same matrix and ``dpbtrf`` (banded
  Cholesky) on the SPD stand-in that benchmarks/v6_cycle.py uses as its floor
  (``_shared.floor_band``, Fortran order: the factorisation alone, no f2py copy), with
  ``lu_factor``'s time as a ratio to each.

The matrices are captured from :meth:`Solver.solve` itself (the factorisation entry
``cavitation._jfo_factor`` is wrapped while the orbit runs), so they are the ones the solver
factorises. Each figure is the median of ``--calls`` calls (inputs restored outside the
timed region, rotating over 16 copies), repeated ``--repeats`` times: the JSON gives the
median, min and max of the repeat medians [ms]. One core (BLAS threads set to 1 before
numpy loads). ``--compare FILE`` also times ``lu_factor`` of another copy of band_lu.py
(e.g. the previous version), interleaved with the current one, for before/after figures
on a shared machine; the largest difference of its factor from the current one is given.

    python benchmarks/reynolds_kernels.py [--calls 200] [--repeats 5] [--compare OLD.py]
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # one core, before numpy loads BLAS

import argparse  # noqa: E402
import importlib.util  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from _shared import floor_band  # noqa: E402
from scipy.linalg import lapack  # noqa: E402

from crankdyn.bearings import (  # noqa: E402
    CircumferentialGroove,
    JournalBearing,
    JournalState,
    Oil,
    reynolds,
)
from crankdyn.bearings.reynolds import band_lu, cavitation, kernels, lowrank  # noqa: E402

C, L = 25e-6, 0.02  # V6 main bearing: clearance [m], length [m]
BEARING = JournalBearing(
    radius=0.03365, length=L, clearance=C,
    grooves=(CircumferentialGroove(z=0.0, width=0.003, pressure=3e5, arc=(0.0, math.pi)),),
)
OIL = Oil(viscosity=0.008, pressure_viscosity=1.5e-8)
OMEGA = 4500 * 2 * math.pi / 60  # 4500 rpm [rad/s]
DT = math.radians(1.0) / OMEGA  # 1 degree steps
GRID = (21, 121)
COPIES = 16


def _orbit_state(step: int) -> JournalState:
    """Loaded, tilted, moving journal: eccentricity ratio 0.45-0.85 along the orbit."""
    def pos(t):
        eps, ang = 0.65 + 0.2 * math.sin(3 * t), -0.5 * math.pi + 0.8 * math.sin(t)
        return np.array([eps * C * math.cos(ang), eps * C * math.sin(ang)])

    t = OMEGA * step * DT
    x, v = pos(t), (pos(t + 1e-6) - pos(t - 1e-6)) / 2e-6 * OMEGA
    tilt = np.array([0.1, -0.05]) * C / L * math.cos(t)
    return JournalState(ex=x[0], ey=x[1], sx=tilt[0], sy=tilt[1], vx=v[0], vy=v[1],
                        omega_journal=OMEGA)


def capture_matrices(steps: int = 48) -> list[dict]:
    """JFO systems factorised along the orbit's transient steps: band, rhs, 8 column
    deltas; those of the lowest and highest cavitated count."""
    captured = []
    factor = cavitation._jfo_factor

    def spy(fields, pos, cav_g, rhs):
        captured.append((fields, cav_g.copy(), rhs.copy()))
        return factor(fields, pos, cav_g, rhs)

    solver = reynolds.get_solver(BEARING, OIL, GRID, "jfo")
    cavitation._jfo_factor = spy
    try:
        prev = solver.solve(_orbit_state(0))
        captured.clear()  # the steady start: no fill storage, not a transient system
        for step in range(1, steps + 1):
            prev = solver.solve(_orbit_state(step), previous=prev, dt=DT)
    finally:
        cavitation._jfo_factor = factor
    counts = [int(cav.sum()) for _, cav, _ in captured]
    out = []
    for pick in (int(np.argmin(counts)), int(np.argmax(counts))):
        fields, cav, rhs = captured[pick]
        band = kernels.assemble_jfo(*fields.assembly_args(cav))
        edge = (cav != np.roll(cav, 1, axis=1)) & ~fields.fixed
        edge[[0, -1]] = False
        ii, jj = np.nonzero(edge)
        sel = np.random.default_rng(pick).choice(ii.size, min(8, ii.size), replace=False)
        d, start = lowrank.column_deltas(*fields.stencil_args(), ii[sel], jj[sel],
                                         ~cav[ii[sel], jj[sel]], fields.n)
        out.append({"cavitated_nodes": counts[pick], "band": band, "rhs": rhs, "k": fields.k,
                    "deltas": d, "start": start})
    return out


def _median_ms(call, restore, calls: int) -> float:
    times = []
    for i in range(calls):
        args = restore(i % COPIES)
        t0 = time.perf_counter()
        call(*args)
        times.append(time.perf_counter() - t0)
    return 1e3 * float(np.median(times))


def _restorer(*sources):
    """Rotating copies of ``sources``; ``restore(i)`` rewrites copy i from them."""
    pools = [[np.copy(s, order="K") for _ in range(COPIES)] for s in sources]  # keep F order

    def restore(i):
        for pool, s in zip(pools, sources, strict=True):
            pool[i][...] = s
        return tuple(pool[i] for pool in pools)
    return restore


def kernel_calls(mat: dict, module) -> dict:
    """name -> (call, restore) for the kernels of ``module`` on one matrix."""
    band, rhs, k, n = mat["band"], mat["rhs"], mat["k"], mat["band"].shape[0]
    lu, y, ext = band.copy(), rhs.copy(), np.empty((3, n), dtype=np.int64)
    assert module.lu_factor(lu, k, y, ext) == -1
    g = np.random.default_rng(1).standard_normal((4, n))
    g[2:, : n // 2] = 0.0
    start, ab = mat["start"], np.asfortranarray(band_lu.to_gbtrf(band, k).T)
    return {
        "lu_factor": (lambda a, b, e: module.lu_factor(a, k, b, e),
                      _restorer(band, rhs, ext)),
        "lu_back_substitute": (lambda x: module.lu_back_substitute(lu, k, x, ext),
                               _restorer(y)),
        "lu_solve": (lambda x: module.lu_solve(lu, k, x, ext), _restorer(rhs)),
        "lu_solve_rows_8": (lambda x: module.lu_solve_rows(lu, k, x, start, ext),
                            _restorer(mat["deltas"])),
        "lu_solve_transpose_4": (lambda x: module.lu_solve_transpose(lu, k, x, ext),
                                 _restorer(g)),
        "lapack_dgbtrf": (lambda a: lapack.dgbtrf(a, k, k, overwrite_ab=1), _restorer(ab)),
        "lapack_dpbtrf_floor": (lambda a: lapack.dpbtrf(a, lower=1, overwrite_ab=1),
                                _restorer(floor_band(GRID))),
    }


def _load(path: str):
    spec = importlib.util.spec_from_file_location("band_lu_compare", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # numba's cache of its kernels refers to it by name
    spec.loader.exec_module(module)
    return module


def _summary(values: list[float]) -> dict:
    return {"median_ms": round(float(np.median(values)), 4), "min_ms": round(min(values), 4),
            "max_ms": round(max(values), 4)}


def run(calls: int, repeats: int, compare: str | None) -> dict:
    other = _load(compare) if compare else None
    out = {"n": None, "k": None, "calls": calls, "repeats": repeats, "matrices": {}}
    for mat in capture_matrices():
        n, k = mat["band"].shape[0], mat["k"]
        out["n"], out["k"] = n, k
        jobs = kernel_calls(mat, band_lu)
        if other is not None:
            ext = np.empty((3, n), dtype=np.int64)
            jobs["lu_factor_compare"] = (lambda a, b, e, k=k: other.lu_factor(a, k, b, e),
                                         _restorer(mat["band"], mat["rhs"], ext))
        samples = {name: [] for name in jobs}
        for _ in range(repeats):
            for name, (call, restore) in jobs.items():
                call(*restore(0))  # compile / warm
                samples[name].append(_median_ms(call, restore, calls))
        res = {"cavitated_nodes": mat["cavitated_nodes"]}
        res.update({name: _summary(v) for name, v in samples.items()})
        fac = res["lu_factor"]["median_ms"]
        res["lu_factor_over_dgbtrf"] = round(fac / res["lapack_dgbtrf"]["median_ms"], 3)
        res["lu_factor_over_dpbtrf_floor"] = round(
            fac / res["lapack_dpbtrf_floor"]["median_ms"], 3)
        if other is not None:
            res["lu_factor_over_compare"] = round(fac / res["lu_factor_compare"]["median_ms"], 3)
            a, b = mat["band"].copy(), mat["band"].copy()
            ya, yb = mat["rhs"].copy(), mat["rhs"].copy()
            band_lu.lu_factor(a, k, ya, np.empty((3, n), dtype=np.int64))
            other.lu_factor(b, k, yb, np.empty((3, n), dtype=np.int64))
            res["compare_factor_max_rel_diff"] = float(np.abs(a - b).max() / np.abs(b).max())
            res["compare_rhs_max_rel_diff"] = float(np.abs(ya - yb).max() / np.abs(yb).max())
        out["matrices"][f"cavitated_{mat['cavitated_nodes']}"] = res
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=200)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--compare", default=None, help="another band_lu.py to time beside")
    args = parser.parse_args()
    print(json.dumps(run(args.calls, args.repeats, args.compare), indent=1))


if __name__ == "__main__":
    main()
