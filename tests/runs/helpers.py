"""What the run tests share: the small run, the grt command, comparing files bit for bit,
a run in the background and waiting for its checkpoint."""

import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import xarray as xr

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "config" / "example.yaml"
# a small coupled run in air: ~300 grains, ~90,000 steps, ~3 s
SMALL = [
    "domain.width_d=30",
    "domain.height_d=30",
    "domain.pack_height_d=10",
    "numerics.threads=1",
    "run.t_end=0.06",
    "output.field_interval=0.005",
    "output.grains_interval=0.02",
]


def sets(items):
    return [a for item in items for a in ("--set", item)]


def grt(*args):
    return subprocess.run(
        [sys.executable, "-m", "granular_rt.cli", *args], capture_output=True, text=True, cwd=ROOT
    )


def same(a: Path, b: Path, names):
    with xr.open_dataset(a) as x, xr.open_dataset(b) as y:
        return {n: bool(np.array_equal(x[n].values, y[n].values, equal_nan=True)) for n in names}


LIQUID = [
    "fluid.name=water",
    "fluid.compressible=false",
    "fluid.viscosity_mPa_s=0.9",
    "fluid.density=1000",
    "grains.density=2500",
]


FIELDS = [
    "time",
    "solid_fraction",
    "pressure",
    "kinetic_energy",
    "max_overlap",
    "peak_overlap",
    "peak_impact_speed",
    "peak_wall_impact_speed",
    "fluid_mass",
    "n_grains",
    "coupling_interval",
]


def simulate_in_background(run: Path, *extra: str) -> subprocess.Popen:
    """grt simulate of the small run (with ``extra`` sets) into ``run``, as a child process."""
    args = [sys.executable, "-m", "granular_rt.cli", "simulate", str(EXAMPLE),
            *sets([*SMALL, *extra]), "-o", str(run), "-q"]  # fmt: skip
    return subprocess.Popen(args, cwd=ROOT, stderr=subprocess.PIPE, text=True)


def wait_for_checkpoint(run: Path, proc, timeout=120):
    """Until the run has written a checkpoint beyond the first one."""
    t0 = time.time()
    first = None
    while time.time() - t0 < timeout:
        ck = run / "checkpoint.npz"
        if ck.exists():
            m = ck.stat().st_mtime_ns
            if first is None:
                first = m
            elif m != first:
                return
        if proc.poll() is not None:
            raise AssertionError(f"run ended early: {proc.stderr.read()}")
        time.sleep(0.05)
    raise AssertionError("no second checkpoint")


def render_disks(x, y, diam, width, height, pixel):
    """Grains white on black: a pixel is white when its centre lies inside a disk."""
    nx, ny = int(round(width / pixel)), int(round(height / pixel))
    img = np.zeros((ny, nx), dtype=np.uint8)
    px = (np.arange(nx) + 0.5) * pixel
    py = (np.arange(ny) + 0.5) * pixel
    for xi, yi, di in zip(x, y, diam, strict=True):
        r = di / 2
        cols = np.flatnonzero(np.abs(px - xi) <= r)
        rows = np.flatnonzero(np.abs(py - yi) <= r)
        if cols.size and rows.size:
            inside = (px[cols][None, :] - xi) ** 2 + (py[rows][:, None] - yi) ** 2 <= r * r
            sub = img[np.ix_(ny - 1 - rows, cols)]
            img[np.ix_(ny - 1 - rows, cols)] = np.where(inside, 255, sub)
    return img
