"""Finger wavelength and front position versus time, in units of d: the size invariance the
paper states for its four air grain sizes (its simulation figure at four grain/system sizes).

From a spectra file of one parameter point (``grt spectra``, which also carries the
detachment front of its replicates):

- finger wavelength lambda(t) = 2 pi / <k>, with the spectral centroid
  <k> = sum k S(k, t) / sum S(k, t) over 0 < k <= k_cut, k_cut the analysis cut (wavelengths
  of at least 6 cells and 3 d). For a profile of fingers of one spacing lambda_0 the spectrum
  peaks at 2 pi / lambda_0 and the centroid recovers lambda_0 (tested); for a broad spectrum it
  is the power-weighted typical scale.
- front rise r(t) = h_f(t) - h_f(t_0), the detachment front's height above its height at the
  first time: positive as grains leave the pack's lower boundary, negative while the whole pack
  first slides down from the top wall.

Both divided by d. Size invariance holds when r/d and lambda/d of all sizes fall on one curve
at the same physical time; ``invariance_spread`` measures how far they are from it.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from ..cf import time_coord
from .binning import high_k_cut as _cut_dk
from .spectra import AnalysisError
from .times import same_time_tolerance

__all__ = ["finger_wavelength", "front_rise", "size_invariance", "invariance_spread"]


def _cut(ds: xr.Dataset) -> float:
    """The analysis cut in k [rad/m] (the scaling fit's: wavelengths >= 6 cells and 3 d)."""
    return _cut_dk(ds) / float(ds.attrs["grain_diameter"])


def finger_wavelength(spectra: xr.Dataset) -> xr.DataArray:
    """lambda(t) = 2 pi / <k> [m], the spectral centroid below the cut (module docstring)."""
    k = spectra["k"].values
    use = (k > 0) & (k <= _cut(spectra) * (1 + 1e-9))
    s = spectra["power"].values[:, use]
    total = s.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        centroid = (s * k[use]).sum(axis=1) / total
        lam = np.where(total > 0, 2 * np.pi / centroid, np.nan)
    return xr.DataArray(
        lam,
        coords={"time": spectra["time"]},
        dims="time",
        attrs={"units": "m", "long_name": "finger wavelength 2 pi / <k>"},
    )


def front_rise(spectra: xr.Dataset, name: str = "spectra") -> xr.DataArray:
    """r(t) = h_f(t) - h_f(t_0) [m], the mean over replicates (module docstring)."""
    if "front_height" not in spectra:
        raise AnalysisError(
            f"{name}: no variable front_height (grt spectra writes it from "
            "the profiles' front; a file from an older grt spectra lacks it: "
            "make it again, in the workflow with snakemake -R spectra)"
        )
    h = spectra["front_height"].values
    return xr.DataArray(
        h - h[0],
        coords={"time": spectra["time"]},
        dims="time",
        attrs={"units": "m", "long_name": "front rise above its first height"},
    )


def size_invariance(spectra: list[xr.Dataset], names=None) -> xr.Dataset:
    """Front rise and finger wavelength in units of d, per file (one grain size each), on the
    times all files share: variables front_rise_d(size, time), wavelength_d(size, time) and
    the coordinate grain_diameter(size) [m]."""
    if not spectra:
        raise AnalysisError("no spectra given")
    names = list(names or [f"spectra #{i + 1}" for i in range(len(spectra))])
    tol = same_time_tolerance(spectra)  # (records a fraction of a step apart are one time)
    common = spectra[0]["time"].values
    for ds in spectra[1:]:
        t = ds["time"].values
        common = common[(np.abs(common[:, None] - t[None, :]) <= tol).any(axis=1)]
    if common.size == 0:
        raise AnalysisError(f"{', '.join(names)} have no time in common")
    rise, lam, d = [], [], []
    for ds, name in zip(spectra, names, strict=True):
        ds = ds.sel(time=common, method="nearest")
        di = float(ds.attrs["grain_diameter"])
        rise.append(front_rise(ds, name).values / di)
        lam.append(finger_wavelength(ds).values / di)
        d.append(di)
    return xr.Dataset(
        {
            "front_rise_d": (
                ("size", "time"),
                np.array(rise),
                {"units": "1", "long_name": "front rise / d"},
            ),
            "wavelength_d": (
                ("size", "time"),
                np.array(lam),
                {"units": "1", "long_name": "finger wavelength / d"},
            ),
        },
        coords={
            "time": time_coord(common),
            "grain_diameter": ("size", np.array(d), {"units": "m"}),
            "name": ("size", names),
        },
        attrs={
            "wavelength": "2 pi / <k>, spectral centroid below the analysis cut",
            "front_rise": "h_f(t) - h_f(t_0), replicate mean",
        },
    )


def invariance_spread(values: np.ndarray) -> np.ndarray:
    """Per time, the spread of a quantity across sizes relative to its mean:
    (max - min) / |mean| (NaN where the mean is 0)."""
    v = np.asarray(values, dtype=np.float64)
    mean = np.nanmean(v, axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(
            mean != 0, (np.nanmax(v, axis=0) - np.nanmin(v, axis=0)) / np.abs(mean), np.nan
        )
