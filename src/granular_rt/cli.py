"""The ``grt`` command (DESIGN section 6). Exit codes: 0 done, 2 bad input, 1 other failure.

Sub-commands so far:
  grt config CONFIG.yaml [--set section.key=value ...]   validate, print the effective config
  grt pack CONFIG.yaml [--set ...] -o PACK.npz           build the t = 0 pack (section 4)
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

from .config import ConfigError, config_json, describe_config, load_config

__all__ = ["main"]


def _load(args):
    return load_config(args.config, overrides=args.set or ())


def cmd_config(args) -> int:
    cfg = _load(args)
    print(json.dumps(json.loads(config_json(cfg)), indent=2) if args.json
          else describe_config(cfg))
    return 0


def cmd_pack(args) -> int:
    import numpy as np

    from .packing import prepare_pack

    cfg = _load(args)
    out = Path(args.output)
    if out.suffix != ".npz":
        raise ConfigError(f"-o {out}: the pack is written as .npz")
    t0 = time.perf_counter()
    dem, info = prepare_pack(cfg)
    out.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=out.parent, prefix=f".{out.stem}.", suffix=".npz")
    os.close(fd)
    try:
        np.savez(tmp, pos=dem.pos, vel=dem.vel, omega=dem.omega, diameter=dem.diameter,
                 config_json=config_json(cfg))
        os.replace(tmp, out)  # a finished file appears only when complete
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    print(f"{info.n_grains} grains, solid fraction {info.solid_fraction:.3f}, k_n = "
          f"{info.k_n:.4g} N/m, dt = {info.dt:.4g} s (t_c = {info.contact_time:.4g} s), "
          f"settled in {info.settle_steps} steps, max overlap {info.max_overlap:.4f} d, "
          f"{time.perf_counter() - t0:.1f} s -> {out}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="grt", description="granular Rayleigh-Taylor toolkit")
    sub = ap.add_subparsers(dest="command", required=True)
    for name, func, help_ in (("config", cmd_config, "validate and print a configuration"),
                              ("pack", cmd_pack, "build the initial pack (t = 0 state)")):
        p = sub.add_parser(name, help=help_)
        p.add_argument("config", help="YAML configuration file")
        p.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE",
                       help="override a key (repeatable)")
        p.set_defaults(func=func)
    sub.choices["config"].add_argument("--json", action="store_true",
                                       help="print the effective configuration as JSON")
    sub.choices["pack"].add_argument("-o", "--output", required=True, help="PACK.npz")
    return ap


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except ConfigError as exc:
        print(f"grt {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"grt {args.command}: interrupted", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
