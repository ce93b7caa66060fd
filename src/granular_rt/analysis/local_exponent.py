"""The local exponent of a group's spectra and its plateau: is there a power-law range?

The local exponent of a spectrum, zeta_loc = -(d ln S / d ln k + 1) / 2, is zeta exactly where
S ~ k^-(1+2 zeta). Under Family-Vicsek scaling it is a function of the scaled wavenumber
X = d k (t / tau)^(1/z) alone (zeta - (1/2) d ln g / d ln X), constant (= zeta) where g is
flat. Here it is the log-log slope over 3 neighbouring bins of each binned curve, pooled over
all curves of the group against X above the crossover (X >= 1) and below the high-k cut, and
averaged in bins of log X (``BINS_PER_DECADE`` 8).

A plateau is a run of consecutive X bins at least ``PLATEAU_DECADES`` (half a decade) wide in
which every bin's mean lies within ``PLATEAU_TOLERANCE`` (0.05, the tolerance our zeta tests
assert) of the run's mean. The widest such run is reported, with its mean as the plateau's
value; where there is none, the range the local exponent spans says how far the spectra are
from a power law.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .binning import Curve

__all__ = ["local_zeta", "Plateau", "plateau", "PLATEAU_DECADES", "PLATEAU_TOLERANCE"]

PLATEAU_DECADES = 0.5
PLATEAU_TOLERANCE = 0.05
BINS_PER_DECADE = 8


def local_zeta(dk: np.ndarray, power: np.ndarray, width: int = 3):
    """(bin positions, -(slope + 1) / 2) with the log-log slope of S fitted over ``width``
    neighbouring bins: the exponent zeta of S ~ k^-(1+2 zeta) at each scale."""
    lk, ls = np.log(np.asarray(dk, float)), np.log(np.asarray(power, float))
    half = width // 2
    if lk.size < width:
        return np.array([]), np.array([])
    win = np.lib.stride_tricks.sliding_window_view
    x, y = win(lk, width), win(ls, width)
    xm = x - x.mean(axis=1, keepdims=True)
    slope = (xm * (y - y.mean(axis=1, keepdims=True))).sum(axis=1) / (xm**2).sum(axis=1)
    return np.asarray(dk)[half : lk.size - half], -(slope + 1.0) / 2.0


@dataclass
class Plateau:
    found: bool
    value: float  # the plateau's mean local exponent (nan without one)
    x_lo: float  # its range in X (or in d k where z, tau are not known)
    x_hi: float
    decades: float  # its width
    reason: str  # "" when found; else what the local exponent does
    x: np.ndarray  # the pooled curve: X bin centres ...
    zeta: np.ndarray  # ... and the mean local exponent in each
    scaled: bool  # X is d k (t / tau)^(1/z) (False: d k, z or tau unknown)


def _scaled_x(c: Curve, dk: np.ndarray, z: float, tau: float) -> np.ndarray:
    return dk * (c.time / tau) ** (1.0 / z)


def plateau(
    curves: list[Curve],
    z: float,
    tau: float,
    *,
    min_decades: float = PLATEAU_DECADES,
    tolerance: float = PLATEAU_TOLERANCE,
) -> Plateau:
    """The local exponent pooled against X = d k (t / tau)^(1/z) above the crossover, and its
    widest plateau (module docstring). Without finite z and tau, against d k."""
    scaled = math.isfinite(z) and math.isfinite(tau) and z > 0 and tau > 0
    xs, zs = [], []
    for c in curves:
        m = c.below_cut() & np.isfinite(c.log_power)
        dk, zl = local_zeta(c.dk[m], c.power[m])
        if dk.size == 0:
            continue
        x = _scaled_x(c, dk, z, tau) if scaled else dk
        keep = x >= 1.0 if scaled else np.ones(x.size, bool)
        xs.append(x[keep])
        zs.append(zl[keep])
    x = np.concatenate(xs) if xs else np.array([])
    zl = np.concatenate(zs) if zs else np.array([])
    empty = Plateau(
        False, math.nan, math.nan, math.nan, 0.0, "", np.array([]), np.array([]), scaled
    )
    if x.size == 0:
        empty.reason = "no local exponent above the crossover below the cut"
        return empty
    lx = np.log10(x)
    first = math.floor(lx.min() * BINS_PER_DECADE)
    idx = np.floor(lx * BINS_PER_DECADE).astype(int) - first
    n_bins = int(idx.max()) + 1
    counts = np.bincount(idx, minlength=n_bins)
    sums = np.bincount(idx, weights=zl, minlength=n_bins)
    filled = counts > 0
    means = np.where(filled, sums / np.maximum(counts, 1), np.nan)
    centres = 10 ** ((first + np.arange(n_bins) + 0.5) / BINS_PER_DECADE)
    best = (0, -1)  # the widest run [i, j] of filled bins within the tolerance
    for i in range(n_bins):
        if not filled[i]:
            continue
        lo = hi = means[i]
        for j in range(i, n_bins):
            if not filled[j]:
                break
            lo, hi = min(lo, means[j]), max(hi, means[j])
            if hi - lo > 2 * tolerance:
                break
            if j - i > best[1] - best[0]:
                best = (i, j)
    i, j = best
    decades = (j - i + 1) / BINS_PER_DECADE if j >= i else 0.0
    out = Plateau(
        False, math.nan, math.nan, math.nan, decades, "", centres[filled], means[filled], scaled
    )
    where = "X" if scaled else "d k"
    if j >= i and decades >= min_decades - 1e-9:
        out.found = True
        out.value = float(np.mean(means[i : j + 1]))
        out.x_lo = float(10 ** ((first + i) / BINS_PER_DECADE))
        out.x_hi = float(10 ** ((first + j + 1) / BINS_PER_DECADE))
        return out
    span = means[filled]
    out.reason = (
        f"no plateau of {min_decades:g} decade (+-{tolerance:g}): the local exponent "
        f"spans {span.min():.2f} to {span.max():.2f} over {where} in "
        f"[{centres[filled][0]:.3g}, {centres[filled][-1]:.3g}]"
        f" (widest flat run {decades:.2f} decade)"
    )
    return out
