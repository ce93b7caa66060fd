"""Family-Vicsek exponents of a group of spectra (DESIGN section 7, step 4).

A group is a list of spectra datasets (``grt spectra`` output: replicate spectra, variance,
grain diameter d), for example all grain sizes of the air runs. Lengths are measured in d.

1. Log-binning: every spectrum is averaged in bins of d k (``bins_per_decade``, default 8)
   over the replicates; the relative error of a bin mean of n exponentially distributed
   periodogram ordinates is 1/sqrt(n), used as the error of log S.
2. High-k cut: wavelengths of at least 6 cells and 3 d (PHYSICS_NOTES: grid and grain scales).
3. Crossover k_c(t) per time: a fit of S = A / (1 + (k/k_c)^a) to the binned spectrum.
4. zeta from the high-k slope S ~ k^-(1+2 zeta): one slope fitted, with an intercept per
   spectrum, to all bins with 3 k_c(t) <= k <= the cut (automatic window, overridable).
5. z from the best collapse of Y = S (dk)^(1+2 zeta) / d against X = dk t^(1/z) over all
   times (t > 0) and spectra of the group: the collapse quality is the reduced chi^2 of every
   binned point against every other curve that covers its X, in log-log, with the bins'
   errors (a pairwise Houdayer-Hartmann statistic: ~1 when the curves agree within their
   errors); z minimises it. tau then puts the master curve's crossover at X = 1:
   X = dk (t / tau)^(1/z).
6. beta from sigma(t) ~ t^beta (one slope, an intercept per spectrum) over the times at which
   the correlation length 2 pi d (t/tau)^(1/z) lies between 2 cells and L/4 (before
   saturation); its systematic error includes the spread when the window starts at 8 cells or
   ends at L/8;
   reported with zeta / z for comparison.
7. zeta again, from the height-difference correlation C(l) = <(rho(x+l) - rho(x))^2> =
   2 sum S(k) (1 - cos k l) dk, fitted ~ l^(2 zeta) for 3 cells <= l <= 1 / (4 k_c(t));
   nan where no time has three such lags (1 / k_c below 12 cells).
8. Errors: the standard deviation of all estimates over bootstrap resamples of the
   replicates (``n_boot``, default 100), combined in quadrature with a systematic part: half
   the spread of the estimates when the window starts at 2, 3 or 4 k_c (the estimators'
   bias near the crossover, which the bootstrap cannot see).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import xarray as xr
from numba import njit
from scipy.optimize import least_squares, minimize_scalar

from .spectra import AnalysisError

__all__ = ["ScalingResult", "fit_group", "collapse_quality", "binned_group"]


@dataclass
class Curve:
    """One binned spectrum: a file (grain size) at a time."""

    file: int
    time: float
    d: float
    dk: np.ndarray  # bin centres in d k
    power: np.ndarray  # bin means of S [m]
    rel_err: np.ndarray  # relative errors
    k_hi: float  # the high-k cut in d k


@dataclass
class ScalingResult:
    zeta: float
    z: float
    tau: float
    beta: float
    collapse_quality: float
    zeta_hdc: float
    zeta_err: float = math.nan
    z_err: float = math.nan
    tau_err: float = math.nan
    beta_err: float = math.nan
    zeta_hdc_err: float = math.nan
    k_window: str = ""
    t_window: str = ""
    n_runs: int = 0
    n_boot: int = 0
    extras: dict = field(default_factory=dict)


# -- binning -------------------------------------------------------------------------------

def _check(ds: xr.Dataset, name: str) -> None:
    for var in ("replicate_power", "replicate_variance"):
        if var not in ds:
            raise AnalysisError(f"{name}: no variable {var} (a spectra.nc of grt spectra)")
    for attr in ("grain_diameter", "length"):
        if attr not in ds.attrs:
            raise AnalysisError(f"{name}: no attribute {attr}")
    if not np.all(np.isfinite(ds["replicate_power"].values)):
        raise AnalysisError(f"{name}: replicate_power is not finite everywhere")
    t = ds["time"].values
    if np.any(np.diff(t) <= 0):
        raise AnalysisError(f"{name}: time is not increasing")
    if np.sum(t > 0) < 2:
        raise AnalysisError(f"{name}: {np.sum(t > 0)} time(s) after t = 0; a collapse needs "
                            ">= 2")


def _spacing(ds: xr.Dataset) -> float:
    """The profile's grid spacing [m] (N = 2 (n_k - 1) points for an even length N)."""
    return float(ds.attrs["length"]) / (2 * (ds.sizes["k"] - 1))


def _cut(ds: xr.Dataset) -> float:
    """The high-k cut in d k: wavelengths of at least 6 cells and 3 d."""
    d = float(ds.attrs["grain_diameter"])
    return d * min(2 * np.pi / (6 * _spacing(ds)), 2 * np.pi / (3 * d))


def _time_bins(t: np.ndarray, max_bins: int) -> list[np.ndarray]:
    """Indices of the times t > 0, grouped into at most max_bins log-spaced bins."""
    idx = np.flatnonzero(t > 0)
    if idx.size <= max_bins:
        return [np.array([i]) for i in idx]
    edges = np.geomspace(t[idx[0]], t[idx[-1]] * (1 + 1e-12), max_bins + 1)
    which = np.clip(np.searchsorted(edges, t[idx], side="right") - 1, 0, max_bins - 1)
    return [idx[which == b] for b in range(max_bins) if np.any(which == b)]


def binned_group(spectra: list[xr.Dataset], replicates: list[np.ndarray] | None = None,
                 bins_per_decade: int = 8, max_times: int = 16) -> list[Curve]:
    """Log-binned curves of every file: bins of d k (``bins_per_decade``) and, where a file
    has more than ``max_times`` times after t = 0, log-spaced bins of neighbouring times
    (PHYSICS_NOTES pitfall 3); ``replicates``: the replicate indices to use per file."""
    curves = []
    lo = min(float(ds.attrs["grain_diameter"]) * float(ds["k"].values[1]) for ds in spectra)
    hi = max(float(ds.attrs["grain_diameter"]) * float(ds["k"].values[-1]) for ds in spectra)
    edges = 10 ** (np.arange(math.floor(math.log10(lo) * bins_per_decade),
                             math.ceil(math.log10(hi) * bins_per_decade) + 1)
                   / bins_per_decade)
    for f, ds in enumerate(spectra):
        d = float(ds.attrs["grain_diameter"])
        dk = d * ds["k"].values[1:]
        rp = ds["replicate_power"].values[:, :, 1:].astype(np.float64)
        if replicates is not None:
            rp = rp[replicates[f]]
        n_rep = rp.shape[0]
        mean = rp.mean(axis=0)
        which = np.digitize(dk, edges) - 1
        bins = np.unique(which)
        counts = np.array([int(np.sum(which == b)) for b in bins])
        centres = np.sqrt(edges[bins] * edges[bins + 1])
        # bin means over k (one matrix product for all times)
        member = (which[None, :] == bins[:, None]).astype(np.float64) / counts[:, None]
        binned = mean @ member.T  # (time, bin)
        k_hi = _cut(ds)
        t = ds["time"].values
        for group in _time_bins(t, max_times):
            power = binned[group].mean(axis=0)
            err = 1.0 / np.sqrt(counts * n_rep * group.size)
            curves.append(Curve(f, float(np.exp(np.mean(np.log(t[group])))), d, centres,
                                power, err, k_hi))
    return curves


# -- per-time crossover --------------------------------------------------------------------

def _crossover(c: Curve) -> tuple[float, float]:
    """(k_c d, a) from S = A / (1 + (dk / k_c)^a) on the bins below the cut."""
    m = (c.dk <= c.k_hi) & (c.power > 0)
    x, y, w = np.log(c.dk[m]), np.log(c.power[m]), 1.0 / c.rel_err[m]
    if x.size < 4:
        return math.nan, math.nan

    def resid(p):
        log_a, log_kc, a = p
        return w * (y - (log_a - np.log1p(np.exp(a * (x - log_kc)))))

    p0 = [y[0], x[x.size // 3], 2.0]
    try:
        r = least_squares(resid, p0, bounds=([-np.inf, x[0] - 5, 0.2], [np.inf, x[-1] + 5,
                                                                          8.0]))
    except ValueError:
        return math.nan, math.nan
    return float(math.exp(r.x[1])), float(r.x[2])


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


# -- collapse ------------------------------------------------------------------------------

@njit(cache=True)
def _pairwise_chi2(lx, ly, ls, n):
    """Mean of (y_i - y_j(x_i))^2 / (s_i^2 + s_j(x_i)^2) over points i and other curves j
    covering x_i (curves: rows, n points each, x increasing)."""
    total = 0.0
    count = 0
    nc = lx.shape[0]
    for a in range(nc):
        for p in range(n[a]):
            x = lx[a, p]
            for b in range(nc):
                if b == a or n[b] < 2:
                    continue
                if x < lx[b, 0] or x > lx[b, n[b] - 1]:
                    continue
                q = 0
                while q < n[b] - 2 and lx[b, q + 1] < x:
                    q += 1
                t = (x - lx[b, q]) / (lx[b, q + 1] - lx[b, q])
                yb = ly[b, q] + t * (ly[b, q + 1] - ly[b, q])
                sb = ls[b, q] + t * (ls[b, q + 1] - ls[b, q])
                r = ly[a, p] - yb
                total += r * r / (ls[a, p] ** 2 + sb * sb)
                count += 1
    return total / count if count else np.inf


def _collapse_arrays(curves, zeta, z):
    a = 1.0 + 2.0 * zeta
    nb = max(c.dk.size for c in curves)
    lx = np.zeros((len(curves), nb))
    ly = np.zeros((len(curves), nb))
    ls = np.zeros((len(curves), nb))
    n = np.zeros(len(curves), dtype=np.int64)
    for i, c in enumerate(curves):
        m = (c.dk <= c.k_hi) & (c.power > 0)
        k = m.sum()
        lx[i, :k] = np.log(c.dk[m]) + math.log(c.time) / z
        ly[i, :k] = np.log(c.power[m] / c.d) + a * np.log(c.dk[m])
        ls[i, :k] = c.rel_err[m]
        n[i] = k
    return lx, ly, ls, n


def collapse_quality(curves: list[Curve], zeta: float, z: float) -> float:
    """The pairwise reduced chi^2 of the collapse for the given exponents (1 = perfect)."""
    return float(_pairwise_chi2(*_collapse_arrays(curves, zeta, z)))


def _best_z(curves, zeta, bounds=(0.3, 5.0)):
    grid = np.exp(np.linspace(math.log(bounds[0]), math.log(bounds[1]), 48))
    q = [collapse_quality(curves, zeta, z) for z in grid]
    i = int(np.argmin(q))
    lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
    r = minimize_scalar(lambda lz: collapse_quality(curves, zeta, math.exp(lz)),
                        bounds=(math.log(lo), math.log(hi)), method="bounded",
                        options={"xatol": 1e-4})
    return float(math.exp(r.x)), float(r.fun)


def _tau(curves, zeta, z):
    """tau such that the master curve's crossover lies at X = 1."""
    lx, ly, ls, n = _collapse_arrays(curves, zeta, z)
    x = np.concatenate([lx[i, :n[i]] for i in range(len(curves))])
    y = np.concatenate([ly[i, :n[i]] for i in range(len(curves))])
    a = 1.0 + 2.0 * zeta

    # Y = C X^a / (1 + X^a / X*^a) in logs: y = log C + a x - log(1 + exp(a (x - x*)))
    def resid(p):
        log_c, xs = p
        return y - (log_c + a * x - np.log1p(np.exp(a * (x - xs))))

    r = least_squares(resid, [np.median(y) - a * np.median(x), np.median(x)])
    log_c, x_star = r.x  # x_star: log of X* for tau = 1
    return float(math.exp(z * x_star)), float(math.exp(log_c + a * x_star))


# -- beta and the height-difference correlation --------------------------------------------

def _beta(spectra, replicates, z, tau, xi_lo_cells=8.0, xi_hi_fraction=0.25):
    groups = []
    used_t = []
    for f, ds in enumerate(spectra):
        d = float(ds.attrs["grain_diameter"])
        length = float(ds.attrs["length"])
        dx = _spacing(ds)
        t = ds["time"].values
        var = ds["replicate_variance"].values
        if replicates is not None:
            var = var[replicates[f]]
        sigma = np.sqrt(var.mean(axis=0))
        # the correlation length 2 pi / k_c(t), k_c d = (t / tau)^(-1/z)
        xi = 2 * np.pi * d * (np.clip(t, 1e-300, None) / tau) ** (1.0 / z)
        m = (t > 0) & (xi >= xi_lo_cells * dx) & (xi <= xi_hi_fraction * length) & (sigma > 0)
        if m.sum() < 2:
            m = (t > 0) & (sigma > 0)
        groups.append((np.log(t[m]), np.log(sigma[m]), np.ones(m.sum())))
        used_t.extend(t[m].tolist())
    return _within_slope(groups), (min(used_t), max(used_t)) if used_t else (math.nan,
                                                                            math.nan)


def _zeta_hdc(spectra, replicates, z, tau):
    groups = []
    for f, ds in enumerate(spectra):
        d = float(ds.attrs["grain_diameter"])
        length = float(ds.attrs["length"])
        nk = ds.sizes["k"]
        dx = _spacing(ds)
        k = ds["k"].values
        dkk = k[1] - k[0]
        rp = ds["replicate_power"].values.astype(np.float64)
        if replicates is not None:
            rp = rp[replicates[f]]
        mean = rp.mean(axis=0)
        lags = dx * np.arange(1, nk)
        for i, t in enumerate(ds["time"].values):
            if t <= 0:
                continue
            # lags up to a quarter of 1 / k_c(t) (= xi / (8 pi)): measured on the exact
            # references, the power law of C(l) holds there (Edwards-Wilkinson 0.50, the
            # zeta = 0.75 surrogate 0.75), while up to xi / 4 it has bent (0.41, 0.58)
            inv_kc = d * (t / tau) ** (1.0 / z)
            m = (lags >= 3 * dx) & (lags <= min(inv_kc / 4, length / 8))
            if m.sum() < 3:
                continue
            c = 2.0 * (mean[i][None, :] * (1.0 - np.cos(np.outer(lags[m], k)))).sum(axis=1) \
                * dkk
            groups.append((np.log(lags[m]), np.log(c), np.ones(m.sum())))
    slope = _within_slope(groups)
    return 0.5 * slope


# -- the whole fit -------------------------------------------------------------------------

def _windows(curves, k_window, low_factor):
    """The zeta fit window (lo, hi) in d k of every curve (None: not used)."""
    out = []
    for c in curves:
        if k_window is not None:
            lo, hi = k_window
        else:
            kc, _ = _crossover(c)
            if not math.isfinite(kc):
                out.append(None)
                continue
            lo, hi = low_factor * kc, c.k_hi
        m = (c.dk >= lo) & (c.dk <= hi) & (c.power > 0)
        out.append((lo, hi) if m.sum() >= 3 and hi / lo >= 10**0.5 else None)
    return out


def _estimate(spectra, replicates=None, k_window=None, bins_per_decade=8, low_factor=3.0,
              windows=None):
    curves = binned_group(spectra, replicates, bins_per_decade)
    if windows is None:
        windows = _windows(curves, k_window, low_factor)
    groups = []
    lo_used, hi_used = math.inf, 0.0
    for c, win in zip(curves, windows, strict=True):
        if win is None:
            continue
        lo, hi = win
        m = (c.dk >= lo) & (c.dk <= hi) & (c.power > 0)
        lo_used, hi_used = min(lo_used, lo), max(hi_used, hi)
        groups.append((np.log(c.dk[m]), np.log(c.power[m]), 1.0 / c.rel_err[m] ** 2))
    if not groups:
        if k_window is not None:
            raise AnalysisError(f"the zeta window d k in [{k_window[0]:g}, {k_window[1]:g}] "
                                f"spans {math.log10(k_window[1] / k_window[0]):.2f} decades "
                                f"or holds fewer than 3 bins: it needs half a decade")
        raise AnalysisError("no spectrum of the group has a high-k range of half a decade "
                            "between 3 k_c and the grid/grain cut: times too early, or give "
                            "--k-window")
    zeta = (-_within_slope(groups) - 1.0) / 2.0
    z, quality = _best_z(curves, zeta)
    tau, level = _tau(curves, zeta, z)
    beta, t_win = _beta(spectra, replicates, z, tau)
    beta_variants = [_beta(spectra, replicates, z, tau, lo, hi)[0]
                     for lo, hi in ((2.0, 0.25), (8.0, 0.125))]
    zeta_h = _zeta_hdc(spectra, replicates, z, tau)
    return {"zeta": zeta, "z": z, "tau": tau, "beta": beta, "collapse_quality": quality,
            "zeta_hdc": zeta_h, "k_window": (lo_used, hi_used), "t_window": t_win,
            "master_level": level, "beta_variants": beta_variants, "windows": windows}


def restrict_times(spectra: list[xr.Dataset], t_window, names=None) -> list[xr.Dataset]:
    """The spectra at the times t_lo <= t <= t_hi [s] only (t_window None: all), e.g. the
    paper's t <= 0.23 s, or the span before a run's pack stops having a lower front."""
    if t_window is None:
        return list(spectra)
    lo, hi = (float(v) for v in t_window)
    if not lo < hi:
        raise AnalysisError(f"time window [{lo:g}, {hi:g}] s: the start must be below the end")
    names = names or [f"spectra #{i + 1}" for i in range(len(spectra))]
    out = []
    for ds, name in zip(spectra, names, strict=True):
        t = ds["time"].values
        # a run records at the DEM step nearest each nominal time, so a record of 0.1 s may
        # be 0.10000005 s: the window's ends are taken to 1 % of the record spacing
        spacing = float(np.min(np.diff(t))) if t.size > 1 else 0.0
        tol = max(0.01 * spacing, 1e-12)
        keep = (t >= lo - tol) & (t <= hi + tol)
        if keep.sum() < 2:
            raise AnalysisError(f"{name}: fewer than 2 times in the window [{lo:g}, {hi:g}] s "
                                f"(the file has {t[0]:g} .. {t[-1]:g} s)")
        out.append(ds.isel(time=np.flatnonzero(keep)))
    return out


def fit_group(spectra: list[xr.Dataset], *, names=None, n_boot: int = 100, seed: int = 0,
              k_window: tuple[float, float] | None = None,
              bins_per_decade: int = 8) -> ScalingResult:
    """zeta, z, tau, beta (and zeta from C(l)) of a group, with bootstrap errors."""
    names = names or [f"spectra #{i + 1}" for i in range(len(spectra))]
    if not spectra:
        raise AnalysisError("no spectra given")
    for ds, name in zip(spectra, names, strict=True):
        _check(ds, name)
    est = _estimate(spectra, None, k_window, bins_per_decade)
    # the times the collapse used (t > 0), and the sub-window of beta's fit
    t_first = min(float(t[t > 0].min()) for t in (ds["time"].values for ds in spectra))
    t_last = max(float(ds["time"].values.max()) for ds in spectra)
    variants = [est] if k_window is not None else [
        est] + [_estimate(spectra, None, None, bins_per_decade, f) for f in (2.0, 4.0)]
    rng = np.random.default_rng(seed)
    boots = []
    n_rep = [ds.sizes["replicate"] for ds in spectra]
    if n_boot and max(n_rep) > 1:
        for _ in range(n_boot):
            reps = [rng.integers(0, n, n) for n in n_rep]
            try:
                # the windows chosen on all the data (the bootstrap varies the data only)
                boots.append(_estimate(spectra, reps, k_window, bins_per_decade,
                                       windows=est["windows"]))
            except AnalysisError:
                continue
    res = ScalingResult(zeta=est["zeta"], z=est["z"], tau=est["tau"], beta=est["beta"],
                        collapse_quality=est["collapse_quality"], zeta_hdc=est["zeta_hdc"],
                        k_window=f"dk in [{est['k_window'][0]:.3g}, {est['k_window'][1]:.3g}]",
                        t_window=(f"t in [{t_first:.4g}, {t_last:.4g}] s (beta: "
                                  f"[{est['t_window'][0]:.4g}, {est['t_window'][1]:.4g}] s)"),
                        n_runs=int(sum(n_rep)), n_boot=len(boots),
                        extras={"master_level": est["master_level"]})
    for key in ("zeta", "z", "tau", "beta", "zeta_hdc"):
        stat = float(np.std([b[key] for b in boots], ddof=1)) if len(boots) > 1 else 0.0
        v = [e[key] for e in variants]
        if key == "beta":
            v = v + [b for b in est["beta_variants"] if math.isfinite(b)]
        sys_ = 0.5 * (max(v) - min(v))
        res.extras[f"{key}_stat_err"] = stat
        res.extras[f"{key}_sys_err"] = sys_
        setattr(res, f"{key}_err", math.hypot(stat, sys_) if boots or sys_ else math.nan)
    return res
