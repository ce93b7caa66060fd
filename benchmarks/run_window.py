"""A fixed window of a real run, from its checkpoint: this code against a baseline checkout.

A copy of the run directory (a finished run, or one at a checkpoint, running or not) is extended by
``--window`` seconds of simulated time with ``grt resume --t-end``, once with the code in
``--baseline`` (a checkout's ``src``, e.g. a ``git worktree`` of the commit to compare with)
and once with this one, interleaved ``--pairs`` times. The wall and fluid seconds of the
window are the differences of the checkpoints' cumulative counters, so start-up,
JIT loading and file handling are left out (a short window of each code first fills its
numba cache). Each code runs the run's own config (a resume refuses any other: to compare
settings, make runs with them).

    python benchmarks/run_window.py RUN_DIR --baseline /tmp/base/src --window 0.002
        [--pairs 2] [--baseline-run BASE_RUN_DIR] [--threads T]

``--baseline-run`` gives the baseline its own run of the same cell (the same seed, made with
the baseline's code and defaults, e.g. another stiffness), extended from its own checkpoint
by the same window: a comparison of the two codes as each runs by default. ``--threads``
sets both codes' thread count (default: the runs' own).

Cost: the window's simulated time twice per pair. Prints a JSON line last.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

import yaml
from machine import machine_info  # (benchmarks/machine.py)


def _counters(run_dir: Path) -> tuple[float, int, int, float, float]:
    """(time [s], DEM steps, fluid solves, wall [s], fluid [s]) of the run's checkpoint (of
    any format: the baseline's may be older)."""
    import numpy as np

    with np.load(run_dir / "checkpoint.npz", allow_pickle=False) as z:
        meta = json.loads(str(z["meta"]))
    dem, coupling = meta["scalars"]["dem"], meta["scalars"]["coupling"]
    return (
        dem["time"],
        dem["step_count"],
        coupling["n_solves"],
        meta["wall_time"],
        coupling["solver_time"],
    )


def window(run_dir: Path, src: Path | None, t_end: float, threads: int | None = None) -> dict:
    """Extend a copy of run_dir to t_end with the code in src (None: this checkout) and
    ``threads``, if given (a key a resume may take changed)."""
    with tempfile.TemporaryDirectory(prefix="run_window_") as tmp:
        copy = Path(tmp) / run_dir.name
        shutil.copytree(run_dir, copy)
        if threads is not None:
            cfg_path = copy / "config.yaml"
            text = cfg_path.read_text()
            first = text.splitlines(keepends=True)[0] if text.startswith("#") else ""
            cfg = yaml.safe_load(text)
            cfg.setdefault("numerics", {})["threads"] = int(threads)
            cfg_path.write_text(first + yaml.safe_dump(cfg, sort_keys=False))
        before = _counters(copy)
        env = dict(os.environ)
        here = Path(__file__).resolve().parents[1] / "src"
        env["PYTHONPATH"] = str(src if src is not None else here)
        cmd = [sys.executable, "-m", "granular_rt.cli", "resume", str(copy), "--t-end"]
        subprocess.run([*cmd, repr(t_end), "-q"], env=env, check=True, stdout=subprocess.DEVNULL)
        after = _counters(copy)
    return {
        "code": "baseline" if src is not None else "this",
        "threads": threads,
        "t": [before[0], after[0]],
        "steps": after[1] - before[1],
        "solves": after[2] - before[2],
        "wall_s": round(after[3] - before[3], 2),
        "fluid_s": round(after[4] - before[4], 2),
    }


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run_dir", type=Path)
    ap.add_argument("--baseline", type=Path, required=True, help="the baseline's src folder")
    ap.add_argument("--window", type=float, default=0.002, help="simulated time [s]")
    ap.add_argument("--pairs", type=int, default=1)
    ap.add_argument("--baseline-run", type=Path, default=None, help="the baseline's own run")
    ap.add_argument("--threads", type=int, default=None, help="threads of both codes")
    args = ap.parse_args(argv)
    runs = {args.baseline: args.baseline_run or args.run_dir, None: args.run_dir}
    starts = {src: _counters(run)[0] for src, run in runs.items()}
    for src, run in runs.items():  # numba compiles into each checkout's cache
        window(run, src, starts[src] + args.window / 20, args.threads)
    rows = []
    for _ in range(args.pairs):
        for src, run in runs.items():
            t_end = starts[src] + args.window
            rows.append(window(run, src, t_end, args.threads))
            r = rows[-1]
            print(
                f"{r['code']:8s} {r['steps']} steps, {r['solves']} solves: {r['wall_s']} s "
                f"(fluid {r['fluid_s']} s, {100 * r['fluid_s'] / r['wall_s']:.0f} %)",
                file=sys.stderr,
            )
    base = [r["wall_s"] for r in rows if r["code"] == "baseline"]
    this = [r["wall_s"] for r in rows if r["code"] == "this"]
    ratios = [b / t for b, t in zip(base, this, strict=True)]
    result = {
        "run": args.run_dir.name,
        "baseline_run": str(runs[args.baseline]),
        "window_s": args.window,
        "rows": rows,
        "speedup": round(statistics.median(ratios), 3),
        "speedup_range": [round(min(ratios), 3), round(max(ratios), 3)],
    }
    print(json.dumps({**result, **machine_info(threads=args.threads or 1)}))
    return result


if __name__ == "__main__":
    main()
