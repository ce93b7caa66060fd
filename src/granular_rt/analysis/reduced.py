"""The reduced field of a run: what every re-analysis of its front needs, small enough to keep.

A run's ``fields.nc`` holds the solid fraction of the whole cell at every record (10-40 MB for
a 200 d cell); the profiles under the front use a band of rows just below it. The reduced
field (``grt reduce RUN/fields.nc -o reduced.nc``) keeps, at every record:

- ``mean_solid_fraction(time, y)``: the solid fraction averaged along x on every row (the
  front's detection, at any threshold);
- ``solid_fraction_near_front(time, row, x)``: the field on the rows from ``below`` (25 d)
  under the front to ``above`` (5 d) over it (front at the default threshold), starting at
  row ``window_start(time)`` of the full grid: any band up to ~20 d, any threshold that moves
  the front by a few d, any analysis cell that is a multiple of the field's;
- the run's attributes (grain diameter, periodicity, its configuration, provenance).

The window is stored as 8-bit integers (CF packed bytes: a step of 1/254 of the largest
value, at 0.5 d cells 0.015 in a field whose grain-scale noise is ~1 per cell: 4 orders of
magnitude below the band-averaged profiles' white floor), compressed (zlib 9, shuffle).
:class:`SolidFraction` reads a fields or a reduced dataset alike, at the field's cell or at an
integer multiple of it.
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from ..cf import time_coord
from ..provenance import file_attrs
from .front import front_height, pack_solid_fraction
from .options import OPTIONS
from .spectra import AnalysisError

__all__ = ["reduce_fields", "SolidFraction", "REDUCED_SCHEMA"]

REDUCED_SCHEMA = "granular-rt reduced field 1"
_LEVELS = 254  # 8-bit steps of the stored window: signed bytes -127 .. 127 (-128: missing)


def reduce_fields(
    fields: xr.Dataset,
    *,
    below: float = OPTIONS.window_below,
    above: float = OPTIONS.window_above,
    name: str = "fields",
) -> xr.Dataset:
    """The reduced field of a fields.nc dataset (module docstring)."""
    if "solid_fraction" not in fields:
        already = "solid_fraction_near_front" in fields
        raise AnalysisError(
            f"{name}: "
            + (
                "a reduced field already (its profiles come from it as it is)"
                if already
                else "no variable solid_fraction (a fields.nc of grt simulate is reduced)"
            )
        )
    src = SolidFraction(fields, name=name)
    if below <= 0 or above < 0:
        raise AnalysisError(
            f"window {below:g} d below and {above:g} d above the front: "
            "below must be > 0, above >= 0"
        )
    values = fields["solid_fraction"].transpose("time", "y", "x").values
    y = src.y
    dy = float(y[1] - y[0])
    d = src.d
    front = front_height(
        y,
        src.native_mean,
        pack_solid_fraction(src.native_mean[0]),
        OPTIONS.threshold,
        OPTIONS.front_skin * d,
    )
    n_rows = min(int(math.ceil((below + above) * d / dy)), y.size)
    start = np.full(src.times.size, -1, dtype=np.int32)
    window = np.full((src.times.size, n_rows, values.shape[2]), np.nan, dtype=np.float32)
    for i, yf in enumerate(front):
        if not np.isfinite(yf):
            continue
        j0 = int(np.clip(math.floor((yf - below * d - y[0]) / dy + 0.5), 0, y.size - n_rows))
        start[i] = j0
        window[i] = values[i, j0 : j0 + n_rows]
    top = float(np.nanmax(window)) if np.isfinite(window).any() else 1.0
    scale = max(top, 1e-12) / _LEVELS
    coords = {
        "time": time_coord(fields["time"].values),
        "y": fields["y"],
        "x": fields["x"],
        "row": (
            "row",
            np.arange(n_rows, dtype=np.int32),
            {"long_name": "row of the window, from window_start upwards"},
        ),
    }
    out = xr.Dataset(
        {
            "mean_solid_fraction": (
                ("time", "y"),
                src.mean.astype(np.float32),
                {"units": "1", "long_name": "solid fraction averaged along x on each row"},
            ),
            "window_start": (
                ("time",),
                start,
                {
                    "long_name": "index along y of the window's first row (-1: no "
                    "front at this time)"
                },
            ),
            "solid_fraction_near_front": (
                ("time", "row", "x"),
                window,
                {
                    "units": "1",
                    "long_name": "2D area fraction of grains on the rows near the front",
                },
            ),
        },
        coords=coords,
        attrs={
            **fields.attrs,
            **file_attrs(
                "the solid fraction near the detachment front (granular-rt reduced field)",
                fields.attrs,
                f"reduced from {name}",
            ),
            "schema": REDUCED_SCHEMA,
            "reduced_from": name,
            "window_below_d": below,
            "window_above_d": above,
            "window_threshold": OPTIONS.threshold,
            "quantization_step": scale,
        },
    )
    out.attrs.pop("complete", None)
    out.attrs["complete"] = int(fields.attrs.get("complete", 1))
    return out


def encoding(ds: xr.Dataset) -> dict:
    """The compact NetCDF encoding of a reduced dataset (for ``io.write_atomic``)."""
    step = float(ds.attrs["quantization_step"])
    return {
        "solid_fraction_near_front": {
            "dtype": "int8",
            "_FillValue": -128,
            "scale_factor": step,
            "add_offset": 127 * step,
            "zlib": True,
            "complevel": 9,
            "shuffle": True,
        },
        "mean_solid_fraction": {"zlib": True, "complevel": 9, "shuffle": True},
        "window_start": {"zlib": True, "complevel": 9},
    }


class SolidFraction:
    """The solid fraction of a fields.nc or of its reduced field, on the field's cells or on
    cells ``factor`` times larger (block means of factor x factor cells; for non-periodic x
    the columns that do not fill a block are dropped, as are the rows at the top)."""

    def __init__(self, ds: xr.Dataset, factor: int = 1, name: str = "fields"):
        self.name = name
        self.reduced = "solid_fraction_near_front" in ds
        if not self.reduced and "solid_fraction" not in ds:
            raise AnalysisError(
                f"{name}: no variable solid_fraction(time, y, x) (a fields.nc "
                "of grt simulate) or solid_fraction_near_front (a reduced "
                "field of grt reduce)"
            )
        if "grain_diameter" not in ds.attrs:
            raise AnalysisError(f"{name}: no attribute grain_diameter [m]")
        if factor < 1:
            raise AnalysisError(f"{name}: a cell factor of {factor} (must be >= 1)")
        self.ds, self.m = ds, int(factor)
        self.d = float(ds.attrs["grain_diameter"])
        self.periodic = bool(int(ds.attrs.get("periodic_x", ds.attrs.get("periodic", 0))))
        self.times = ds["time"].values
        if self.times.size < 2:
            raise AnalysisError(f"{name}: {self.times.size} time(s); a profile series needs >= 2")
        if np.any(np.diff(self.times) <= 0):
            raise AnalysisError(f"{name}: time is not increasing")
        y, x = ds["y"].values, ds["x"].values
        m = self.m
        if self.periodic and x.size % m:
            raise AnalysisError(
                f"{name}: {x.size} cells across a periodic cell do not group into blocks of {m}"
            )
        self.nx, self.ny = x.size // m, y.size // m
        if self.nx < 8 or self.ny < 2:
            raise AnalysisError(f"{name}: blocks of {m} cells leave {self.nx} x {self.ny}")
        self.x = x[: self.nx * m].reshape(self.nx, m).mean(axis=1)
        self.y = y[: self.ny * m].reshape(self.ny, m).mean(axis=1)
        self.cell = float(x[1] - x[0]) * m
        if self.reduced:
            mean = ds["mean_solid_fraction"].transpose("time", "y").values.astype(np.float64)
        else:
            sf = ds["solid_fraction"]
            if set(sf.dims) != {"time", "y", "x"}:
                raise AnalysisError(
                    f"{name}: solid_fraction has dimensions {sf.dims}, expected (time, y, x)"
                )
            self._values = sf.transpose("time", "y", "x").values
            mean = self._values.mean(axis=2, dtype=np.float64)
        # the front is found on the field's own rows (``native_y``, ``native_mean``), the
        # same at every analysis cell (block means of rows could move it past a bubble)
        self.native_y, self.native_mean = y, mean
        self.mean = mean[:, : self.ny * m].reshape(-1, self.ny, m).mean(axis=2)

    def _block(self, a: np.ndarray) -> np.ndarray:
        """Block means of (rows, x) native cells -> (rows / m, nx)."""
        m = self.m
        a = a[:, : self.nx * m]
        if m == 1:
            return a.astype(np.float64)
        return a.reshape(a.shape[0] // m, m, self.nx, m).mean(axis=(1, 3))

    def holds(self, i: int, rows: np.ndarray) -> bool:
        """Whether the field holds the (coarse) rows ``rows`` at time index i (a full field
        always does; a reduced one where they lie in its window of that record)."""
        if not self.reduced:
            return True
        idx = np.flatnonzero(rows)
        j0, j1 = int(idx[0]) * self.m, (int(idx[-1]) + 1) * self.m
        start = int(self.ds["window_start"].values[i])
        return start >= 0 and j0 >= start and j1 <= start + self.ds.sizes["row"]

    def rows(self, i: int, rows: np.ndarray) -> np.ndarray:
        """The field at time index i on the (coarse) rows selected by the boolean ``rows``
        (a contiguous run), (n, nx)."""
        idx = np.flatnonzero(rows)
        j0, j1 = int(idx[0]) * self.m, (int(idx[-1]) + 1) * self.m  # native rows
        if not self.reduced:
            return self._block(self._values[i, j0:j1])
        start = int(self.ds["window_start"].values[i])
        if not self.holds(i, rows):
            below = float(self.ds.attrs.get("window_below_d", math.nan))
            raise AnalysisError(
                f"{self.name}: the band reaches rows outside the reduced "
                f"window ({below:g} d under the front at t = "
                f"{self.times[i]:g} s): a narrower band, or the full "
                "fields.nc"
            )
        w = self.ds["solid_fraction_near_front"].values[i, j0 - start : j1 - start]
        return self._block(w)
