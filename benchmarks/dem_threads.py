"""Two threads against one on the DEM's standard case (target: >= 1.8x at N = 40,000).

Runs ``benchmarks/dem_throughput.py`` with one thread and with ``--threads T`` in turn,
each in a fresh process as a run would start, ``--pairs P`` times, and reports the median
throughputs and the median and range of the per-pair ratio (the machine's speed drifts
from run to run; a pair measured back to back shares the drift).

Each round also runs T one-thread processes at once and adds up their throughputs: what
the machine gives T independent single-thread runs of the same problem (cores sharing
caches and memory). Threads cannot do better than that; the ratio of the two is the
parallel efficiency of the code itself.

    python benchmarks/dem_threads.py --grains 40000 --steps 2000 --threads 2 --pairs 5
        [--case resting]

Cost: ~10 s per pair at 40,000 grains once the pack is built (cached in benchmarks/out/).
Prints a JSON line last.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
from machine import machine_info  # (benchmarks/machine.py)

HERE = Path(__file__).resolve().parent


CASE = ["--case", "falling"]  # the standard case's variant (set from --case)


def _command(grains: int, steps: int, threads: int, cache: Path) -> list[str]:
    return [
        sys.executable,
        str(HERE / "dem_throughput.py"),
        "--grains",
        str(grains),
        "--steps",
        str(steps),
        "--threads",
        str(threads),
        "--cache",
        str(cache),
        *CASE,
    ]


def _throughput(stdout: str) -> float:
    return float(json.loads(stdout.strip().splitlines()[-1])["particle_steps_per_second"])


def throughput(grains: int, steps: int, threads: int, cache: Path) -> float:
    """Particle-steps per second of one dem_throughput run in its own process."""
    out = subprocess.run(
        _command(grains, steps, threads, cache), capture_output=True, text=True, check=True
    ).stdout
    return _throughput(out)


def side_by_side(grains: int, steps: int, copies: int, cache: Path) -> float:
    """Summed particle-steps per second of ``copies`` one-thread runs started together."""
    procs = [
        subprocess.Popen(_command(grains, steps, 1, cache), stdout=subprocess.PIPE, text=True)
        for _ in range(copies)
    ]
    outs = [p.communicate()[0] for p in procs]
    if any(p.returncode for p in procs):
        raise RuntimeError("a side-by-side run failed")
    return sum(_throughput(out) for out in outs)


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--grains", type=int, default=40000)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--pairs", type=int, default=5)
    ap.add_argument("--cache", type=Path, default=HERE / "out")
    ap.add_argument("--case", choices=("falling", "resting"), default="falling")
    args = ap.parse_args(argv)
    if args.pairs < 1 or args.threads < 2:
        ap.error("--pairs must be >= 1 and --threads >= 2")
    CASE[1] = args.case
    throughput(args.grains, args.steps, 1, args.cache)  # builds and caches the pack
    one, many, apart = [], [], []
    for _ in range(args.pairs):
        one.append(throughput(args.grains, args.steps, 1, args.cache))
        many.append(throughput(args.grains, args.steps, args.threads, args.cache))
        apart.append(side_by_side(args.grains, args.steps, args.threads, args.cache))
    ratios = [b / a for a, b in zip(one, many, strict=True)]
    ceiling = [c / a for a, c in zip(one, apart, strict=True)]
    result = {
        "case": args.case,
        "grains": args.grains,
        "steps": args.steps,
        "threads": args.threads,
        "pairs": args.pairs,
        "one_thread_particle_steps_per_second": round(float(np.median(one))),
        "threads_particle_steps_per_second": round(float(np.median(many))),
        "speedup": round(float(np.median(ratios)), 2),
        "speedup_range": [round(min(ratios), 2), round(max(ratios), 2)],
        "side_by_side_particle_steps_per_second": round(float(np.median(apart))),
        "side_by_side_over_one_thread": round(float(np.median(ceiling)), 2),
        "side_by_side_range": [round(min(ceiling), 2), round(max(ceiling), 2)],
        "parallel_efficiency": round(float(np.median(many) / np.median(apart)), 3),
        "one_thread_all": [round(x) for x in one],
        "threads_all": [round(x) for x in many],
        "side_by_side_all": [round(x) for x in apart],
    }
    print(json.dumps({**result, **machine_info(threads=args.threads)}))
    return result


if __name__ == "__main__":
    main()
