"""A row of solid-fraction maps at chosen times, like the paper's simulation figures:
grains white on black, lengths in grain diameters (and mm on the top and right axes), the
time above each panel."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from ..io import FileError, open_input  # noqa: E402
from .common import save_figure  # noqa: E402

__all__ = ["plot_snapshots", "plot_size_grid", "pick_times"]


def pick_times(available: np.ndarray, wanted, n: int = 4) -> list[int]:
    """Indices of the records closest to the wanted times [s] (default: n evenly spaced)."""
    if wanted is None or len(wanted) == 0:
        return sorted(
            set(
                np.linspace(0, available.size - 1, min(n, available.size))
                .round()
                .astype(int)
                .tolist()
            )
        )
    out = []
    tol = 0.5 * float(np.min(np.diff(available))) if available.size > 1 else 1e-9
    for t in wanted:
        if t < available[0] - tol or t > available[-1] + tol:
            raise FileError(
                f"time {t:g} s: outside the file's {available[0]:g} .. {available[-1]:g} s"
            )
        out.append(int(np.argmin(np.abs(available - t))))
    return out


def _extent(ds: xr.Dataset, d: float) -> tuple[float, float, float, float]:
    """The image extent of a field in grain diameters (cell edges)."""
    x, y = ds["x"].values / d, ds["y"].values / d
    dx, dy = x[1] - x[0] if x.size > 1 else 1.0, y[1] - y[0] if y.size > 1 else 1.0
    return (x[0] - dx / 2, x[-1] + dx / 2, y[0] - dy / 2, y[-1] + dy / 2)


def _show(ax, ds: xr.Dataset, k: int, extent) -> None:
    """Record k's solid fraction, grains white on black."""
    ax.imshow(
        np.clip(ds["solid_fraction"].isel(time=k).values, 0.0, 1.0),
        origin="lower",
        extent=extent,
        cmap="gray",
        vmin=0.0,
        vmax=1.0,
        interpolation="nearest",
    )


def plot_snapshots(fields: Path, output: Path, times=None, n: int = 4, dpi: int = 150) -> Path:
    """Write the figure to ``output`` (atomically); returns its path."""
    fields, output = Path(fields), Path(output)
    ds = open_input(fields, "a fields.nc")
    with ds:
        if "solid_fraction" not in ds or "grain_diameter" not in ds.attrs:
            raise FileError(
                f"{fields}: not a granular-rt fields file (no solid_fraction or grain_diameter)"
            )
        d = float(ds.attrs["grain_diameter"])
        t = ds["time"].values
        idx = pick_times(t, times, n)
        extent = _extent(ds, d)
        w, h = extent[1] - extent[0], extent[3] - extent[2]
        panel_w = 3.0
        fig, axes = plt.subplots(
            1,
            len(idx),
            figsize=(panel_w * len(idx) + 0.8, panel_w * h / w + 1.1),
            squeeze=False,
            constrained_layout=True,
        )
        for ax, k in zip(axes[0], idx, strict=True):
            _show(ax, ds, k, extent)
            ax.set_title(f"t = {1e3 * t[k]:.1f} ms")
            ax.set_xlabel("x [d]")
            mm = ax.secondary_xaxis(
                "top", functions=(lambda v: v * d * 1e3, lambda v: v / (d * 1e3))
            )
            mm.set_xlabel("x [mm]")
        axes[0][0].set_ylabel("y [d]")
        sec = axes[0][-1].secondary_yaxis(
            "right", functions=(lambda v: v * d * 1e3, lambda v: v / (d * 1e3))
        )
        sec.set_ylabel("y [mm]")
        fig.suptitle(
            f"{ds.attrs.get('fluid', '')}, d = {d * 1e6:.0f} um, seed "
            f"{ds.attrs.get('seed', '?')}: solid fraction (grains white)"
        )
    return save_figure(fig, output, dpi)


def plot_size_grid(fields: list[Path], output: Path, times=None, dpi: int = 150) -> Path:
    """Solid-fraction maps of several runs (columns, say the four grain sizes) at the same
    physical times (rows; default: half of and all of the shortest run's duration), lengths
    in grain diameters: the paper's figure of the simulation at four grain/system sizes.
    Written atomically; returns its path."""
    fields = [Path(f) for f in fields]
    if not fields:
        raise FileError("give the runs' fields.nc files")
    datasets = []
    try:
        for f in fields:
            ds = open_input(f, "a fields.nc")
            datasets.append(ds)
            if "solid_fraction" not in ds or "grain_diameter" not in ds.attrs:
                raise FileError(
                    f"{f}: not a granular-rt fields file (no solid_fraction or grain_diameter)"
                )
        if not times:
            end = min(float(ds["time"].values[-1]) for ds in datasets)
            times = [end / 2, end]
        order = sorted(
            range(len(datasets)), key=lambda i: float(datasets[i].attrs["grain_diameter"])
        )
        first = datasets[order[0]]
        d0 = float(first.attrs["grain_diameter"])
        aspect = (first["y"].size * float(first["y"][1] - first["y"][0])) / (
            first["x"].size * float(first["x"][1] - first["x"][0])
        )
        panel = 2.6
        fig, axes = plt.subplots(
            len(times),
            len(order),
            squeeze=False,
            figsize=(panel * len(order) + 0.6, panel * aspect * len(times) + 0.9),
            constrained_layout=True,
        )
        for col, i in enumerate(order):
            ds = datasets[i]
            d = float(ds.attrs["grain_diameter"])
            idx = pick_times(ds["time"].values, times)
            extent = _extent(ds, d)
            for row, k in enumerate(idx):
                ax = axes[row][col]
                _show(ax, ds, k, extent)
                if row == 0:
                    ax.set_title(f"d = {d * 1e6:.0f} um")
                if col == 0:
                    ax.set_ylabel(f"t = {1e3 * float(ds['time'][k]):.0f} ms\ny [d]")
                if row == len(idx) - 1:
                    ax.set_xlabel("x [d]")
        fig.suptitle(
            f"{first.attrs.get('fluid', '')}: the same times at each grain size "
            f"(lengths in d; smallest d = {d0 * 1e6:.0f} um)"
        )
    finally:
        for ds in datasets:
            ds.close()
    return save_figure(fig, output, dpi)
