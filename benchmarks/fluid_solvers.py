"""Cost of one pressure solve of each fluid solver.

The porosity field is the coupled runs' situation: a dense random pack (Phi ~ 0.36, from a
2D solid fraction 0.82 +- 0.03 per cell) over a clear gap (Phi = 0.99), so that the
permeability contrast is ~1e4 (d = 140 um, carman_kozeny_stokes). The grains in the lower
half of the pack fall with random velocities, which drives the flow. A "warm" solve is one
in a sequence, as in a run: the porosity and velocities change a little between solves, the
previous pressure is the initial guess, and the multigrid hierarchy of an earlier matrix
preconditions the new one. The first (cold) solve, which builds the hierarchy, is reported
separately.

    python benchmarks/fluid_solvers.py [--sizes 64 128 256 512] [--solves 10] [--method pyamg]
        [--threads 2] [--threaded-cells N]

``--threads`` gives numba that many threads (the multigrid smooths the levels of at least
``--threaded-cells`` cells on all of them; default: ``multigrid.THREADED_CELLS``).

Cost: about 30 s. Prints a JSON line last: seconds per warm solve and per unknown.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time

import numpy as np
from machine import machine_info  # (benchmarks/machine.py)

D = 140e-6
CELL = 2 * D


def fields(n, rng):
    """(porosity, velocity) on an n x n grid: pack in the upper 60 %, clear gap below."""
    from granular_rt.fluid import porosity_from_area_fraction

    s2 = np.zeros((n, n))
    top = int(0.4 * n)
    s2[top:] = np.clip(0.82 + 0.03 * rng.standard_normal((n - top, n)), 0.0, 0.9)
    vel = np.zeros((n, n, 2))
    falling = slice(top, top + (n - top) // 2)
    vel[falling, :, 1] = -0.1 * (1 + 0.2 * rng.standard_normal(vel[falling, :, 1].shape))
    vel[falling, :, 0] = 0.02 * rng.standard_normal(vel[falling, :, 0].shape)
    return porosity_from_area_fraction(s2.ravel()), vel.reshape(-1, 2)


def time_solver(kind, n, n_solves, rng, method="multigrid"):
    from granular_rt.coupling import FluidModel
    from granular_rt.fluid import CompressibleSolver, IncompressibleSolver, PressureGrid

    grid = PressureGrid(n, n, CELL, CELL)
    model = FluidModel(
        viscosity=1.8e-5 if kind == "compressible" else 9e-4,
        compressible=kind == "compressible",
        grain_diameter=D,
    )
    phi, vel = fields(n, rng)
    k = model.permeability(phi) / model.viscosity
    if kind == "compressible":
        solver = CompressibleSolver(grid, phi, method=method)
    else:
        solver = IncompressibleSolver(grid, method=method)
    times, iterations = [], []
    for _ in range(n_solves + 1):
        # a little motion between solves: porosity and velocities drift by ~1 %
        phi_new = np.clip(phi * (1 + 0.002 * rng.standard_normal(phi.size)), 0.05, 0.99)
        vel_new = vel * (1 + 0.01 * rng.standard_normal(vel.shape))
        k_new = model.permeability(phi_new) / model.viscosity
        t0 = time.perf_counter()
        if kind == "compressible":
            solver.step(1e-5, phi_new, 0.5 * (k + k_new), 0.5 * (vel + vel_new))
        else:
            solver.solve(k_new, vel_new)
        times.append(time.perf_counter() - t0)
        iterations.append(solver.linear.iterations)
        phi, vel, k = phi_new, vel_new, k_new
    warm = statistics.median(times[1:])
    return {
        "cells": n * n,
        "cold_seconds": round(times[0], 5),
        "seconds": round(warm, 5),
        "ns_per_unknown": round(1e9 * warm / (n * n), 1),
        "iterations": statistics.median(iterations[1:]),
        "kappa_contrast": float(f"{k.max() / k.min():.3g}"),
    }


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[64, 128, 256, 512])
    ap.add_argument("--solves", type=int, default=10)
    ap.add_argument(
        "--method",
        default="multigrid",
        choices=["multigrid", "pyamg"],
        help="linear solver (pyamg: the library alternative, for comparison)",
    )
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--threaded-cells", type=int, default=None, help="smoother's threshold")
    args = ap.parse_args(argv)
    import numba

    from granular_rt.fluid import multigrid

    numba.set_num_threads(args.threads)
    if args.threaded_cells is not None:
        multigrid.THREADED_CELLS = args.threaded_cells
    rng = np.random.default_rng(0)
    time_solver("incompressible", 16, 2, rng, args.method)  # JIT compilation
    time_solver("compressible", 16, 2, rng, args.method)
    result = {
        "method": args.method,
        "threaded_cells": multigrid.THREADED_CELLS,
    }
    for kind in ("incompressible", "compressible"):
        rows = [time_solver(kind, n, args.solves, rng, args.method) for n in args.sizes]
        for r in rows:
            print(
                f"{kind:15s} {r['cells']:7d} cells: warm {1e3 * r['seconds']:8.2f} ms "
                f"({r['ns_per_unknown']:6.1f} ns/unknown, {r['iterations']} it), cold "
                f"{1e3 * r['cold_seconds']:8.2f} ms",
                file=sys.stderr,
            )
        per = [r["ns_per_unknown"] for r in rows]
        result[kind] = {"sizes": rows, "per_unknown_ratio_max_min": round(max(per) / min(per), 2)}
    print(json.dumps({**result, **machine_info(threads=args.threads)}))
    return result


if __name__ == "__main__":
    main()
