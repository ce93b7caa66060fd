"""Density profiles under the front (DESIGN section 7, step 2): rho(x, t) is the mean of the
solid fraction over a band of height ``band`` (default 10 d) just below the detachment front.
Times at which the band does not fit above the floor, or with no front, are dropped (and
listed in the attributes)."""

from __future__ import annotations

import numpy as np
import xarray as xr

from .front import DEFAULT_THRESHOLD, front_height, pack_solid_fraction
from .spectra import AnalysisError

__all__ = ["DEFAULT_BAND", "profiles_from_fields"]

DEFAULT_BAND = 10.0  # [d]


def profiles_from_fields(fields: xr.Dataset, *, band: float = DEFAULT_BAND,
                         threshold: float = DEFAULT_THRESHOLD, name: str = "fields") \
        -> xr.Dataset:
    """profiles.nc from a fields.nc dataset (solid_fraction(time, y, x), grain_diameter)."""
    if "solid_fraction" not in fields:
        raise AnalysisError(f"{name}: no variable solid_fraction(time, y, x)")
    if "grain_diameter" not in fields.attrs:
        raise AnalysisError(f"{name}: no attribute grain_diameter [m]")
    sf = fields["solid_fraction"].transpose("time", "y", "x")
    if sf.sizes["time"] < 2:
        raise AnalysisError(f"{name}: {sf.sizes['time']} time(s); a profile series needs >= 2")
    t = fields["time"].values
    if np.any(np.diff(t) <= 0):
        raise AnalysisError(f"{name}: time is not increasing")
    if not 0.0 < threshold < 1.0:
        raise AnalysisError(f"--threshold {threshold:g}: must be > 0 and < 1")
    if band <= 0:
        raise AnalysisError(f"--band {band:g}: must be > 0 (grain diameters)")
    d = float(fields.attrs["grain_diameter"])
    y = fields["y"].values
    values = sf.values.astype(np.float64)
    mean = values.mean(axis=2)
    s_pack = pack_solid_fraction(mean[0])
    front = front_height(y, mean, s_pack, threshold)
    height = band * d
    keep, rows_used, profiles = [], [], []
    for i, yf in enumerate(front):
        if not np.isfinite(yf):
            continue
        rows = (y < yf) & (y >= yf - height)
        if yf - height < y[0] - 0.5 * (y[1] - y[0]) or not rows.any():
            continue
        keep.append(i)
        rows_used.append(int(rows.sum()))
        profiles.append(values[i][rows].mean(axis=0))
    if len(keep) < 2:
        raise AnalysisError(f"{name}: the front (threshold {threshold:g} of the pack's solid "
                            f"fraction {s_pack:.3f}) with a band of {band:g} d is found at "
                            f"{len(keep)} time(s); need >= 2")
    dropped = sorted(set(range(t.size)) - set(keep))
    out = xr.Dataset(
        {"density_profile": (("time", "x"), np.array(profiles),
                             {"units": "1", "long_name": "mean solid fraction in the band "
                              "under the detachment front"}),
         "front_height": (("time",), front[keep],
                          {"units": "m", "long_name": "height of the detachment front"}),
         "band_rows": (("time",), np.array(rows_used),
                       {"units": "1", "long_name": "grid rows averaged in the band"})},
        coords={"time": ("time", t[keep], {"units": "s", "long_name": "time since release"}),
                "x": ("x", fields["x"].values, {"units": "m",
                                                "long_name": "horizontal position"})},
        attrs={"grain_diameter": d, "periodic": int(fields.attrs.get("periodic_x", 0)),
               "front_threshold": threshold, "pack_solid_fraction": s_pack,
               "band_height_d": band, "source": name,
               "dropped_times": ", ".join(f"{t[i]:.6g}" for i in dropped) or "none"})
    for key in ("fluid", "viscosity", "seed", "config_json", "granular_rt_version"):
        if key in fields.attrs:
            out.attrs[key] = fields.attrs[key]
    return out
