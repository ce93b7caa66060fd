"""DEM throughput on the standard case.

A closed box 400 d wide, a dense pack of N grains (d = 140 um, polystyrene, in air) settled
against its top wall by the experiment's protocol, free space below; gravity on, e = 0.5,
mu_c = 0.5. Two cases (``--case``):

- ``falling``: gravity turned down, the pack falls for S steps and opens (0.01-0.02
  contacts per grain after a few hundred steps): the neighbour sweep and the kick-drift.
- ``resting``: gravity left pointing at the lid, the pack stays pressed against it with
  its contact network (~2.2 contacts per grain), as a run's pack is before it detaches:
  the contact law at every listed pair. This is the cost of an experiment-sized run.

Pack building and JIT compilation are timed separately and excluded from the throughput.
``--copies K`` sets K copies of the settled N-grain pack side by side under the lid, 1 d
apart, in a box K (W + 1) - 1 d wide (the same column weight, so the same stiffness): large
packs (10^6 grains) at the cost of settling N, and wide ones, whose grains' partners lie
far apart in memory. ``--order`` renumbers the grains before the run: ``rows`` (the
engine's own locality order, row by row of neighbour cells), ``hilbert`` (along a Hilbert
curve over 2 d cells) or ``random`` (the worst case); the engine keeps the order it is given
until its partners drift apart.

    python benchmarks/dem_throughput.py --grains 40000 --steps 2000 --threads 1 [--case resting]

Cost: building a 40,000-grain pack takes about 1-2 minutes (cached with --cache DIR); the
steps run at about 20 million particle-steps/s per core. Prints a JSON line last.
"""

from __future__ import annotations

import argparse
import json
import resource
import sys
import time
from pathlib import Path

import numpy as np
from machine import machine_info  # (benchmarks/machine.py)

WIDTH_D = 400.0
CASES = ("falling", "resting")
#: gravity's sign along y in each case (the pack is settled against the lid, at the top)
GRAVITY_SIGN = {"falling": -1.0, "resting": 1.0}


def standard_config(
    n_grains: int,
    threads: int,
    skin: float | None = None,
    plate_friction: float = 0.0,
    width_d: float = WIDTH_D,
):
    """The benchmark's configuration: pack height from N at the pack's density in a box
    ``width_d`` wide (with the plates' friction mu_p if given: the cost of a Hele-Shaw
    cell's plates)."""
    from granular_rt.config import load_config

    pack_height_d = n_grains / (width_d * 1.03)  # random disk packs: ~1.03 grains per d^2
    return load_config(
        {
            "domain": {
                "width_d": width_d,
                "height_d": 2.5 * pack_height_d + 10,
                "pack_height_d": pack_height_d,
            },
            # k_n from the pack's weight alone, as the standard case defines it (the impact
            # criterion would make the contacts ~30x stiffer here)
            "contact": {"restitution": 0.5, "friction": 0.5, "impact_speed": 0.0},
            "numerics": {"threads": threads, **({"skin": skin} if skin else {})},
            "packing": {"settle_tolerance": 1e-6},
            **({"plates": {"friction": plate_friction}} if plate_friction else {}),
            "run": {"seed": 1},
        }
    )


def build_pack(n_grains: int, cache: Path | None, width_d: float = WIDTH_D):
    """Positions and diameters of the settled standard pack (cached as .npz if asked)."""
    from granular_rt.model import derive
    from granular_rt.packing import prepare_pack

    cfg = standard_config(n_grains, 1, width_d=width_d)
    # the pack depends on the contact law (its settled overlaps): keep one per stiffness
    k_n = derive(cfg).normal_stiffness
    wide = "" if width_d == WIDTH_D else f"_w{width_d:g}"
    path = cache / f"pack_{n_grains}{wide}_kn{k_n:.4g}.npz" if cache else None
    if path is not None and path.exists():
        data = np.load(path)
        return data["pos"], data["diameter"], 0.0
    t0 = time.perf_counter()
    dem, _ = prepare_pack(cfg, n_grains=n_grains)
    seconds = time.perf_counter() - t0
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".tmp.npz")
        np.savez(tmp, pos=dem.pos, diameter=dem.diameter)
        tmp.replace(path)
    return dem.pos.copy(), dem.diameter.copy(), seconds


def side_by_side(pos, diam, copies: int, width_d: float, d: float):
    """``copies`` copies of the settled pack (of a box ``width_d`` wide, nominal diameter
    ``d`` [m]) side by side, 1 d apart, and the width of their box [d]."""
    shifts = (width_d + 1.0) * d * np.arange(copies)
    tiles = [pos + np.array([s, 0.0]) for s in shifts]
    return np.concatenate(tiles), np.tile(diam, copies), copies * (width_d + 1.0) - 1.0


ORDERS = ("as-built", "rows", "hilbert", "random")


def hilbert_index(ix: np.ndarray, iy: np.ndarray, bits: int) -> np.ndarray:
    """Index along the Hilbert curve of the 2^bits x 2^bits grid of cell (ix, iy)."""
    n = 1 << bits
    x, y = ix.astype(np.int64).copy(), iy.astype(np.int64).copy()
    key = np.zeros_like(x)
    s = n >> 1
    while s > 0:
        rx = (x & s) > 0
        ry = (y & s) > 0
        key += s * s * ((3 * rx) ^ ry)
        flip = ~ry & rx
        x[flip], y[flip] = n - 1 - x[flip], n - 1 - y[flip]
        swap = ~ry
        x[swap], y[swap] = y[swap], x[swap]
        s >>= 1
    return key


def grain_order(pos: np.ndarray, order: str, d: float, seed: int = 0) -> np.ndarray:
    """The permutation that puts the grains in ``order`` (see the module's docstring)."""
    if order == "as-built":
        return np.arange(len(pos))
    if order == "random":
        return np.random.default_rng(seed).permutation(len(pos))
    if order == "rows":
        from granular_rt.dem.neighbors import locality_order

        cell = 1.3 * d
        lo = pos.min(axis=0)
        ncx, ncy = (np.ptp(pos, axis=0) // cell + 1).astype(int)
        return locality_order(pos - lo, ncx, ncy, cell, cell)
    cells = ((pos - pos.min(axis=0)) // (2.0 * d)).astype(np.int64)
    bits = int(np.ceil(np.log2(cells.max() + 1)))
    return np.argsort(hilbert_index(cells[:, 0], cells[:, 1], bits), kind="stable")


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--grains", type=int, default=40000)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--cache", type=Path, default=None, help="folder to keep built packs in")
    ap.add_argument("--skin", type=float, default=None, help="Verlet skin [d] (default: config)")
    ap.add_argument(
        "--plate-friction", type=float, default=0.0, help="plates' friction mu_p (0: none)"
    )
    ap.add_argument("--case", choices=CASES, default="falling")
    ap.add_argument("--width", type=float, default=WIDTH_D, help="box width [d]")
    ap.add_argument("--copies", type=int, default=1, help="copies of the pack, side by side")
    ap.add_argument("--order", choices=ORDERS, default="as-built", help="grains' memory order")
    args = ap.parse_args(argv)
    if args.copies < 1:
        ap.error(f"--copies {args.copies}: at least 1")

    import numba

    numba.set_num_threads(args.threads)
    from granular_rt.model import dem_from_config

    pos, diam, build_s = build_pack(args.grains, args.cache, args.width)
    width_d = args.width
    if args.copies > 1:
        d = standard_config(args.grains, 1).grains.diameter
        pos, diam, width_d = side_by_side(pos, diam, args.copies, args.width, d)
    n_total = args.grains * args.copies
    cfg = standard_config(n_total, args.threads, args.skin, args.plate_friction, width_d)
    if args.copies > 1:  # the copies' lid where the pack's was (the heights differ by ~0.1 d)
        lid = standard_config(args.grains, 1, width_d=args.width).domain.height_d
        pos[:, 1] += (cfg.domain.height_d - lid) * cfg.grains.diameter
    perm = grain_order(pos, args.order, cfg.grains.diameter)
    pos, diam = np.ascontiguousarray(pos[perm]), np.ascontiguousarray(diam[perm])
    t0 = time.perf_counter()
    dem = dem_from_config(cfg, pos, diam, gravity_sign=GRAVITY_SIGN[args.case])
    dem.step(5)  # JIT compilation (cached on disk after the first run) and first list build
    jit_s = time.perf_counter() - t0
    rebuilds0 = dem.n_rebuilds
    t0 = time.perf_counter()
    dem.step(args.steps)
    seconds = time.perf_counter() - t0
    result = {
        "case": args.case,
        "grains": dem.n_grains,
        "width_d": width_d,
        "copies": args.copies,
        "order": args.order,
        "steps": args.steps,
        "threads": args.threads,
        "seconds": round(seconds, 4),
        "particle_steps_per_second": round(dem.n_grains * args.steps / seconds),
        "build_seconds": round(build_s, 2),
        "jit_and_setup_seconds": round(jit_s, 2),
        "rebuilds": dem.n_rebuilds - rebuilds0,
        "sorts": dem.n_sorts,
        "partner_index_gap": int(dem.lag),
        "pairs_per_grain": round(dem.nbr_j.size / dem.n_grains, 3),
        "contacts_per_grain": round(2 * dem.contact_count() / dem.n_grains, 3),
        "model_bytes_per_grain": round(dem.memory_bytes() / dem.n_grains, 1),
        "peak_rss_mb": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1),
        "dt": dem.dt,
        "skin_d": cfg.numerics.skin,
        "plate_friction": args.plate_friction,
    }
    print(json.dumps({**result, **machine_info(threads=args.threads)}))
    sys.stdout.flush()
    return result


if __name__ == "__main__":
    main()
