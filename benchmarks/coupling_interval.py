"""Accuracy of the automatic coupling interval against a fluid solve every DEM step.

A 60 d x 60 d closed cell with a 25 d pack (140 um grains; polystyrene in air, glass in a
0.9 mPa s liquid) is released and followed for 0.03 s (air) or 0.06 s (liquid), once with a
solve at every step (the reference) and once per setting of the automatic interval:
``numerics.coupling_max_force_change`` = eps (grain travel unbound) or
``numerics.coupling_max_travel`` = travel (eps at its default). Reported at the end: the
grains' mean vertical velocity and the mean height of the 50 lowest grains (the detaching
front), their deviation from the reference of the same seed (same pack), and the number of
solves. The runs are chaotic, so one seed's deviation is partly noise: over several seeds
the mean paired deviation and its standard error separate a bias from that noise.

This small cell is a stringent case: the gas pressure crosses its pack in ~70 us (~20 DEM
steps), against ~1 ms in the 400 d benchmark cell.

    python benchmarks/coupling_interval.py [--eps 0.003 0.01 0.03] [--travel 0.02 0.05]
        [--seeds 1 2 3] [--predictor trend] [--tolerance 1e-8 ...]

Cost: about 15 s per seed and setting. Prints a JSON line last.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time

import numpy as np
from machine import machine_info  # (benchmarks/machine.py)


def run(
    fluid: str,
    seed: int,
    eps: float | None = None,
    travel: float | None = None,
    every_step: bool = False,
    predictor: str = "hold",
    tolerance: float | None = None,
) -> dict:
    from granular_rt.config import load_config
    from granular_rt.model import coupling_from_config
    from granular_rt.packing import prepare_pack

    numerics = {
        "threads": 1,
        "coupling_max_travel": 0.5 if travel is None else travel,
        "coupling_predictor": predictor,
        # the reference solves to 1e-8; the others at the given or the default tolerance
        "pressure_tolerance": 1e-8 if every_step else tolerance,
    }
    data = {
        "domain": {"width_d": 60, "height_d": 60, "pack_height_d": 25},
        "run": {"seed": seed},
        "numerics": numerics,
    }
    if fluid == "liquid":
        data["fluid"] = {
            "name": "liquid",
            "density": 1000.0,
            "viscosity_mPa_s": 0.9,
            "compressible": False,
        }
        data["grains"] = {"density": 2500.0}
    if every_step:
        numerics["coupling_interval"] = 1
    elif eps is not None:
        numerics["coupling_max_force_change"] = eps
    cfg = load_config(data)
    dem, _ = prepare_pack(cfg)
    coupling = coupling_from_config(cfg, dem)
    t0 = time.perf_counter()
    coupling.advance_to(0.03 if fluid == "air" else 0.06)
    lowest = np.sort(dem.pos[:, 1])[:50].mean() / cfg.grains.diameter
    return {
        "fluid": fluid,
        "seed": seed,
        "eps": eps,
        "travel": travel,
        "predictor": predictor,
        "tolerance": coupling.rtol,
        "mean_vy": float(dem.vel[:, 1].mean()),
        "front_d": float(lowest),
        "solves": coupling.n_solves,
        "steps": dem.step_count,
        "seconds": round(time.perf_counter() - t0, 2),
    }


def _mean_se(values):
    m = statistics.fmean(values)
    se = statistics.stdev(values) / len(values) ** 0.5 if len(values) > 1 else float("nan")
    return round(m, 5), round(se, 5)


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument(
        "--eps",
        type=float,
        nargs="*",
        default=[0.003, 0.01, 0.03],
        help="force-change bounds to test (grain travel unbound)",
    )
    ap.add_argument(
        "--travel",
        type=float,
        nargs="*",
        default=[],
        help="grain-travel bounds [d] to test (eps at its default)",
    )
    ap.add_argument("--seeds", type=int, nargs="+", default=[1])
    ap.add_argument("--fluids", nargs="+", default=["air", "liquid"], choices=["air", "liquid"])
    ap.add_argument(
        "--predictor",
        nargs="+",
        default=["hold"],
        choices=["hold", "trend"],
        help="seepage force between solves (numerics.coupling_predictor)",
    )
    ap.add_argument(
        "--tolerance",
        type=lambda v: None if v == "default" else float(v),
        nargs="+",
        default=[None],
        help="pressure solves' relative residual (numerics.pressure_tolerance; default: "
        "the config's rule, also named 'default'; the reference always solves to 1e-8)",
    )
    args = ap.parse_args(argv)
    settings = [
        {**s, "predictor": p, **({} if tol is None else {"tolerance": tol})}
        for p in args.predictor
        for tol in args.tolerance
        for s in ([{"eps": e} for e in args.eps] + [{"travel": t} for t in args.travel])
    ]
    runs, summary = [], []
    for fluid in args.fluids:
        refs = {s: run(fluid, s, every_step=True) for s in args.seeds}
        runs += refs.values()
        for setting in settings:
            mine = [run(fluid, s, **setting) for s in args.seeds]
            runs += mine
            vy = [m["mean_vy"] / refs[m["seed"]]["mean_vy"] - 1.0 for m in mine]
            front = [m["front_d"] - refs[m["seed"]]["front_d"] for m in mine]
            solves = [m["solves"] / refs[m["seed"]]["solves"] for m in mine]
            row = {
                "fluid": fluid,
                **setting,
                "seeds": len(mine),
                "vy_error": _mean_se(vy),
                "front_error_d": _mean_se(front),
                "solves_per_step": round(statistics.fmean(solves), 4),
            }
            summary.append(row)
            label = ", ".join(
                f"{k} {v:g}" if isinstance(v, float) else f"{k} {v}" for k, v in setting.items()
            )
            print(
                f"{fluid:6s} {label:20s} mean vy {100 * row['vy_error'][0]:+.1f} +- "
                f"{100 * row['vy_error'][1]:.1f} %, front {row['front_error_d'][0]:+.3f} +- "
                f"{row['front_error_d'][1]:.3f} d, {row['solves_per_step']:.4f} solves per "
                f"step ({len(mine)} seeds)",
                file=sys.stderr,
            )
    result = {"summary": summary, "runs": runs}
    print(json.dumps({**result, **machine_info(threads=1)}))
    return result


if __name__ == "__main__":
    main()
