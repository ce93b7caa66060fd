"""Issue 5, "when the simulator exists": a simulated run rendered as camera images (grains
white on black, 4 pixels per d) and analysed with ``grt profiles-from-images`` (pixels
averaged into cells of d) gives the exponents of the field-based analysis of the same runs,
within their errors.

Slow (two coupled runs of ~6,000 grains to 0.08 s, a few minutes each): ``pytest -m slow``.
"""

from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from granular_rt.analysis.scaling import fit_group
from granular_rt.analysis.times import restrict_times
from granular_rt.cli import main

from .helpers import EXAMPLE, render_disks, sets

pytestmark = pytest.mark.slow

RUN = [
    "domain.width_d=100",
    "domain.height_d=120",
    "domain.pack_height_d=60",
    "numerics.threads=1",
    "run.t_end=0.08",
    "output.field_interval=0.005",
    "output.grains_interval=0.005",
]
WINDOW = dict(k_window=(0.3, 1.0), n_boot=50)  # a fixed slope window, the same for both
PIXELS_PER_D = 4


def _camera(run: Path, out: Path) -> Path:
    """The run's grains.nc as PNG frames, one per record."""
    import imageio.v3 as iio

    out.mkdir()
    with xr.open_dataset(run / "grains.nc") as g, xr.open_dataset(run / "fields.nc") as f:
        d = float(f.attrs["grain_diameter"])
        width, height = float(f.x[-1] + f.x[0]), float(f.y[-1] + f.y[0])
        for i in range(g.sizes["time"]):
            img = render_disks(
                g.x.values[i], g.y.values[i], g.diameter.values, width, height, d / PIXELS_PER_D
            )
            iio.imwrite(out / f"frame_{i:04d}.png", img)
    return out


def test_camera_images_give_the_field_exponents(tmp_path):
    fields_profiles, camera_profiles = [], []
    for seed in (0, 1):
        run = tmp_path / f"run{seed}"
        assert (
            main(
                ["simulate", str(EXAMPLE), *sets(RUN + [f"run.seed={seed}"]), "-o", str(run), "-q"]
            )
            == 0
        )
        prof = tmp_path / f"fields{seed}.nc"
        assert main(["profiles", str(run / "fields.nc"), "-o", str(prof)]) == 0
        fields_profiles.append(prof)
        with xr.open_dataset(run / "fields.nc") as f:
            d = float(f.attrs["grain_diameter"])
        frames = _camera(run, tmp_path / f"cam{seed}")
        cam = tmp_path / f"camera{seed}.nc"
        assert (
            main(
                [
                    "profiles-from-images",
                    str(frames),
                    "--grain-diameter",
                    str(d),
                    "--pixel-size",
                    str(d / PIXELS_PER_D),
                    "--frame-rate",
                    "200",
                    "-o",
                    str(cam),
                ]
            )
            == 0
        )
        camera_profiles.append(cam)
    results = {}
    for name, profiles in (("fields", fields_profiles), ("camera", camera_profiles)):
        spec = tmp_path / f"spectra_{name}.nc"
        assert main(["spectra", *map(str, profiles), "-o", str(spec)]) == 0
        with xr.open_dataset(spec) as s:
            spectra = restrict_times([s.load()], (0.0, 0.08))
        results[name] = fit_group(spectra, **WINDOW)
    a, b = results["fields"], results["camera"]
    # each exponent: determined by both analyses and within two total errors, or by neither
    # (cells this small decide little: the test is of the image chain, not of the physics)
    for key in ("zeta", "z", "beta"):
        ea, eb = a.exponent(key), b.exponent(key)
        assert ea.determined == eb.determined, (key, ea.status, eb.status)
        if ea.determined:
            err = np.hypot(ea.error, eb.error)
            assert np.isfinite(err) and err > 0, key
            assert abs(ea.value - eb.value) <= 2 * err, (key, ea.value, eb.value, err)
