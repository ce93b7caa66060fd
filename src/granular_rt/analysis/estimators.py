"""The point estimates of a group's exponents (:func:`estimate`); the errors around them are
:mod:`.scaling`'s.

Estimators:

1. zeta and z, jointly: the best collapse of the curves (:mod:`.collapse`: a quality that
   assumes nothing about the scaling function's shape, minimised over (zeta, z)).
2. tau: the master curve's crossover put at X = d k (t / tau)^(1/z) = 1 (a fit of
   Y = C X^s / (1 + (X / X*)^s) with a free low-X slope s, so a peaked master curve is
   placed at its peak's flank, not at a bound).
3. beta: sigma(t) ~ t^beta (one slope, an intercept per file) over the times at which the
   correlation length 2 pi d (t / tau)^(1/z) lies between 8 cells and L/4 (before
   saturation), if they span a factor 1.5 at least; all times where z or tau are
   undetermined.
   gamma = (1 + 2 zeta) / z, how S grows at fixed X (S ~ t^gamma): where the collapse's
   valley runs along zeta and z together, it fixes gamma better than either.
4. zeta_s, the spectral roughness exponent: S ~ k^-(1+2 zeta_s) fitted to the unbinned modes
   by the Whittle likelihood (an amplitude per curve; unbiased for the exponentially
   distributed periodogram, no binning), in the window from 3 k_c(t) to the cut, or a given
   d k window. Under Family-Vicsek scaling zeta_s = zeta; under anomalous scaling
   (S = k^-(1+2 zeta) s(k t^(1/z)) with s(u) ~ u^(2 (zeta - zeta_s)) above the crossover,
   Ramasco, Lopez and Rodriguez, PRL 84, 2199, 2000) they differ, and
   kappa: the high-k branches move in time, S ~ t^kappa at fixed k above 3 k_c (one slope,
   an offset per file and bin): kappa = 0 is Family-Vicsek (PHYSICS_NOTES pitfall 8),
   kappa = 2 (zeta - zeta_s) / z anomalous.
5. The local exponent's plateau (:mod:`.local_exponent`): whether the spectra have a power-law
   range at all, and zeta there.
6. zeta_hdc: the height-difference correlation C(l) ~ l^(2 zeta), 3 cells <= l <= 1/(4 k_c).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares, minimize_scalar
from scipy.special import polygamma, psi

from ..errors import AnalysisError
from . import collapse as col
from .binning import Curve, alive_mask, binned_group, grid_spacing, replicate_mean
from .kappa import kappa_by_x

__all__ = ["Estimate", "estimate", "BETA_SPAN"]

BETA_SPAN = 1.5  # beta's times must span at least this factor


def _tau(data: col.CollapseData, zeta: float, z: float) -> tuple[float, float]:
    """(tau [s], master level) from the crossover of the master curve at (zeta, z)."""
    a = 1.0 + 2.0 * zeta
    xs, ys = [], []
    for i in range(data.n_curves):
        k = data.n[i]
        xs.append(data.lndk[i, :k] + data.lnt[i] / z)
        ys.append(data.ly0[i, :k] + a * data.lndk[i, :k])
    x, y = np.concatenate(xs), np.concatenate(ys)

    # ln Y = ln C + s x - ln(1 + exp(s (x - x*))): slope s below X*, flat above
    def resid(p):
        log_c, x_star, s = p
        return y - (log_c + s * x - np.logaddexp(0.0, s * (x - x_star)))

    x0 = float(np.median(x))
    try:
        r = least_squares(
            resid,
            [float(np.median(y)) - a * x0, x0, a],
            bounds=([-np.inf, x.min() - 3, 0.2], [np.inf, x.max() + 3, 12.0]),
        )
    except ValueError:
        return math.nan, math.nan
    log_c, x_star, s = r.x
    if not (x.min() < x_star < x.max()) or s <= 0.21 or s >= 11.9:
        return math.nan, math.nan
    return float(math.exp(z * x_star)), float(math.exp(log_c + s * x_star))


def _within_slope(groups):
    """One slope, an intercept per group: groups of (x, y, w)."""
    num = den = 0.0
    for x, y, w in groups:
        if x.size < 2:
            continue
        xm = np.sum(w * x) / np.sum(w)
        ym = np.sum(w * y) / np.sum(w)
        num += np.sum(w * (x - xm) * (y - ym))
        den += np.sum(w * (x - xm) ** 2)
    return num / den if den > 0 else math.nan


def _width_dof(ds, replicates, f) -> np.ndarray:
    """The effective degrees of freedom of each time's replicate-mean variance: a Gaussian
    profile's variance is a sum of its modes' periodograms, each exponential (2 degrees of
    freedom), so nu = 2 n (sum S)^2 / sum S^2 over the modes (Satterthwaite), n the
    replicates averaged. A spectrum peaked at a few modes has few, and its log's bias
    psi(nu / 2) - ln(nu / 2) grows as the peak moves to the longest wavelengths."""
    rp, alive = ds["replicate_power"].values[:, :, 1:].astype(np.float64), alive_mask(ds)
    if replicates is not None:
        rp, alive = rp[replicates[f]], alive[replicates[f]]
    mean, n_t = replicate_mean(rp, alive)
    with np.errstate(invalid="ignore", divide="ignore"):
        return 2.0 * n_t * mean.sum(axis=1) ** 2 / (mean * mean).sum(axis=1)


def _beta(spectra, replicates, z, tau, xi_lo_cells=8.0, xi_hi_fraction=0.25):
    """(beta, (t_first, t_last) used, reason or ""): the slope of ln sigma on ln t, each
    time's ln sigma^2 corrected for the log's bias and weighted by its variance at the
    variance's effective degrees of freedom (:func:`_width_dof`)."""
    use_xi = math.isfinite(z) and math.isfinite(tau)
    groups, used = [], []
    for f, ds in enumerate(spectra):
        d = float(ds.attrs["grain_diameter"])
        length = float(ds.attrs["length"])
        t = ds["time"].values
        var, alive = ds["replicate_variance"].values, alive_mask(ds)
        if replicates is not None:
            var, alive = var[replicates[f]], alive[replicates[f]]
        var = replicate_mean(var, alive)[0]
        nu = _width_dof(ds, replicates, f)
        with np.errstate(invalid="ignore"):
            m = (t > 0) & (var > 0) & (nu > 0)
        if use_xi:
            xi = 2 * np.pi * d * (np.clip(t, 1e-300, None) / tau) ** (1.0 / z)
            m &= (xi >= xi_lo_cells * grid_spacing(ds)) & (xi <= xi_hi_fraction * length)
        if m.sum() >= 2:
            half = nu[m] / 2.0
            log_sigma = 0.5 * (np.log(var[m]) - (psi(half) - np.log(half)))
            groups.append((np.log(t[m]), log_sigma, 1.0 / polygamma(1, half)))
            used.extend(t[m].tolist())
    if len(used) < 3 or max(used) < BETA_SPAN * min(used):
        span = f" ({min(used):.3g}-{max(used):.3g} s)" if used else ""
        return (
            math.nan,
            (math.nan, math.nan),
            (
                f"the correlation length lies between 8 cells and {xi_hi_fraction:g} L (before "
                f"saturation) over less than a factor {BETA_SPAN:g} in time{span}"
            ),
        )
    return _within_slope(groups), (min(used), max(used)), ""


def _whittle_slope(curves: list[Curve], windows) -> tuple[float, tuple]:
    """The exponent alpha of S = A_c (dk)^-alpha (an amplitude per curve) maximising the
    Whittle likelihood of the unbinned modes in each curve's window; (alpha, (lo, hi))."""
    sets = []
    lo_used, hi_used = math.inf, 0.0
    for c, win in zip(curves, windows, strict=True):
        if win is None:
            continue
        lo, hi = win
        m = (c.mode_dk >= lo) & (c.mode_dk <= hi) & (c.mode_power > 0)
        if m.sum() < 4:
            continue
        sets.append((np.log(c.mode_dk[m]), c.mode_power[m], float(c.n_samples)))
        lo_used, hi_used = min(lo_used, lo), max(hi_used, hi)
    if not sets:
        return math.nan, (math.nan, math.nan)

    def nll(alpha):
        total = 0.0
        for lk, p, nu in sets:
            total += nu * (lk.size * math.log(np.mean(p * np.exp(alpha * lk))) - alpha * lk.sum())
        return total

    r = minimize_scalar(nll, bounds=(0.05, 12.0), method="bounded", options={"xatol": 1e-6})
    alpha = float(r.x)
    if alpha < 0.06 or alpha > 11.9:
        return math.nan, (lo_used, hi_used)
    return alpha, (lo_used, hi_used)


def _slope_windows(curves, k_window, z, tau, lo_factor, low_multiple=3.0):
    """The slope fit's d k window of every curve (None: not used): the given window, else
    from low_multiple x k_c(t) = (t / tau)^(-1/z) / d to the cut; half a decade at least."""
    out = []
    for c in curves:
        if k_window is not None:
            lo, hi = k_window[0] * lo_factor, min(k_window[1], c.k_hi)
        elif math.isfinite(z) and math.isfinite(tau):
            lo, hi = low_multiple * lo_factor * (c.time / tau) ** (-1.0 / z), c.k_hi
        else:
            out.append(None)
            continue
        out.append((lo, hi) if hi / lo >= 10**0.5 else None)
    return out


def _kappa(curves: list[Curve], z: float, tau: float, above: float = 3.0) -> float:
    """The exponent of S ~ t^kappa at fixed d k above ``above`` x k_c(t) (below the cut):
    one slope of ln S on ln t, an offset per file and bin, weights 1 / err^2."""
    if not (math.isfinite(z) and math.isfinite(tau)):
        return math.nan
    cells: dict = {}
    for c in curves:
        x = c.dk * (c.time / tau) ** (1.0 / z)
        m = (x >= above) & c.below_cut() & np.isfinite(c.log_power)
        for i in np.flatnonzero(m):
            cells.setdefault((c.file, i), []).append(
                (math.log(c.time), c.log_power[i], c.log_err[i])
            )
    groups = [tuple(np.array(v).T) for v in cells.values() if len(v) >= 2]
    groups = [(x, y, 1.0 / e**2) for x, y, e in groups]
    return _within_slope(groups) if groups else math.nan


def _zeta_hdc(spectra, replicates, z, tau):
    groups = []
    for f, ds in enumerate(spectra):
        d = float(ds.attrs["grain_diameter"])
        length = float(ds.attrs["length"])
        nk = ds.sizes["k"]
        dx = grid_spacing(ds)
        k = ds["k"].values
        dkk = k[1] - k[0]
        rp, alive = ds["replicate_power"].values.astype(np.float64), alive_mask(ds)
        if replicates is not None:
            rp, alive = rp[replicates[f]], alive[replicates[f]]
        mean, n_t = replicate_mean(rp, alive)
        lags = dx * np.arange(1, nk)
        for i, t in enumerate(ds["time"].values):
            if t <= 0 or n_t[i] == 0:
                continue
            # lags up to a quarter of 1 / k_c(t) (= xi / (8 pi)): measured on the exact
            # references, the power law of C(l) holds there (Edwards-Wilkinson 0.50, the
            # zeta = 0.75 surrogate 0.75), while up to xi / 4 it has bent (0.41, 0.58)
            inv_kc = d * (t / tau) ** (1.0 / z)
            m = (lags >= 3 * dx) & (lags <= min(inv_kc / 4, length / 8))
            if m.sum() < 3:
                continue
            c = 2.0 * (mean[i][None, :] * (1.0 - np.cos(np.outer(lags[m], k)))).sum(axis=1) * dkk
            groups.append((np.log(lags[m]), np.log(c), np.ones(m.sum())))
    if not groups:
        return math.nan
    return 0.5 * _within_slope(groups)


def _narrow(spectra, t_lo_factor=1.0, t_hi_factor=1.0):
    """The spectra at the times t_first x t_lo_factor <= t <= t_last x t_hi_factor (t > 0)."""
    if t_lo_factor == 1.0 and t_hi_factor == 1.0:
        return spectra
    t_first = min(float(t[t > 0].min()) for t in (ds["time"].values for ds in spectra))
    t_last = max(float(ds["time"].values.max()) for ds in spectra)
    lo, hi = t_first * t_lo_factor * (1 - 1e-9), t_last * t_hi_factor * (1 + 1e-9)
    out = []
    for ds in spectra:
        t = ds["time"].values
        keep = (t >= lo) & (t <= hi)
        if (t[keep] > 0).sum() < 2:
            raise AnalysisError(f"fewer than 2 times in [{lo:.4g}, {hi:.4g}] s")
        out.append(ds.isel(time=np.flatnonzero(keep)))
    return out


@dataclass
class Estimate:
    zeta: float
    z: float
    quality: float
    zeta_at_bound: bool
    z_at_bound: bool
    tau: float
    beta: float
    beta_window: tuple
    beta_reason: str
    zeta_s: float
    kappa: float
    k_window: tuple
    zeta_hdc: float
    master_level: float
    data: col.CollapseData
    curves: list
    k_range: tuple
    kappa_x: np.ndarray  # kappa in the bands of X of .kappa (NaN: no data)
    kappa_x_centres: np.ndarray  # the bands' geometric-mean X

    def values(self) -> dict:
        return {
            "zeta": self.zeta,
            "z": self.z,
            "gamma": (1.0 + 2.0 * self.zeta) / self.z,
            "beta": self.beta,
            "tau": self.tau,
            "zeta_s": self.zeta_s,
            "kappa": self.kappa,
            "zeta_hdc": self.zeta_hdc,
        }


def estimate(
    spectra,
    replicates=None,
    *,
    k_window=None,
    bins_per_decade=8,
    cut_scale=1.0,
    slope_lo_factor=1.0,
    beta_xi_hi=0.25,
    t_lo_factor=1.0,
    t_hi_factor=1.0,
    start=None,
    k_max=None,
) -> Estimate:
    """The point estimates of a group; ``start``: search for the best collapse from there
    only (else over the whole box); ``k_max``: a high-k cut in d k below the files' own."""
    if k_window is not None and not 0.0 < k_window[0] < k_window[1]:
        raise AnalysisError(
            f"k window ({k_window[0]:g}, {k_window[1]:g}) in d k: must be 0 < low < high"
        )
    spectra = _narrow(spectra, t_lo_factor, t_hi_factor)
    curves = binned_group(spectra, replicates, bins_per_decade, cut_scale=cut_scale, k_max=k_max)
    data = col.collapse_data(curves)
    best = col.best_point(data, None, start)
    tau, level = _tau(data, best.zeta, best.z)
    z_ok = not best.z_at_bound
    z_use = best.z if z_ok else math.nan
    beta, beta_window, beta_reason = _beta(spectra, replicates, z_use, tau, 8.0, beta_xi_hi)
    windows = _slope_windows(curves, k_window, z_use, tau, slope_lo_factor)
    alpha, k_used = _whittle_slope(curves, windows)
    kappa = _kappa(curves, z_use, tau)
    kappa_x, kappa_x_centres = kappa_by_x(curves, z_use, tau)
    zeta_hdc = (
        _zeta_hdc(spectra, replicates, best.z, tau) if z_ok and math.isfinite(tau) else math.nan
    )
    lo = min(float(np.min(c.dk[c.below_cut()])) for c in curves)
    hi = max(c.k_hi for c in curves)
    return Estimate(
        best.zeta,
        best.z,
        best.quality,
        best.zeta_at_bound,
        best.z_at_bound,
        tau,
        beta,
        beta_window,
        beta_reason,
        (alpha - 1.0) / 2.0,
        kappa,
        k_used,
        zeta_hdc,
        level,
        data,
        curves,
        (lo, hi),
        kappa_x,
        kappa_x_centres,
    )
