"""Accuracy of the automatic coupling interval against a fluid solve every DEM step.

A 60 d x 60 d closed cell with a 25 d pack (140 um grains; polystyrene in air, glass in a
0.9 mPa s liquid) is released and followed for 0.03 s (air) or 0.06 s (liquid) with the
interval chosen by ``numerics.coupling_max_force_change`` = eps, and with a solve at every
step (the reference). Reported: the grains' mean vertical velocity and the mean height of the
50 lowest grains (the detaching front) at the end, their deviation from the reference, and
the number of solves. This small cell is a stringent case: the gas pressure crosses its pack
in ~70 us (~20 DEM steps), against ~1 ms in the 400 d benchmark cell.

    python benchmarks/coupling_interval.py [--eps 0.003 0.01 0.03]

Cost: about 40 s. Prints a JSON line last.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np


def run(fluid: str, eps: float | None) -> dict:
    from granular_rt.config import load_config
    from granular_rt.coupling import FluidCoupling
    from granular_rt.packing import prepare_pack

    data = {"domain": {"width_d": 60, "height_d": 60, "pack_height_d": 25},
            "run": {"seed": 1},
            "numerics": {"threads": 1, "coupling_max_travel": 0.5}}
    if fluid == "liquid":
        data["fluid"] = {"name": "liquid", "density": 1000.0, "viscosity_mPa_s": 0.9,
                         "compressible": False}
        data["grains"] = {"density": 2500.0}
    if eps is None:
        data["numerics"]["coupling_interval"] = 1
    else:
        data["numerics"]["coupling_max_force_change"] = eps
    cfg = load_config(data)
    dem, _ = prepare_pack(cfg)
    coupling = FluidCoupling.from_config(cfg, dem)
    t0 = time.perf_counter()
    coupling.advance_to(0.03 if fluid == "air" else 0.06)
    lowest = np.sort(dem.pos[:, 1])[:50].mean() / cfg.grains.diameter
    return {"fluid": fluid, "eps": eps, "mean_vy": float(dem.vel[:, 1].mean()),
            "front_d": float(lowest), "solves": coupling.n_solves,
            "steps": dem.step_count, "seconds": round(time.perf_counter() - t0, 2)}


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--eps", type=float, nargs="+", default=[0.003, 0.01, 0.03])
    args = ap.parse_args(argv)
    rows = []
    for fluid in ("air", "liquid"):
        ref = run(fluid, None)
        ref.update(vy_error=0.0, front_error_d=0.0)
        rows.append(ref)
        for eps in args.eps:
            r = run(fluid, eps)
            r["vy_error"] = round(r["mean_vy"] / ref["mean_vy"] - 1.0, 4)
            r["front_error_d"] = round(r["front_d"] - ref["front_d"], 4)
            rows.append(r)
    for r in rows:
        label = "every step" if r["eps"] is None else f"eps {r['eps']:g}"
        print(f"{r['fluid']:6s} {label:11s} mean vy {r['mean_vy']:.6g} m/s "
              f"({100 * r['vy_error']:+.1f} %), front {r['front_d']:.3f} d "
              f"({r['front_error_d']:+.3f} d), {r['solves']} solves / {r['steps']} steps",
              file=sys.stderr)
    result = {"cases": rows}
    print(json.dumps(result))
    return result


if __name__ == "__main__":
    main()
