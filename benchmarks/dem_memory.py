"""Memory of a large pack: build a 10^6-grain pack and step it, within 4 GB.

Deposits N grains (Visscher-Bolsterli sedimentation, as the protocol's first stage) in a
box W d wide, builds the DEM (neighbour list, contact history) and steps it with gravity on.
The DEM-settling stage is skipped: it does not change the memory held, only the time.

    python benchmarks/dem_memory.py --grains 1000000 --width 2000 --steps 20

Cost: about a minute. Prints a JSON line last.
"""

from __future__ import annotations

import argparse
import json
import resource
import time

import numpy as np
from machine import machine_info  # (benchmarks/machine.py)


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--grains", type=int, default=1_000_000)
    ap.add_argument("--width", type=float, default=2000.0, help="box width [d]")
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args(argv)

    import numba

    numba.set_num_threads(args.threads)
    from granular_rt.config import load_config
    from granular_rt.model import dem_from_config
    from granular_rt.packing import deposit_pack

    layers = args.grains / (1.03 * args.width)
    cfg = load_config(
        {
            "domain": {
                "width_d": args.width,
                "height_d": 2.5 * layers + 10,
                "pack_height_d": layers,
            },
            "numerics": {"threads": args.threads},
        }
    )
    d = cfg.grains.diameter
    t0 = time.perf_counter()
    pos, diam = deposit_pack(
        np.random.default_rng(0), width=args.width * d, d=d, p=0.1, n_grains=args.grains
    )
    pos[:, 1] = cfg.domain.height_d * d - pos[:, 1]
    deposit_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    dem = dem_from_config(cfg, pos, diam)
    build_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    dem.step(args.steps)
    step_s = time.perf_counter() - t0
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    result = {
        "grains": dem.n_grains,
        "steps": args.steps,
        "threads": args.threads,
        "deposit_seconds": round(deposit_s, 2),
        "dem_build_seconds": round(build_s, 2),
        "step_seconds": round(step_s, 2),
        "particle_steps_per_second": round(dem.n_grains * args.steps / step_s),
        "model_bytes_per_grain": round(dem.memory_bytes() / dem.n_grains, 1),
        "peak_rss_bytes_per_grain": round(peak / dem.n_grains, 1),
        "peak_rss_gb": round(peak / 2**30, 3),
    }
    print(json.dumps({**result, **machine_info(threads=args.threads)}))
    return result


if __name__ == "__main__":
    main()
