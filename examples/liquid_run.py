"""A pack of glass grains in a viscous liquid, simulated to its end and drawn (Python API).

What: 140 um glass grains (2500 kg/m3) in a liquid of 0.073 mPa s and water's density, an
incompressible pore fluid: a run of the experiment's protocol (pack, turn-over, release)
with ``granular_rt.run``, which writes a run directory (config.yaml, run.log, fields.nc,
checkpoints) and returns its fields.nc; then the solid fraction at four times: grains rain
from the pack's lower boundary into the clear liquid below.

How: python examples/liquid_run.py [-o results/liquid_run] [--t-end 0.1] [--set KEY=VALUE]
Cost: about 3 min on the project's 2-core machine (~3,000 grains, 0.1 s: 170,000 DEM steps).
Writes RUN/fields.nc and RUN/snapshots.png; prints what the run did.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import xarray as xr

import granular_rt as grt
from granular_rt.plotting.snapshots import plot_snapshots

HERE = Path(__file__).resolve().parent
LIQUID = [
    "fluid.name=liquid_73uPas",
    "fluid.compressible=false",
    "fluid.viscosity_mPa_s=0.073",
    "fluid.density=1000",
    "grains.density=2500",
]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("-o", "--output", type=Path, default=Path("results/liquid_run"))
    ap.add_argument("--t-end", type=float, default=0.1, help="[s] simulated after the release")
    ap.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE")
    args = ap.parse_args(argv)
    cfg = grt.load_config(
        HERE.parent / "config" / "example.yaml",
        overrides=LIQUID + [f"run.t_end={args.t_end}"] + args.set,
    )
    t0 = time.perf_counter()
    fields = grt.run(cfg, args.output)  # (a finished run there is returned at once)
    with xr.open_dataset(fields) as ds:
        print(
            f"{fields}: {ds.sizes['time']} records to t = {float(ds.time[-1]):.3g} s, "
            f"{int(ds.n_fluid_solves)} pressure solves in {int(ds.n_dem_steps)} DEM steps, "
            f"the fluid {100 * float(ds.fluid_wall_time) / float(ds.wall_time_total):.0f} % "
            f"of {float(ds.wall_time_total):.1f} s"
        )
    print(plot_snapshots(fields, args.output / "snapshots.png"))
    print(f"{time.perf_counter() - t0:.1f} s")
    return fields


if __name__ == "__main__":
    main()
