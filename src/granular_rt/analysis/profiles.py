"""Density profiles under the front (docs/design.md, section 7): rho(x, t) is the mean of the
solid fraction over a band of height ``band`` (default 10 d) just below the detachment front.
Times at which the band does not fit above the floor, or with no front, are dropped (and
listed in the attributes). ``front_height_all`` holds the front at every record whose band
fits above the floor, also where a reduced field does not hold the band's rows (a record
whose window was placed by another front): how long the front lives is read from it.

The field is a run's fields.nc or its reduced field (:mod:`.reduced`), on its own cells or,
with ``cell`` (in d), on cells that are an integer multiple of them (block means): the
analysis cell is then a choice of the analysis, to re-make without simulating again. The
front is found on the field's own rows at every analysis cell; the band is the analysis
cells' rows whose centres lie within ``band`` under it.
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from ..cf import time_coord
from ..provenance import file_attrs
from .front import front_height, pack_solid_fraction, top_empties
from .options import OPTIONS
from .reduced import SolidFraction
from .spectra import AnalysisError

__all__ = ["profiles_from_fields", "cell_factor"]


def cell_factor(fields: xr.Dataset, cell: float | None, name: str = "fields") -> int:
    """The block size that turns the field's cells into cells of ``cell`` d (None: 1)."""
    if cell is None:
        return 1
    if cell <= 0:
        raise AnalysisError(f"analysis cell {cell:g}: must be > 0 (grain diameters)")
    d = float(fields.attrs["grain_diameter"])
    native = float(fields["x"].values[1] - fields["x"].values[0]) / d
    m = cell / native
    if abs(m - round(m)) > 1e-6 * m or round(m) < 1:
        raise AnalysisError(
            f"{name}: an analysis cell of {cell:g} d is not a multiple of the field's {native:g} d"
        )
    return int(round(m))


def profiles_from_fields(
    fields: xr.Dataset,
    *,
    band: float = OPTIONS.band_d,
    threshold: float = OPTIONS.threshold,
    name: str = "fields",
    cell: float | None = None,
) -> xr.Dataset:
    """profiles.nc from a fields.nc or reduced dataset (module docstring)."""
    if "grain_diameter" not in fields.attrs:
        raise AnalysisError(f"{name}: no attribute grain_diameter [m]")
    if not 0.0 < threshold < 1.0:
        raise AnalysisError(
            f"threshold {threshold:g} (of the pack's solid fraction): must be > 0 and < 1"
        )
    if band <= 0:
        raise AnalysisError(f"band {band:g} d: must be > 0 (grain diameters)")
    if "solid_fraction" in fields or "solid_fraction_near_front" in fields:
        factor = cell_factor(fields, cell, name)
    else:
        factor = 1  # SolidFraction says what is missing
    src = SolidFraction(fields, factor, name)
    d, y, t = src.d, src.y, src.times
    s_pack = pack_solid_fraction(src.native_mean[0])
    below = float(fields.attrs.get("window_below_d", math.inf)) if src.reduced else math.inf
    if band > below + 1e-9:
        raise AnalysisError(
            f"{name}: the band reaches rows outside the reduced window ({band:g} d against "
            f"{below:g} d under the front): a narrower band, or the full fields.nc"
        )
    front = front_height(src.native_y, src.native_mean, s_pack, threshold, OPTIONS.front_skin * d)
    height = band * d
    keep, rows_used, profiles, unheld = [], [], [], []
    front_all = np.full(t.size, np.nan)  # the front where the band fits above the floor
    for i, yf in enumerate(front):
        if not np.isfinite(yf):
            continue
        rows = (y < yf) & (y >= yf - height)
        if yf - height < y[0] - 0.5 * (y[1] - y[0]) or not rows.any():
            continue
        front_all[i] = yf
        if not src.holds(i, rows):  # a reduced window placed by another front
            unheld.append(i)
            continue
        keep.append(i)
        rows_used.append(int(rows.sum()))
        profiles.append(src.rows(i, rows).mean(axis=0))
    if len(keep) < 2:
        raise AnalysisError(
            f"{name}: the front (threshold {threshold:g} of the pack's solid "
            f"fraction {s_pack:.3f}) with a band of {band:g} d is found at "
            f"{len(keep)} time(s); need >= 2"
        )
    dropped = sorted(set(range(t.size)) - set(keep))
    out = xr.Dataset(
        {
            "density_profile": (
                ("time", "x"),
                np.array(profiles),
                {
                    "units": "1",
                    "long_name": "mean solid fraction in the band under the detachment front",
                },
            ),
            "front_height": (
                ("time",),
                front[keep],
                {"units": "m", "long_name": "height of the detachment front"},
            ),
            "band_rows": (
                ("time",),
                np.array(rows_used, dtype=np.int32),
                {"units": "1", "long_name": "grid rows averaged in the band"},
            ),
            "front_height_all": (
                ("record_time",),
                front_all,
                {
                    "units": "m",
                    "long_name": "height of the detachment front at every record (NaN: "
                    "none, or its band below the floor)",
                },
            ),
        },
        coords={
            "record_time": ("record_time", t, {"units": "s", "long_name": "every record's time"}),
            "time": time_coord(t[keep]),
            "x": ("x", src.x, {"units": "m", "long_name": "horizontal position"}),
        },
        attrs={
            "grain_diameter": d,
            "periodic": int(src.periodic),
            "front_threshold": threshold,
            "pack_solid_fraction": s_pack,
            "band_height_d": band,
            "cell_d": round(src.cell / d, 9),
            "input": name,
            "dropped_times": ", ".join(f"{t[i]:.6g}" for i in dropped) or "none",
            # of them, those whose band a reduced field does not hold (its window placed by
            # another front): their front is in front_height_all
            "unheld_times": ", ".join(f"{t[i]:.6g}" for i in unheld) or "none",
            # when the pack's top empties [s] (NaN: never; analysis/front.py)
            "pack_top_empties": top_empties(
                t, src.native_y, src.native_mean, s_pack, d, OPTIONS.top_band, threshold
            ),
            "pack_top_band_d": OPTIONS.top_band,
        },
    )
    if not math.isclose(src.cell, float(fields["x"].values[1] - fields["x"].values[0])):
        out.attrs["cells"] = f"blocks of {factor} x {factor} cells of the field"
    for key in ("fluid", "viscosity", "seed", "config_json", "complete"):
        if key in fields.attrs:
            out.attrs[key] = fields.attrs[key]
    out.attrs.update(
        file_attrs(
            "density profiles under the detachment front (granular-rt)",
            fields.attrs,
            f"profiles of {name}, band {band:g} d, "
            f"threshold {threshold:g}, cells of {src.cell / d:g} d",
        )
    )
    return out
