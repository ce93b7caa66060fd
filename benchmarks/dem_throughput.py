"""DEM throughput on the standard case.

A closed box 400 d wide, a dense pack of N grains (d = 140 um, polystyrene, in air) settled
against its top wall by the experiment's protocol, free space below; gravity on, e = 0.5,
mu_c = 0.5; the pack then falls for S steps. Pack building and JIT compilation are timed
separately and excluded from the throughput.

    python benchmarks/dem_throughput.py --grains 40000 --steps 2000 --threads 1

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


def standard_config(
    n_grains: int, threads: int, skin: float | None = None, plate_friction: float = 0.0
):
    """The benchmark's configuration: pack height from N at the pack's density (with the
    plates' friction mu_p if given: the cost of a Hele-Shaw cell's plates)."""
    from granular_rt.config import load_config

    pack_height_d = n_grains / (WIDTH_D * 1.03)  # random disk packs: ~1.03 grains per d^2
    return load_config(
        {
            "domain": {
                "width_d": WIDTH_D,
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


def build_pack(n_grains: int, cache: Path | None):
    """Positions and diameters of the settled standard pack (cached as .npz if asked)."""
    from granular_rt.packing import contact_law_from_config, prepare_pack

    # the pack depends on the contact law (its settled overlaps): keep one per stiffness
    k_n = contact_law_from_config(standard_config(n_grains, 1))[0].k_n
    path = cache / f"pack_{n_grains}_kn{k_n:.4g}.npz" if cache else None
    if path is not None and path.exists():
        data = np.load(path)
        return data["pos"], data["diameter"], 0.0
    t0 = time.perf_counter()
    dem, _ = prepare_pack(standard_config(n_grains, 1), n_grains=n_grains)
    seconds = time.perf_counter() - t0
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".tmp.npz")
        np.savez(tmp, pos=dem.pos, diameter=dem.diameter)
        tmp.replace(path)
    return dem.pos.copy(), dem.diameter.copy(), seconds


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
    args = ap.parse_args(argv)

    import numba

    numba.set_num_threads(args.threads)
    from granular_rt.packing import dem_from_config

    pos, diam, build_s = build_pack(args.grains, args.cache)
    cfg = standard_config(args.grains, args.threads, args.skin, args.plate_friction)
    t0 = time.perf_counter()
    dem = dem_from_config(cfg, pos, diam)
    dem.step(5)  # JIT compilation (cached on disk after the first run) and first list build
    jit_s = time.perf_counter() - t0
    rebuilds0 = dem.n_rebuilds
    t0 = time.perf_counter()
    dem.step(args.steps)
    seconds = time.perf_counter() - t0
    result = {
        "grains": dem.n_grains,
        "steps": args.steps,
        "threads": args.threads,
        "seconds": round(seconds, 4),
        "particle_steps_per_second": round(dem.n_grains * args.steps / seconds),
        "build_seconds": round(build_s, 2),
        "jit_and_setup_seconds": round(jit_s, 2),
        "rebuilds": dem.n_rebuilds - rebuilds0,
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
