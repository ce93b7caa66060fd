"""Camera images to density profiles, checked against the simulation they show (Python API).

What: a run's solid fraction written as a camera would record it (8-bit grey PNG frames,
grains bright on a dark background, row 0 at the top, with a little sensor noise), read back
by ``granular_rt.profiles_from_images`` (the same front and band as the simulations), and the
profiles compared with those of the run's own fields (``granular_rt.profiles_from_fields``).
The run is config/example.yaml's (``grt.run``) unless ``--fields`` names one.

How: python examples/images_to_profiles.py [--fields RUN/fields.nc] [-o results/images]
Cost: about 40 s on the project's 2-core machine (the run; the images take seconds).
Writes the frames to OUT/frames/ and the profiles to OUT/profiles.nc; prints the comparison.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import xarray as xr

import granular_rt as grt
from granular_rt.io import write_atomic

HERE = Path(__file__).resolve().parent


def write_frames(fields: xr.Dataset, folder: Path, noise: float, seed: int = 0) -> float:
    """The solid fraction as 8-bit PNGs with Gaussian sensor noise (of ``noise`` in solid
    fraction); returns the frame rate [1/s]."""
    folder.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    frames = np.clip(fields.solid_fraction.values, 0.0, 1.0)[:, ::-1, :]  # row 0 at the top
    for i, frame in enumerate(frames):
        grey = np.clip(frame + noise * rng.standard_normal(frame.shape), 0.0, 1.0)
        iio.imwrite(folder / f"frame_{i:04d}.png", (grey * 255).round().astype(np.uint8))
    return 1.0 / float(fields.time[1] - fields.time[0])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--fields", type=Path, help="a run's fields.nc (default: run the example)")
    ap.add_argument("-o", "--output", type=Path, default=Path("results/images"))
    ap.add_argument("--noise", type=float, default=0.02, help="sensor noise [solid fraction]")
    ap.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE")
    args = ap.parse_args(argv)
    fields_path = args.fields or grt.run(
        grt.load_config(HERE.parent / "config" / "example.yaml", overrides=args.set),
        args.output / "run",
    )
    with xr.open_dataset(fields_path) as fields:
        fields = fields.load()
    d = float(fields.attrs["grain_diameter"])
    rate = write_frames(fields, args.output / "frames", args.noise)
    pixel = float(fields.x[1] - fields.x[0])  # one pixel per analysis cell
    from_images = grt.profiles_from_images(
        args.output / "frames", grain_diameter=d, pixel_size=pixel, frame_rate=rate,
        cell_size=pixel,
    )  # fmt: skip
    write_atomic(from_images, args.output / "profiles.nc")
    from_fields = grt.profiles_from_fields(
        fields.assign(solid_fraction=fields.solid_fraction.clip(0, 1))
    )
    a, b = from_images.density_profile.values, from_fields.density_profile.values
    both = np.isfinite(a) & np.isfinite(b)
    front = np.nanmax(np.abs(from_images.front_height.values - from_fields.front_height.values))
    print(f"{a.shape[0]} frames of {a.shape[1]} cells: profiles differ by at most "
          f"{np.max(np.abs(a - b)[both]):.3f} (noise {args.noise}), the front by "
          f"{front / d:.2f} d")  # fmt: skip
    print(args.output / "profiles.nc")
    return from_images, from_fields


if __name__ == "__main__":
    main()
