"""Share of the fluid in a coupled step.

The DEM benchmark's standard case (benchmarks/dem_throughput.py: a closed box 400 d wide, a
settled pack of N grains of 140 um over free space, e = 0.5, mu_c = 0.5), now with the pore
fluid at the default coupling interval: air (compressible) and a liquid of 0.9 mPa s
(incompressible, fluid density 1000 kg/m3 and glass grains 2500 kg/m3, as in the paper's
liquid runs). The pack falls for S DEM steps after the release; the fluid's share is the
wall time spent depositing, solving and interpolating over the total.

    python benchmarks/coupled_share.py --grains 40000 --steps 2000 [--start-time 0.02]
        [--cache benchmarks/out]

Cost: a few minutes (building a 40,000-grain pack, cached with --cache). Prints a JSON line
last.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from dem_throughput import WIDTH_D, build_pack, standard_config  # noqa: E402
from machine import machine_info  # (benchmarks/machine.py)


def run_case(
    fluid: str,
    n_grains: int,
    steps: int,
    threads: int,
    cache,
    warmup: int,
    start_time: float = 0.0,
    predictor: str | None = None,
    force_change: float | None = None,
):
    from granular_rt.config import load_config
    from granular_rt.model import coupling_from_config, dem_from_config

    pos, diam, _ = build_pack(n_grains, cache)
    base = standard_config(n_grains, threads)
    overrides = {
        "air": {
            "fluid": {"name": "air", "density": 1.2, "viscosity_mPa_s": 0.018, "compressible": True}
        },
        "liquid": {
            "fluid": {
                "name": "liquid",
                "density": 1000.0,
                "viscosity_mPa_s": 0.9,
                "compressible": False,
            },
            "grains": {"density": 2500.0},
        },
    }[fluid]
    from granular_rt.config import config_to_dict

    data = config_to_dict(base)
    for section, values in overrides.items():
        data[section].update(values)
    if predictor is not None:
        data["numerics"]["coupling_predictor"] = predictor
    if force_change is not None:
        data["numerics"]["coupling_max_force_change"] = force_change
    cfg = load_config(data)
    dem = dem_from_config(cfg, pos, diam)
    coupling = coupling_from_config(cfg, dem)
    coupling.advance(warmup)  # JIT compilation and the first solves
    coupling.advance_to(start_time)  # later in the fall the grains are faster
    t_fluid0, solves0 = coupling.solver_time, coupling.n_solves
    t0 = time.perf_counter()
    coupling.advance(steps)
    total = time.perf_counter() - t0
    fluid_s = coupling.solver_time - t_fluid0
    solves = coupling.n_solves - solves0
    g = coupling.grid
    return {
        "fluid": fluid,
        "grains": dem.n_grains,
        "steps": steps,
        "predictor": coupling.predictor.mode,
        "max_force_change": coupling.controller.max_force_change,
        "start_time": round(dem.time - steps * dem.dt, 6),
        "dt": dem.dt,
        "max_speed": round(float(np.abs(dem.vel).max()), 4),
        "pressure_cells": g.n_cells,
        "grid": f"{g.nx}x{g.ny}",
        "solves": solves,
        "mean_interval": round(steps / max(solves, 1), 1),
        "interval_reason": coupling.interval_reason,
        "seconds": round(total, 3),
        "fluid_seconds": round(fluid_s, 3),
        "fluid_share": round(fluid_s / total, 3),
        "ms_per_solve": round(1e3 * fluid_s / max(solves, 1), 2),
        "particle_steps_per_second": round(dem.n_grains * steps / total),
    }


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--grains", type=int, default=40000)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--warmup", type=int, default=200)
    ap.add_argument("--cache", type=Path, default=None, help="folder to keep built packs in")
    ap.add_argument(
        "--start-time",
        type=float,
        default=0.0,
        help="simulated time [s] after the release at which timing starts",
    )
    ap.add_argument("--fluids", nargs="+", default=["air", "liquid"], choices=["air", "liquid"])
    ap.add_argument(
        "--predictor",
        choices=["hold", "trend"],
        default=None,
        help="numerics.coupling_predictor (default: the config's)",
    )
    ap.add_argument(
        "--force-change",
        type=float,
        default=None,
        help="numerics.coupling_max_force_change (default: by fluid)",
    )
    args = ap.parse_args(argv)
    import numba

    numba.set_num_threads(args.threads)
    rows = [
        run_case(
            f,
            args.grains,
            args.steps,
            args.threads,
            args.cache,
            args.warmup,
            args.start_time,
            args.predictor,
            args.force_change,
        )
        for f in args.fluids
    ]
    for r in rows:
        print(
            f"{r['fluid']:7s} ({r['predictor']}, eps {r['max_force_change']:g}) "
            f"{r['grains']} grains, grid {r['grid']}, from t = "
            f"{r['start_time']:.4f} s (max speed {r['max_speed']} m/s): fluid share "
            f"{100 * r['fluid_share']:.1f} % ({r['solves']} solves, mean interval "
            f"{r['mean_interval']}, {r['ms_per_solve']} ms each)",
            file=sys.stderr,
        )
    result = {
        "width_d": WIDTH_D,
        "threads": args.threads,
        "cases": rows,
    }
    print(json.dumps({**result, **machine_info(threads=args.threads)}))
    return result


if __name__ == "__main__":
    main()
