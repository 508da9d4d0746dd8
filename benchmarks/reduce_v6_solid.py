"""Benchmark: mesh + assemble + two-level Ritz reduction of the solid V6 vs scipy eigsh.

Prints one JSON object: DOF, reduced DOF, wall seconds per stage, peak resident memory
(ru_maxrss after each stage), the reduction once cold (first call in the process: compiled
kernels loaded from numba's cache, or compiled on the very first run) and once warm, the
first 20 eigenpairs of the full model by
``scipy.sparse.linalg.eigsh`` (shift-invert) for comparison, and the reduced model's
frequency errors against them. Issue 3 targets: <= 60 s and <= 4 GB on 2 cores, faster than
eigsh.

    OMP_NUM_THREADS=2 python benchmarks/reduce_v6_solid.py [--n1 20] [--n2 20]
        [--mesh-size 0.0168] [--elements-per-circle 12] [--no-eigsh]
        [--supports] [--shifts 900]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import time

os.environ.setdefault("OMP_NUM_THREADS", "2")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "2")

import numpy as np
import scipy.linalg as sla
import scipy.sparse.linalg as spla

import crankdyn as cd
from crankdyn.fe import solid
from crankdyn.fe.crank_geometry import geometry_from_model
from crankdyn.reduction import reduce_structure
from crankdyn.reduction.loads import bearing_points, point_springs


def peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def block_springs(structure, model):
    """The [block] springs, concentrated at the bearing middle points (x horizontal, y
    vertical), as a support stiffness for the reduction and the reference."""
    block = model.block
    springs = {name: {"ux": block.horizontal_stiffness, "uy": block.vertical_stiffness}
               for name in bearing_points(structure) if name.endswith(".middle")}
    return point_springs(structure, springs)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--model", default="examples/v6_engine.toml")
    parser.add_argument("--n1", type=int, default=20)
    parser.add_argument("--n2", type=int, default=20)
    parser.add_argument("--mesh-size", type=float, default=None)
    parser.add_argument("--elements-per-circle", type=int, default=12)
    parser.add_argument("--no-eigsh", action="store_true")
    parser.add_argument("--supports", action="store_true",
                        help="support-aware level 2 on the [block] springs (at the bearing "
                             "middle points); the eigsh reference then has them too")
    parser.add_argument("--shifts", type=float, nargs="*", default=[],
                        help="shift-invert frequencies [Hz] for the level-2 blocks")
    args = parser.parse_args()
    out: dict = {"machine": platform.machine(), "cpus": os.cpu_count(),
                 "omp_threads": os.environ["OMP_NUM_THREADS"], "stages": {}, "peak_mb": {}}
    model = cd.load(args.model)
    geom = geometry_from_model(model)
    h = args.mesh_size or solid.DEFAULT_SIZE_FRACTION * min(j.diameter for j in geom.journals)
    t0 = time.perf_counter()
    points, tets = solid.mesh_geometry(geom, h, args.elements_per_circle)
    t1 = time.perf_counter()
    out["stages"]["mesh_s"], out["peak_mb"]["mesh"] = t1 - t0, peak_mb()
    K, M, coords = solid.assemble_p2(points, tets, geom.material.E, geom.material.nu,
                                     geom.material.rho)
    t2 = time.perf_counter()
    out["stages"]["assemble_s"], out["peak_mb"]["assemble"] = t2 - t1, peak_mb()
    structure = solid.tie_points(K, M, coords, geom, h)
    t3 = time.perf_counter()
    out["stages"]["tie_s"], out["peak_mb"]["tie"] = t3 - t2, peak_mb()
    options = {"supports": block_springs(structure, model) if args.supports else None,
               "shifts": args.shifts}
    out["supports"], out["shifts_hz"] = bool(args.supports), args.shifts
    reduced = reduce_structure(structure, method="ritz2", n_vectors=(args.n1, args.n2),
                               **options)
    t4 = time.perf_counter()
    out["stages"]["reduce_ritz2_s"], out["peak_mb"]["reduce"] = t4 - t3, peak_mb()
    out["stages"]["total_s"] = t4 - t0
    t_w = time.perf_counter()  # warm: compiled kernels loaded, caches filled
    reduce_structure(structure, method="ritz2", n_vectors=(args.n1, args.n2), **options)
    out["stages"]["reduce_ritz2_warm_s"] = time.perf_counter() - t_w
    t_r = time.perf_counter()
    single = reduce_structure(structure, method="ritz", n_vectors=args.n2)
    out["stages"]["reduce_ritz_one_level_s"] = time.perf_counter() - t_r
    out.update(n_tets=int(tets.shape[0]), n_dof=structure.n_dof, reduced_dof=reduced.n_reduced,
               n_vectors=[args.n1, args.n2])
    out["level1"] = {k: v for k, v in reduced.info.items()
                     if k in ("level1_size", "level1_retained", "level1_vectors",
                              "level2_vectors", "n_substructures")}
    S = options["supports"]
    K_red = reduced.stiffness if S is None else reduced.stiffness + reduced.basis.project(S)[0]
    f_red = np.sqrt(np.abs(sla.eigh(K_red, reduced.mass, eigvals_only=True))) / (2 * np.pi)
    if not args.no_eigsh:
        K_full = structure.stiffness if S is None else structure.stiffness + S
        t5 = time.perf_counter()
        w2 = spla.eigsh(K_full, k=20, M=structure.mass, sigma=-1.0e4,
                        return_eigenvectors=False)
        t6 = time.perf_counter()
        f_full = np.sqrt(np.abs(np.sort(w2))) / (2 * np.pi)
        out["eigsh_20_s"], out["peak_mb"]["eigsh"] = t6 - t5, peak_mb()
        out["ratio_reduce_over_eigsh"] = (t4 - t3) / (t6 - t5)
        out["ratio_reduce_warm_over_eigsh"] = out["stages"]["reduce_ritz2_warm_s"] / (t6 - t5)
        r = int(np.sum(f_full < 1.0))  # rigid-body modes (6 free-free, 2 on x-y springs)
        out["f_full_hz"] = np.round(f_full[r:], 2).tolist()
        out["f_reduced_hz"] = np.round(f_red[r:20], 2).tolist()
        out["rel_error"] = np.round(f_red[r:20] / f_full[r:] - 1.0, 5).tolist()
        K_one = single.stiffness if S is None else single.stiffness + single.basis.project(S)[0]
        f_one = np.sqrt(np.abs(sla.eigh(K_one, single.mass, eigvals_only=True))) / (2 * np.pi)
        out["rel_error_one_level"] = np.round(f_one[r:20] / f_full[r:] - 1.0, 5).tolist()
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
