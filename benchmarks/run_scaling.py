"""Cost of a coupled air run against its size.

For each N: a cell 400 sqrt(N / 1e5) d wide (400 d at 1e5 grains, the paper's), a pack of N
grains of 140 um polystyrene, twice as tall a cell; ``grt simulate``'s protocol through the
Python API for S steps after the release (pack preparation timed separately). Reported:
particle-steps/s, wall seconds per simulated second (extrapolated from the S steps), the cost
of one fields record and of one checkpoint, and the output share at the default cadence
(a record every 5 ms simulated, a checkpoint every 300 s of wall time), and peak memory.

    python benchmarks/run_scaling.py [--grains 1000 10000 100000] [--steps 2000]

Cost: about 10 minutes with 1e5 grains (building its pack is most of it). Prints a JSON line
last.
"""

from __future__ import annotations

import argparse
import json
import resource
import sys
import tempfile
import time
from pathlib import Path

from machine import machine_info  # (benchmarks/machine.py)


def run(n_grains: int, steps: int, threads: int) -> dict:
    import numba

    from granular_rt.config import load_config
    from granular_rt.simulation import Simulation

    numba.set_num_threads(threads)
    width = 400.0 * (n_grains / 1e5) ** 0.5
    pack = n_grains / (1.03 * width)
    cfg = load_config(
        {
            "domain": {
                "width_d": round(width, 3),
                "height_d": round(2 * pack, 3),
                "pack_height_d": round(pack, 3),
            },
            "numerics": {"threads": threads},
            "run": {"seed": 1},
        }
    )
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        sim = Simulation.start(cfg, Path(tmp) / "run")
        start_s = time.perf_counter() - t0
        sim.coupling.advance(200)  # JIT and the first solves
        dem = sim.dem
        t0 = time.perf_counter()
        s0, sim_t0 = dem.step_count, dem.time
        sim.coupling.advance(steps)
        wall = time.perf_counter() - t0
        sim_t = dem.time - sim_t0
        t0 = time.perf_counter()
        sim.field_writer.schedule.next = 0  # force a record now (record 0 is due at step 0)
        sim.write_records()
        record_s = time.perf_counter() - t0
        sim.checkpoint()
        checkpoint_s = sim.checkpointer.last_seconds
        wall_per_sim_s = wall / sim_t
        out = cfg.output
        share = (
            record_s / (out.field_interval * wall_per_sim_s)
            + checkpoint_s / out.checkpoint_interval
        )
        return {
            "grains": dem.n_grains,
            "width_d": round(width, 1),
            "pressure_cells": sim.coupling.grid.n_cells,
            "analysis_cells": sim.analysis_grid.n_cells,
            "steps": dem.step_count - s0,
            "dt": dem.dt,
            "particle_steps_per_second": round(dem.n_grains * steps / wall),
            "wall_seconds_per_simulated_second": round(wall_per_sim_s, 1),
            "fluid_solves": sim.coupling.n_solves,
            "record_seconds": round(record_s, 4),
            "checkpoint_seconds": round(checkpoint_s, 3),
            "output_share_default_cadence": round(share, 4),
            "start_seconds": round(start_s, 1),
            "peak_rss_mb": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024),
        }


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--grains", type=int, nargs="+", default=[1000, 10000, 100000])
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args(argv)
    rows = []
    for n in args.grains:
        r = run(n, args.steps, args.threads)
        rows.append(r)
        print(
            f"{r['grains']:7d} grains: {r['particle_steps_per_second'] / 1e6:.1f} M "
            f"particle-steps/s, {r['wall_seconds_per_simulated_second']:.0f} s per "
            f"simulated s, record {1e3 * r['record_seconds']:.1f} ms, checkpoint "
            f"{1e3 * r['checkpoint_seconds']:.0f} ms, output share "
            f"{100 * r['output_share_default_cadence']:.2f} %, peak "
            f"{r['peak_rss_mb']} MB",
            file=sys.stderr,
        )
    result = {
        "threads": args.threads,
        "runs": rows,
    }
    print(json.dumps({**result, **machine_info(threads=args.threads)}))
    return result


if __name__ == "__main__":
    main()
