"""Profiles from experimental image sequences (``grt profiles-from-images``).

A directory of grey-value images (PNG files, or TIFF files that may each hold a stack of
pages), sorted by file name, one frame per image (page), grains bright on a dark background.
The grey value, divided by the largest value the image's type can hold (255 for 8 bits, 65535
for 16, 1 for floats), is taken as the local density; the frames become a
``solid_fraction(time, y, x)`` field (image row 0 at the top, so y grows upwards; pixel
centres in metres; t = frame / frame rate) and go through the same front and band as the
simulations (:func:`granular_rt.analysis.profiles.profiles_from_fields`). The output has the
schema of profiles.nc.

Before that, blocks of pixels are averaged into cells of about ``cell_size`` (default one
grain diameter, the simulations' analysis cell; an integer number of pixels per cell, the
edge pixels that do not fill a cell dropped): a binary image of grains then gives the local
area fraction, as the simulations' field does, instead of pixel-scale shot noise that would
add to the profile's variance (and so to sigma(t) and beta).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

from ..cf import time_coord
from .options import OPTIONS
from .profiles import profiles_from_fields
from .spectra import AnalysisError

__all__ = ["read_frames", "frames_to_fields", "profiles_from_images"]

SUFFIXES = {".png": "png", ".tif": "tiff", ".tiff": "tiff"}


def _grey(frame: np.ndarray, name: str) -> np.ndarray:
    a = np.asarray(frame)
    if a.ndim == 3:  # colour: the mean of the colour channels (alpha dropped)
        a = a[..., :3].mean(axis=2) if a.shape[2] >= 3 else a[..., 0]
    if a.ndim != 2:
        raise AnalysisError(f"{name}: an image of shape {frame.shape} is not a grey-value frame")
    if np.issubdtype(np.asarray(frame).dtype, np.integer):
        full = float(np.iinfo(np.asarray(frame).dtype).max)
    else:
        full = 1.0
    return a.astype(np.float64) / full


def _kind(a: np.ndarray) -> str:
    """ "8-bit grey", "16-bit RGBA", "float RGB", ...: what a frame's values mean."""
    depth = f"{a.dtype.itemsize * 8}-bit" if np.issubdtype(a.dtype, np.integer) else "float"
    channels = {2: "grey", 3: {3: "RGB", 4: "RGBA", 2: "grey+alpha"}.get(a.shape[-1], "grey")}
    return f"{depth} {channels.get(a.ndim, 'grey') if a.ndim != 3 else channels[3]}"


def read_frames(directory: Path) -> tuple[np.ndarray, list[str]]:
    """All frames of a directory, (n_frames, rows, columns) in [0, 1], and their sources."""
    import imageio.v3 as iio
    import tifffile

    directory = Path(directory)
    if not directory.is_dir():
        raise AnalysisError(f"{directory}: not a directory of images")
    files = sorted(p for p in directory.iterdir() if p.suffix.lower() in SUFFIXES)
    if not files:
        raise AnalysisError(f"{directory}: no PNG or TIFF images")
    frames, names, kinds = [], [], []
    for p in files:
        try:
            if SUFFIXES[p.suffix.lower()] == "tiff":
                data = tifffile.imread(p)
                pages = data if data.ndim == 3 and data.shape[-1] not in (3, 4) else [data]
                if data.ndim == 4:
                    pages = list(data)
            else:
                pages = [iio.imread(p)]
        except Exception as exc:  # noqa: BLE001 (readers raise many kinds)
            raise AnalysisError(f"{p}: cannot read the image ({exc})") from None
        for i, page in enumerate(pages):
            frames.append(_grey(page, f"{p}[{i}]"))
            names.append(f"{p.name}[{i}]")
            kinds.append(_kind(np.asarray(page)))
    for k, n in zip(kinds, names, strict=True):
        if k != kinds[0]:
            raise AnalysisError(
                f"{n}: a {k} frame, the first is {kinds[0]}: the grey values "
                "of a sequence must mean the same in every frame"
            )
    shape = frames[0].shape
    for f, n in zip(frames, names, strict=True):
        if f.shape != shape:
            raise AnalysisError(
                f"{n}: frame of {f.shape[1]} x {f.shape[0]} pixels, the first "
                f"is {shape[1]} x {shape[0]}: all frames must be alike"
            )
    return np.array(frames), names


def frames_to_fields(
    frames: np.ndarray,
    *,
    grain_diameter: float,
    pixel_size: float,
    frame_rate: float,
    t0: float = 0.0,
) -> xr.Dataset:
    """A fields-like dataset of the frames (grey value as solid fraction)."""
    for name, v in (
        ("grain diameter", grain_diameter),
        ("pixel size", pixel_size),
        ("frame rate", frame_rate),
    ):
        if not (np.isfinite(v) and v > 0):
            raise AnalysisError(f"{name} {v:g}: must be a positive number (SI units)")
    n, rows, cols = frames.shape
    sf = frames[:, ::-1, :]  # image row 0 is the top of the cell
    return xr.Dataset(
        {
            "solid_fraction": (
                ("time", "y", "x"),
                sf.astype(np.float32),
                {"units": "1", "long_name": "grey value as density"},
            )
        },
        coords={
            "time": time_coord(
                t0 + np.arange(n) / frame_rate, "time of the frame (frame / frame rate)"
            ),
            "y": ("y", (np.arange(rows) + 0.5) * pixel_size, {"units": "m"}),
            "x": ("x", (np.arange(cols) + 0.5) * pixel_size, {"units": "m"}),
        },
        attrs={"grain_diameter": float(grain_diameter), "periodic_x": 0},
    )


def bin_frames(frames: np.ndarray, factor: int) -> np.ndarray:
    """Means over blocks of factor x factor pixels (the edge pixels that fill no block
    dropped)."""
    if factor <= 1:
        return frames
    n, rows, cols = frames.shape
    r, c = rows // factor, cols // factor
    if r < 1 or c < 1:
        raise AnalysisError(
            f"frames of {cols} x {rows} pixels hold no cell of {factor} x {factor} pixels"
        )
    f = frames[:, : r * factor, : c * factor].reshape(n, r, factor, c, factor)
    return f.mean(axis=(2, 4))


def profiles_from_images(
    directory: Path,
    *,
    grain_diameter: float,
    pixel_size: float,
    frame_rate: float,
    band: float = OPTIONS.band_d,
    threshold: float = 0.5,
    cell_size: float | None = None,
) -> xr.Dataset:
    """profiles.nc of an image sequence (module docstring); cell_size [m], default d."""
    frames, names = read_frames(directory)
    cell = grain_diameter if cell_size is None else cell_size
    if not (np.isfinite(cell) and cell > 0):
        raise AnalysisError(f"cell size {cell:g}: must be a positive number (SI units)")
    factor = max(1, int(round(cell / pixel_size))) if pixel_size > 0 else 1
    frames = bin_frames(frames, factor)
    fields = frames_to_fields(
        frames, grain_diameter=grain_diameter, pixel_size=pixel_size * factor, frame_rate=frame_rate
    )
    out = profiles_from_fields(fields, band=band, threshold=threshold, name=str(directory))
    out.attrs.update(
        {
            "input": str(directory),
            "frames": len(names),
            "pixel_size": float(pixel_size),
            "frame_rate": float(frame_rate),
            "pixels_per_cell": int(factor),
            "density": "grey value / full scale of the image type",
        }
    )
    return out
