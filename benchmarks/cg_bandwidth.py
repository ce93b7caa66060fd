"""The multigrid CG's cost per cell and iteration against what memory bandwidth allows.

One iteration of the preconditioned CG (``fluid/multigrid.py``) streams a fixed set of
arrays: on level 0 the matrix product, two dot products and three vector updates, and on
every level of the V-cycle the sweeps, the residual, the restriction and the prolongation.
Counting each array element read or written once (8 bytes; neighbours reused from cache),
that is

    18 + (10.5 + 12 s) + (11.5 + 12 s) * (cells below level 0 / cells of level 0)

doubles per level-0 cell and iteration for ``s`` sweeps per level (64 at s = 2). The
benchmark times iterations on the pressure benchmark's matrix (a dense pack over a clear gap,
``fluid_solvers.py``), divides these bytes by the time, and compares the rate with a
streaming kernel (a = b + s c, numba) over the same footprint and over one far larger than
the caches (main memory).

    python benchmarks/cg_bandwidth.py [--sizes 100x122 200x126 256x256 512x512] [--sweeps 2]

Cost: about 20 s. Prints a JSON line last.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np
from fluid_solvers import CELL, D, fields  # (benchmarks/fluid_solvers.py)
from machine import machine_info  # (benchmarks/machine.py)
from numba import njit

PCG_DOUBLES = 18.0  # level 0: A p (4 reads, 1 write), p.q, x and r updates (4 + 2), r.z, p


def vcycle_doubles(sweeps: int, coarse: bool) -> float:
    """Doubles streamed per cell of one level by one V-cycle: zeroing x (and b below level
    0), 2 x ``sweeps`` Gauss-Seidel sweeps (b, te, tn, 1/diag, x read, x written), the residual
    (5 reads, 1 write), the restriction (1 read, 1/4 write) and the prolongation (x read and
    written, 1/4 read)."""
    return (2.0 if coarse else 1.0) + 12.0 * sweeps + 6.0 + 1.25 + 2.25


def doubles_per_iteration(level_cells, sweeps: int) -> float:
    """Doubles streamed per level-0 cell and CG iteration."""
    n0 = float(level_cells[0])
    below = float(np.sum(level_cells[1:])) / n0
    return PCG_DOUBLES + vcycle_doubles(sweeps, False) + vcycle_doubles(sweeps, True) * below


@njit(cache=True)
def _triad(a, b, c, s, repeats):
    for _ in range(repeats):
        for i in range(a.size):
            a[i] = b[i] + s * c[i]


def stream_bandwidth(total_bytes: float, min_seconds: float = 0.3) -> float:
    """Bytes per second of a = b + s c over three arrays of ``total_bytes`` together
    (24 bytes per element: two reads and a write)."""
    n = max(int(total_bytes / 24), 1024)
    a, b, c = np.zeros(n), np.ones(n), np.full(n, 2.0)
    _triad(a, b, c, 0.5, 1)
    repeats = 1
    while True:
        t0 = time.perf_counter()
        _triad(a, b, c, 0.5, repeats)
        seconds = time.perf_counter() - t0
        if seconds >= min_seconds:
            return 24.0 * n * repeats / seconds
        repeats *= 2


def cg_iteration_seconds(nx: int, ny: int, sweeps: int, rng) -> tuple[float, object]:
    """Seconds per CG iteration on the benchmark matrix (the difference of two iteration
    counts, so that loading the levels and the start are left out)."""
    from granular_rt.coupling import FluidModel
    from granular_rt.fluid import IncompressibleSolver, PressureGrid
    from granular_rt.fluid.multigrid import SolveFailed

    grid = PressureGrid(nx, ny, CELL, CELL)
    model = FluidModel(viscosity=9e-4, compressible=False, grain_diameter=D)
    n = max(nx, ny)
    phi, vel = fields(n, rng)
    phi = phi.reshape(n, n)[:ny, :nx].ravel()
    vel = vel.reshape(n, n, 2)[:ny, :nx].reshape(-1, 2)
    solver = IncompressibleSolver(grid)
    solver.solve(model.permeability(phi) / model.viscosity, vel)
    mg = solver.linear
    mg.sweeps = sweeps
    mg.rtol = 1e-300  # never converged: runs exactly maxiter iterations
    d, t, b = solver._no_diagonal, solver._t, solver._b.copy()

    def timed(iterations):
        mg.maxiter = iterations
        best = np.inf
        for _ in range(5):
            t0 = time.perf_counter()
            try:
                mg.solve(d, t, b, pin=True, same_matrix=True)
            except SolveFailed:
                pass
            best = min(best, time.perf_counter() - t0)
        return best

    timed(2)
    few, many = 4, 24
    return (timed(many) - timed(few)) / (many - few), mg


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", nargs="+", default=["100x122", "200x126", "256x256", "512x512"])
    ap.add_argument("--sweeps", type=int, default=2)
    args = ap.parse_args(argv)
    rng = np.random.default_rng(0)
    memory = stream_bandwidth(768e6)
    rows = []
    for size in args.sizes:
        nx, ny = (int(v) for v in size.split("x"))
        seconds, mg = cg_iteration_seconds(nx, ny, args.sweeps, rng)
        level_cells = mg.lnx * mg.lny
        doubles = doubles_per_iteration(level_cells, args.sweeps)
        footprint = 8.0 * 12 * level_cells.sum()  # d, full diagonal, its inverse, 2 faces, 7 work
        rate = 8.0 * doubles * level_cells[0] / seconds
        in_cache = stream_bandwidth(footprint)
        row = {
            "cells": int(level_cells[0]),
            "ns_per_cell_iteration": round(1e9 * seconds / level_cells[0], 2),
            "bytes_per_cell_iteration": round(8.0 * doubles, 1),
            "footprint_mb": round(footprint / 1e6, 2),
            "cg_gb_per_s": round(rate / 1e9, 1),
            "stream_same_footprint_gb_per_s": round(in_cache / 1e9, 1),
            "fraction_of_same_footprint": round(rate / in_cache, 2),
            "fraction_of_main_memory": round(rate / memory, 2),
        }
        rows.append(row)
        print(
            f"{size:>8s}: {row['ns_per_cell_iteration']:6.2f} ns per cell and iteration, "
            f"{row['cg_gb_per_s']:5.1f} GB/s of {row['bytes_per_cell_iteration']:.0f} B per cell; "
            f"streaming {row['stream_same_footprint_gb_per_s']:5.1f} GB/s over the same "
            f"{row['footprint_mb']:.1f} MB ({row['fraction_of_same_footprint']:.2f}), "
            f"main memory {memory / 1e9:.1f} GB/s ({row['fraction_of_main_memory']:.2f})",
            file=sys.stderr,
        )
    result = {
        "sweeps": args.sweeps,
        "main_memory_gb_per_s": round(memory / 1e9, 1),
        "sizes": rows,
    }
    print(json.dumps({**result, **machine_info(threads=1)}))
    return result


if __name__ == "__main__":
    main()
