"""Both cores for one run: a fixed window of a real run with two threads against one.

Only the DEM's kernels are threaded (the pressure solve is serial: its grids, 10^4-10^5
cells, are too small for a thread launch per multigrid kernel to pay), so the gain is
bounded by the fluid's share f of the run: 1 / (f + (1 - f) / s) for a DEM speed-up s.
A copy of the run directory is extended by ``--window`` seconds with ``grt resume
--t-end``, with one and with ``--threads`` threads in turn, ``--pairs`` times, at the
config's defaults (``--tolerance``, as in ``run_window.py``); the wall and fluid seconds are
the checkpoints' counters, so start-up is left out.

    python benchmarks/run_threads.py RUN_DIR [--threads 2] [--window 0.001] [--pairs 2]

Cost: the window's simulated time twice per pair. Prints a JSON line last.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from pathlib import Path

from machine import machine_info  # (benchmarks/machine.py)
from run_window import _counters, window  # (benchmarks/run_window.py)


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run_dir", type=Path)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--window", type=float, default=0.001, help="simulated time [s]")
    ap.add_argument("--pairs", type=int, default=2)
    ap.add_argument("--tolerance", default="default", help="pressure_tolerance (both)")
    args = ap.parse_args(argv)
    t0 = _counters(args.run_dir)[0]
    t_end = t0 + args.window
    window(args.run_dir, None, t0 + args.window / 20, args.tolerance, 1)  # numba's cache
    rows = []
    for _ in range(args.pairs):
        for threads in (1, args.threads):
            r = window(args.run_dir, None, t_end, args.tolerance, threads)
            rows.append(r)
            print(
                f"{threads} thread(s): {r['steps']} steps, {r['solves']} solves: "
                f"{r['wall_s']} s (fluid {r['fluid_s']} s, "
                f"{100 * r['fluid_s'] / r['wall_s']:.0f} %)",
                file=sys.stderr,
            )
    one = [r["wall_s"] for r in rows if r["threads"] == 1]
    many = [r["wall_s"] for r in rows if r["threads"] == args.threads]
    ratios = [a / b for a, b in zip(one, many, strict=True)]
    share = statistics.median(r["fluid_s"] / r["wall_s"] for r in rows if r["threads"] == 1)
    dem_one = [r["wall_s"] - r["fluid_s"] for r in rows if r["threads"] == 1]
    dem_many = [r["wall_s"] - r["fluid_s"] for r in rows if r["threads"] == args.threads]
    result = {
        "run": args.run_dir.name,
        "window_s": args.window,
        "threads": args.threads,
        "rows": rows,
        "speedup": round(statistics.median(ratios), 3),
        "speedup_range": [round(min(ratios), 3), round(max(ratios), 3)],
        "fluid_share_one_thread": round(share, 3),
        "outside_fluid_speedup": round(
            statistics.median(a / b for a, b in zip(dem_one, dem_many, strict=True)), 3
        ),
    }
    print(json.dumps({**result, **machine_info(threads=args.threads)}))
    return result


if __name__ == "__main__":
    main()
