"""Log-binned spectra of a group: the curves every exponent estimator works on.

A group is a list of spectra datasets (``grt spectra`` output: replicate spectra, variance,
grain diameter d), for example all grain sizes of the air runs. Lengths are in units of d.

- Bins of d k, ``bins_per_decade`` (8) per decade, shared by all files of the group. A bin
  sits at the mean log d k of the modes it holds (not at the centre of its edges: modes are
  evenly spaced in k, so a log bin's modes crowd towards its upper edge, and a steep spectrum
  read at the edges' centre comes out too shallow).
- The value of a bin is the mean over its modes of the log of each mode's periodogram
  averaged over the n replicates, corrected for the log's bias: a mean of n exponentially
  distributed ordinates has E[ln mean] = ln S + psi(n) - ln n (-0.58 for one replicate, -0.05
  for ten). A mean of logs at the mean log k is exact on any power law, however steep, where
  the log of a mean over a log bin is not (its modes' spread in k weighs the mean towards the
  bin's low end by an amount that grows with the steepness and with the number of modes: on
  S ~ k^-3, 1.03 for zeta = 1 in a 150 d cell). Its error is sqrt(psi'(n) / modes).
- A file's replicates may live over different times (``replicate_alive`` of
  :func:`~granular_rt.analysis.spectra.spectra_dataset`): each time averages the n(t)
  replicates alive then, with the bias and error of n(t); a time none of them has (in a
  bootstrap resample) is left out.
- Where a file has more than ``max_times`` times after t = 0, neighbouring times are averaged
  (their bias-corrected logs) in log-spaced time bins (PHYSICS_NOTES pitfall 3); a curve's
  time is their geometric mean.
- The high-k cut: wavelengths of at least 6 cells and 3 d (grid and grain scales,
  PHYSICS_NOTES pitfall 2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import xarray as xr
from scipy.special import polygamma, psi

from .spectra import AnalysisError

__all__ = [
    "Curve",
    "binned_group",
    "check_spectra",
    "high_k_cut",
    "grid_spacing",
    "alive_mask",
    "replicate_mean",
    "CUT_CELLS",
    "CUT_DIAMETERS",
]

CUT_CELLS = 6.0  # shortest wavelength used, in analysis cells
CUT_DIAMETERS = 3.0  # shortest wavelength used, in grain diameters


@dataclass
class Curve:
    """One binned spectrum: a file (grain size) at a time (or a bin of neighbouring times)."""

    file: int  # index of its file in the group
    time: float  # [s]
    d: float  # grain diameter [m]
    dk: np.ndarray  # bin positions in d k (mean log d k of their modes)
    log_power: np.ndarray  # the bin's mean of ln S [m] over its modes, bias-corrected
    log_err: np.ndarray  # standard error of log_power
    k_hi: float  # the high-k cut in d k
    mode_dk: np.ndarray  # the unbinned modes: d k ...
    mode_power: np.ndarray  # ... and their mean periodogram S [m] (replicates, times)
    n_samples: int  # replicate spectra averaged into each mode's value (mean over times)
    noise_floor: float = 0.0  # the grain-noise floor S_g [m] (spectra.grain_noise_floor)

    @property
    def power(self) -> np.ndarray:
        """The bin's power S [m] (geometric mean over its modes, bias-corrected)."""
        return np.exp(self.log_power)

    def below_cut(self) -> np.ndarray:
        return self.dk <= self.k_hi * (1 + 1e-9)


def alive_mask(ds: xr.Dataset) -> np.ndarray:
    """(replicate, time) bool: where each replicate's spectrum is used (all, in files
    without ``replicate_alive``)."""
    if "replicate_alive" in ds:
        return ds["replicate_alive"].values.astype(bool)
    return np.ones((ds.sizes["replicate"], ds.sizes["time"]), dtype=bool)


def replicate_mean(values: np.ndarray, alive: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(the mean over the replicates alive at each time, their count): ``values``
    (replicate, time, ...), ``alive`` (replicate, time); NaN where none is."""
    n = alive.sum(axis=0)
    extra = (1,) * (values.ndim - 2)
    total = np.where(alive.reshape(alive.shape + extra), values, 0.0).sum(axis=0)
    count = n.reshape(n.shape + extra)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = total / count
    return np.where(count > 0, mean, np.nan), n


def check_spectra(ds: xr.Dataset, name: str) -> None:
    """Stop with a message naming the file where a spectra dataset cannot be analysed."""
    for var in ("replicate_power", "replicate_variance"):
        if var not in ds:
            raise AnalysisError(f"{name}: no variable {var} (a spectra.nc of grt spectra)")
    for attr in ("grain_diameter", "length"):
        if attr not in ds.attrs:
            raise AnalysisError(f"{name}: no attribute {attr}")
    alive = alive_mask(ds)
    if alive.shape != ds["replicate_power"].shape[:2]:
        raise AnalysisError(f"{name}: replicate_alive does not match replicate_power's shape")
    if not np.all(np.isfinite(ds["replicate_power"].values[alive])):
        raise AnalysisError(f"{name}: replicate_power is not finite where its replicate is alive")
    t = ds["time"].values
    if np.any(np.diff(t) <= 0):
        raise AnalysisError(f"{name}: time is not increasing")
    if np.sum(t > 0) < 2:
        raise AnalysisError(f"{name}: {np.sum(t > 0)} time(s) after t = 0; a collapse needs >= 2")


def grid_spacing(ds: xr.Dataset) -> float:
    """The profile's grid spacing [m] (N = 2 (n_k - 1) points for an even length N)."""
    return float(ds.attrs["length"]) / (2 * (ds.sizes["k"] - 1))


def high_k_cut(ds: xr.Dataset, cut_scale: float = 1.0) -> float:
    """The high-k cut in d k: wavelengths of at least 6 cells and 3 d (times ``cut_scale``,
    > 1 for a more cautious cut)."""
    d = float(ds.attrs["grain_diameter"])
    shortest = cut_scale * max(CUT_CELLS * grid_spacing(ds), CUT_DIAMETERS * d)
    return d * 2 * np.pi / shortest


def _time_bins(t: np.ndarray, max_bins: int) -> list[np.ndarray]:
    """Indices of the times t > 0, grouped into at most max_bins log-spaced bins."""
    idx = np.flatnonzero(t > 0)
    if idx.size <= max_bins:
        return [np.array([i]) for i in idx]
    edges = np.geomspace(t[idx[0]], t[idx[-1]] * (1 + 1e-12), max_bins + 1)
    which = np.clip(np.searchsorted(edges, t[idx], side="right") - 1, 0, max_bins - 1)
    return [idx[which == b] for b in range(max_bins) if np.any(which == b)]


def _edges(spectra: list[xr.Dataset], bins_per_decade: int) -> np.ndarray:
    lo = min(float(ds.attrs["grain_diameter"]) * float(ds["k"].values[1]) for ds in spectra)
    hi = max(float(ds.attrs["grain_diameter"]) * float(ds["k"].values[-1]) for ds in spectra)
    return 10 ** (
        np.arange(
            math.floor(math.log10(lo) * bins_per_decade),
            math.ceil(math.log10(hi) * bins_per_decade) + 1,
        )
        / bins_per_decade
    )


def binned_group(
    spectra: list[xr.Dataset],
    replicates: list[np.ndarray] | None = None,
    bins_per_decade: int = 8,
    max_times: int = 16,
    cut_scale: float = 1.0,
    k_max: float | None = None,
) -> list[Curve]:
    """Log-binned curves of every file of a group (module docstring); ``replicates``: the
    replicate indices to use per file (a bootstrap resample), default all; ``k_max``: a
    high-k cut in d k below the files' own (to analyse other cells over the same k range)."""
    edges = _edges(spectra, bins_per_decade)
    curves = []
    for f, ds in enumerate(spectra):
        d = float(ds.attrs["grain_diameter"])
        dk = d * ds["k"].values[1:]
        rp = ds["replicate_power"].values[:, :, 1:].astype(np.float64)
        alive = alive_mask(ds)
        if replicates is not None:
            rp, alive = rp[replicates[f]], alive[replicates[f]]
        mean, n_t = replicate_mean(rp, alive)  # (time, mode), (time,)
        which = np.digitize(dk, edges) - 1
        bins, counts = np.unique(which, return_counts=True)
        member = (which[None, :] == bins[:, None]).astype(np.float64) / counts[:, None]
        centres = np.exp(member @ np.log(dk))
        n_safe = np.maximum(n_t, 1)
        bias = psi(n_safe) - np.log(n_safe)  # (time,)
        var_log = polygamma(1, n_safe)  # (time,): of a mode's ln S
        k_hi = high_k_cut(ds, cut_scale)
        if k_max is not None:  # (a more cautious cut moves it as it moves the own)
            k_hi = min(k_hi, float(k_max) / cut_scale)
        t = np.where(n_t > 0, ds["time"].values, -1.0)  # (a time none has is left out)
        floor = np.zeros(t.size)
        if "replicate_noise_floor" in ds:
            fl = ds["replicate_noise_floor"].values
            floor = replicate_mean(fl[replicates[f]] if replicates is not None else fl, alive)[0]
        with np.errstate(divide="ignore", invalid="ignore"):
            log_modes = np.log(mean) - bias[:, None]  # (time, mode): unbiased ln S
        for group in _time_bins(t, max_times):
            lm = log_modes[group].mean(axis=0)  # geometric mean over the time bin
            finite = np.isfinite(lm)
            if finite.all():
                log_power = member @ lm
            else:  # modes of zero power (constant profiles) leave their bin
                used = member * finite[None, :]
                with np.errstate(invalid="ignore", divide="ignore"):
                    log_power = (used @ np.where(finite, lm, 0.0)) / used.sum(axis=1)
                log_power[~np.isfinite(log_power)] = -np.inf
            err = np.sqrt(var_log[group].sum() / counts) / group.size
            curves.append(
                Curve(
                    f,
                    float(np.exp(np.mean(np.log(t[group])))),
                    d,
                    centres,
                    log_power,
                    err,
                    k_hi,
                    dk,
                    mean[group].mean(axis=0),
                    int(round(float(n_t[group].mean()))),
                    float(floor[group].mean()),
                )
            )
    return curves
