"""The commands of a run: config, pack, simulate, resume, info, plot."""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

from ..atomic import atomic_path
from ..config import config_json, describe_config, load_config
from ..errors import ConfigError, FileError
from ..progress import settling_progress

__all__ = ["cmd_config", "cmd_pack", "cmd_simulate", "cmd_resume", "cmd_info", "cmd_plot"]


def _load(args):
    return load_config(args.config, overrides=args.set or ())


def cmd_config(args) -> int:
    from ..model import derive

    cfg = _load(args)
    derived = derive(cfg)  # (and the checks a run makes of it before any work)
    if args.json:  # (the configuration alone: it loads again as a config)
        print(json.dumps(json.loads(config_json(cfg)), indent=2))
    else:
        print(describe_config(cfg) + "\n" + derived.describe())
    return 0


def cmd_pack(args) -> int:

    from ..packing import prepare_pack

    cfg = _load(args)
    out = Path(args.output)
    if out.suffix != ".npz":
        raise ConfigError(f"-o {out}: the pack is written as .npz")
    t0 = time.perf_counter()
    with settling_progress(enabled=not args.quiet) as progress:
        dem, info = prepare_pack(cfg, progress=progress)
    out.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(out) as tmp:  # a finished file appears only when complete
        np.savez(
            tmp,
            pos=dem.pos,
            vel=dem.vel,
            omega=dem.omega,
            diameter=dem.diameter,
            config_json=config_json(cfg),
        )
    print(
        f"{info.n_grains} grains, solid fraction {info.solid_fraction:.3f}, k_n = "
        f"{info.derived.normal_stiffness:.4g} N/m, dt = {info.derived.time_step:.4g} s "
        f"(t_c = {info.derived.contact_time:.4g} s), "
        f"settled in {info.settle_steps} steps, max overlap {info.max_overlap:.4f} d, "
        f"{time.perf_counter() - t0:.1f} s -> {out}"
    )
    return 0


def cmd_simulate(args) -> int:
    from ..rundir import AlreadyComplete
    from ..simulation import Simulation

    cfg = _load(args)  # every check before anything is written
    if not args.output.strip():
        raise ConfigError("-o '': give a run directory")
    _console_log(args.quiet)
    try:
        sim = Simulation.start(cfg, Path(args.output), progress=not args.quiet)
    except AlreadyComplete as done:
        print(
            f"grt simulate: {args.output} holds this run, complete; nothing to do", file=sys.stderr
        )
        print(done.fields)
        return 0
    return _run(sim, args)


def cmd_resume(args) -> int:
    from ..errors import RunError
    from ..simulation import Simulation

    _console_log(args.quiet)
    try:
        sim = Simulation.resume(Path(args.run_dir), t_end=args.t_end)
    except RunError as exc:  # (a run a guard stopped)
        print(f"grt {args.command}: error: {exc}", file=sys.stderr)
        return 1
    return _run(sim, args)


def cmd_adopt(args) -> int:
    from ..legacy import adopt

    identity = adopt(Path(args.run_dir))
    print(f"{args.run_dir}: run {identity.run_id} ({identity.grains} grains); grt resume takes it")
    return 0


def _run(sim, args) -> int:
    from ..errors import RunError

    try:
        code = sim.run(progress=not args.quiet)
    except RunError as exc:
        print(f"grt {args.command}: run stopped: {exc}", file=sys.stderr)
        return 1
    if code == 0:
        print(f"{sim.files.fields}")
    else:
        print(
            f"grt {args.command}: interrupted at t = {sim.dem.time:.6g} s; checkpoint "
            f"written, continue with: grt resume {sim.run_dir}",
            file=sys.stderr,
        )
    return code


def _console_log(quiet: bool) -> None:
    import logging

    from ..rundir import RunLogHandler

    log = logging.getLogger("granular_rt.run")
    if not any(
        isinstance(h, logging.StreamHandler) and not isinstance(h, RunLogHandler)
        for h in log.handlers
    ):
        h = logging.StreamHandler(sys.stderr)
        h.setFormatter(logging.Formatter("%(message)s"))
        h.addFilter(lambda record: not getattr(record, "file_only", False))
        h.setLevel(logging.WARNING if quiet else logging.INFO)
        log.addHandler(h)


def cmd_info(args) -> int:
    from ..io import describe

    print(describe(Path(args.file)))
    return 0


def cmd_plot(args) -> int:
    from ..plotting import plot_snapshots

    if args.kind == "snapshots":
        if len(args.file) != 1:
            raise FileError("plot snapshots: one fields.nc (plot sizes takes several)")
        out = plot_snapshots(Path(args.file[0]), Path(args.output), times=args.times, n=args.n)
        print(out)
    elif args.kind == "sizes":
        from ..plotting.snapshots import plot_size_grid

        print(plot_size_grid([Path(f) for f in args.file], Path(args.output), args.times))
    return 0
