"""What a run's analysis sees around such profiles: a detachment front that fills and dies
(:func:`with_front`), the grains' own noise (:func:`with_grain_noise`), and a
``fields.nc``-like solid fraction with known fronts and bands (:func:`banded_fields`)."""

from __future__ import annotations

import numpy as np
import xarray as xr

__all__ = ["with_front", "with_grain_noise", "banded_fields"]


# -- a front that lives and dies -------------------------------------------------------------


def with_front(
    ds: xr.Dataset,
    rng: np.random.Generator,
    *,
    fills_at: float | None = None,
    ends_at: float | None = None,
    rise_d_per_s: float = 200.0,
    jump_d: float = 60.0,
    dead_noise: float = 1.0,
) -> xr.Dataset:
    """The profiles of ``ds`` under a detachment front that rises at ``rise_d_per_s``
    [d/s] from 100 d: before ``fills_at`` [s] the band holds a tenth of the solid (the
    profile scaled by 0.1: the band still filling), after ``ends_at`` [s] the front has
    jumped ``jump_d`` d up (broken through) and the profiles are white noise of standard
    deviation ``dead_noise`` about 0.5, a dead front's rows. ``front_height`` [m] is set
    at every time."""
    d = float(ds.attrs["grain_diameter"])
    t = ds["time"].values
    height = (100.0 + rise_d_per_s * t) * d
    rho = ds["density_profile"].values.copy()
    if fills_at is not None:
        early = t < fills_at
        rho[early] *= 0.1
    if ends_at is not None:
        late = t > ends_at
        height[late] += jump_d * d
        rho[late] = 0.5 + dead_noise * rng.standard_normal((int(late.sum()), rho.shape[1]))
    out = ds.copy()
    out["density_profile"] = (("time", "x"), rho, ds["density_profile"].attrs)
    out["front_height"] = (("time",), height, {"units": "m", "long_name": "front height"})
    return out


def with_grain_noise(
    ds: xr.Dataset,
    rng: np.random.Generator,
    *,
    band_d: float = 10.0,
    pack_solid_fraction: float = 0.0,
) -> xr.Dataset:
    """The profiles of ``ds`` with white noise added at the grain-noise floor that
    :func:`granular_rt.analysis.spectra.grain_noise_floor` estimates for a band of
    ``band_d`` d of monodisperse grains packed at ``pack_solid_fraction`` (0: at random)
    holding the profile's mean solid fraction; the attributes it reads are set."""
    from ..analysis.spectra import grain_noise_floor

    out = ds.assign_attrs(band_height_d=float(band_d), pack_solid_fraction=pack_solid_fraction)
    floor = grain_noise_floor(out)  # [m], per time
    dx = float(ds["x"].values[1] - ds["x"].values[0])
    sigma = np.sqrt(np.pi * floor / dx)  # white noise of variance s^2: S = s^2 dx / pi
    rho = ds["density_profile"].values
    noisy = rho + sigma[:, None] * rng.standard_normal(rho.shape)
    return out.assign(density_profile=(("time", "x"), noisy, ds["density_profile"].attrs))


def banded_fields(
    fronts_d,
    nx: int = 64,
    ny: int = 100,
    pack: float = 0.8,
    below: float = 0.05,
    seed: int = 0,
    diameter: float = 1e-4,
):
    """``solid_fraction(time, y, x)`` on cells of one grain ``diameter`` [m] (in SI units,
    as in a fields.nc): a pack from the top wall down to ``fronts_d`` [d] (one front per
    record, 0.01 s apart), ``below`` under it, and in the 10 d band under each front
    ``below + 0.1 (1 + sin(2 pi 4 x / width))``, with noise of 0.001 (``seed``)."""
    rng = np.random.default_rng(seed)
    d = diameter
    y = (np.arange(ny) + 0.5) * d
    x = (np.arange(nx) + 0.5) * d
    sf = np.empty((len(fronts_d), ny, nx))
    for i, f in enumerate(fronts_d):
        col = np.where(y >= f * d, pack, below)[:, None] * np.ones(nx)
        under = (y < f * d) & (y >= (f - 10) * d)
        col[under] = below + 0.1 * (1 + np.sin(2 * np.pi * 4 * x / (nx * d)))
        sf[i] = col + 0.001 * rng.standard_normal((ny, nx))
    return xr.Dataset(
        {"solid_fraction": (("time", "y", "x"), sf.astype(np.float32), {"units": "1"})},
        coords={
            "time": ("time", np.arange(len(fronts_d)) * 0.01, {"units": "s"}),
            "y": ("y", y, {"units": "m"}),
            "x": ("x", x, {"units": "m"}),
        },
        attrs={"grain_diameter": d, "periodic_x": 0},
    )
