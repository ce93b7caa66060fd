"""Both cores for one run: a fixed window of a real run with two threads against one.

The DEM's kernels, the fluid's deposition and gather and the multigrid's smoother on its
large levels are threaded; the rest of the pressure solve (the coarse levels, the
transfers, the residuals) is serial. A copy of the run directory is extended by
``--window`` seconds with ``grt resume --t-end``, with one and with ``--threads`` threads in
turn, ``--pairs`` times, in the run's own config; the wall and fluid seconds are the
checkpoints' counters, so start-up is left out.

    python benchmarks/run_threads.py RUN_DIR [--threads 2] [--window 0.001] [--pairs 2]

Projection to more threads: each part (the fluid's, the rest) is given the serial fraction
e that Amdahl's law needs for the speed-up measured on T threads (Karp and Flatt:
e = (1/S - 1/T) / (1 - 1/T)), and the window's time on n threads is the sum of the parts'
T_1 (e + (1 - e) / n). It assumes the cores scale as the threads do (no shared-bandwidth
ceiling), so it bounds what more cores can give from above.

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


def serial_fraction(speedup: float, threads: int) -> float:
    """Karp-Flatt: Amdahl's serial fraction for a measured speed-up on ``threads``."""
    return (1.0 / speedup - 1.0 / threads) / (1.0 - 1.0 / threads)


def projected_speedup(
    fluid_one: float, rest_one: float, e_fluid: float, e_rest: float, n: int
) -> float:
    """Amdahl per part: the window's one-thread time over its projected time on n threads."""
    t_n = fluid_one * (e_fluid + (1 - e_fluid) / n) + rest_one * (e_rest + (1 - e_rest) / n)
    return (fluid_one + rest_one) / t_n


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run_dir", type=Path)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--window", type=float, default=0.001, help="simulated time [s]")
    ap.add_argument("--pairs", type=int, default=2)
    args = ap.parse_args(argv)
    t0 = _counters(args.run_dir)[0]
    t_end = t0 + args.window
    window(args.run_dir, None, t0 + args.window / 20, 1)  # numba's cache
    rows = []
    for _ in range(args.pairs):
        for threads in (1, args.threads):
            r = window(args.run_dir, None, t_end, threads)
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
    fluid_one = statistics.median(r["fluid_s"] for r in rows if r["threads"] == 1)
    fluid_many = statistics.median(r["fluid_s"] for r in rows if r["threads"] == args.threads)
    rest_one, rest_many = statistics.median(dem_one), statistics.median(dem_many)
    e_fluid = min(max(serial_fraction(fluid_one / fluid_many, args.threads), 0.0), 1.0)
    e_rest = min(max(serial_fraction(rest_one / rest_many, args.threads), 0.0), 1.0)
    result["fluid_speedup"] = round(fluid_one / fluid_many, 3)
    result["serial_fraction"] = {"fluid": round(e_fluid, 3), "rest": round(e_rest, 3)}
    result["projected_speedup"] = {
        n: round(projected_speedup(fluid_one, rest_one, e_fluid, e_rest, n), 2)
        for n in (args.threads, 4, 8, 16)
    }
    print(json.dumps({**result, **machine_info(threads=args.threads)}))
    return result


if __name__ == "__main__":
    main()
