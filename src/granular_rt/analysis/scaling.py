"""Family-Vicsek exponents of a group of spectra, each with a statistical and a systematic
error, or undetermined with the reason (docs/analysis.md has the method and its tests).

A group is a list of spectra datasets (``grt spectra`` output), for example all grain sizes of
the air runs; lengths are in units of the grain diameter d, curves are those of
:mod:`.binning`.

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

Errors:

- statistical: the standard deviation over ``n_boot`` bootstrap resamples of the replicates of
  every file (the windows held at those chosen on all the data). A resample draws n - 1 of a
  file's n replicates (with replacement): for a mean that has the variance of the n-replicate
  mean, where drawing n underestimates it by a factor (n - 1) / n, a third for three seeds;
- systematic: paired re-analyses of the same runs, one "choice" at a time: the k range (the cut
  at 8 cells and 4 d instead of 6 and 3; the slope window's start x/ 2^(1/2)), the time window
  (its start x 1.5, its end / 1.5, beta's window ending at L/8), and any alternative spectra of
  the same runs the caller gives (``alternatives``: the band under the front, the analysis
  cell). Per choice the largest shift from the nominal value; the choices in quadrature.

The consistent region of (zeta, z) at ``LEVEL`` (95 %) is calibrated by the bootstrap: with
Delta(theta) = Q(theta) - Q_min the quality's excess over its minimum, the region is
{Delta <= c}, c the 95th percentile of Delta_b(theta_hat) over the resamples b (the excess at
the full data's best point, each resample's landscape against its own minimum). A reference
point theta_0 has the p-value P_b[Delta_b(theta_hat) >= Delta(theta_0)]; a resample rejects
it when Delta_b(theta_0) > c.

An exponent is undetermined (nan, with its reason) when the best collapse lies on the search
box's bound, when the consistent region reaches that bound (the data do not constrain it),
or when an estimator has too little data; never a number at a bound.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import xarray as xr
from scipy.optimize import least_squares, minimize_scalar
from scipy.stats import chi2 as chi2_dist

from . import collapse as col
from . import defaults
from .binning import Curve, binned_group, check_spectra, grid_spacing
from .local_exponent import Plateau, plateau
from .spectra import AnalysisError

__all__ = [
    "Exponent",
    "ExponentTest",
    "ScalingResult",
    "fit_group",
    "restrict_times",
    "error_text",
    "LEVEL",
    "EXPONENTS",
]

DEFAULT_N_BOOT = defaults.N_BOOT
LEVEL = 0.95  # confidence level of the consistent region and the tests
BETA_SPAN = 1.5  # beta's times must span at least this factor
EXPONENTS = ("zeta", "z", "gamma", "beta", "tau", "zeta_s", "kappa", "zeta_hdc")
#: the systematic variants made from the same spectra: (choice, label, settings)
INTERNAL_VARIANTS = (
    ("k range", "cut at 8 cells and 4 d", {"cut_scale": 4.0 / 3.0}),
    ("k range", "slope window starts 2^(1/2) higher", {"slope_lo_factor": 2**0.5}),
    ("k range", "slope window starts 2^(1/2) lower", {"slope_lo_factor": 2**-0.5}),
    ("t window", "starts 1.5x later", {"t_lo_factor": 1.5}),
    ("t window", "ends 1.5x earlier", {"t_hi_factor": 1.0 / 1.5}),
    ("t window", "beta before xi = L/8", {"beta_xi_hi": 0.125}),
)


@dataclass
class Exponent:
    """A measured exponent: value, statistical and systematic error, or nan and why."""

    value: float = math.nan
    stat: float = math.nan
    sys: float = math.nan
    status: str = "ok"  # "ok", or the reason the value is nan
    sys_parts: dict = field(default_factory=dict)  # choice -> largest shift
    interval: tuple = (math.nan, math.nan)  # zeta, z: the consistent region's projection

    @property
    def determined(self) -> bool:
        return self.status == "ok" and math.isfinite(self.value)

    @property
    def error(self) -> float:
        """The total error: statistical and systematic in quadrature (nan if neither)."""
        parts = [e for e in (self.stat, self.sys) if math.isfinite(e)]
        return math.hypot(*parts) if parts else math.nan

    def text(self) -> str:
        if not self.determined:
            return f"undetermined ({self.status})"
        return f"{self.value:.4g} +- {error_text(self.stat)} (stat) +- {error_text(self.sys)} (sys)"


def error_text(e: float) -> str:
    """An error to two significant digits; n/a where unknown (nan) or not measured (0: all
    resamples or variants gave the same value)."""
    return f"{e:.2g}" if math.isfinite(e) and e > 0 else "n/a"


@dataclass
class ExponentTest:
    """Are the exponents (zeta, z[, beta]) consistent with the group's data?"""

    name: str
    zeta: float
    z: float
    beta: float
    quality: float  # the collapse quality at (zeta, z)
    quality_best: float  # ... at the best point
    p_collapse: float  # bootstrap p-value of the collapse at (zeta, z) (statistical)
    rejected: float  # fraction of the resamples that reject it at LEVEL
    chi2: float  # with the total errors (statistical and systematic) of the determined ...
    dof: int  # ... exponents among zeta, z, beta
    p_total: float
    verdict: str  # "consistent", "inconsistent" or "undetermined", with the level


@dataclass
class ScalingResult:
    zeta: Exponent
    z: Exponent
    gamma: Exponent  # (1 + 2 zeta) / z: S ~ t^gamma at fixed X, the collapse's best-set
    beta: Exponent
    tau: Exponent
    zeta_s: Exponent
    kappa: Exponent  # S ~ t^kappa above 3 k_c: 0 under Family-Vicsek scaling
    zeta_hdc: Exponent
    plateau: Plateau
    collapse_quality: float
    coverage: float  # the curves' overlap at the best point (collapse.coverage)
    k_window: tuple  # the slope fit's d k range
    k_range: tuple  # the collapse's d k range
    t_window: tuple  # [s]: the times used
    beta_window: tuple  # [s]: beta's times
    n_runs: int
    n_boot: int
    landscape: col.Landscape | None = None
    zoom: col.Landscape | None = None  # a finer landscape around the best point
    threshold: float = math.nan  # the region's Delta threshold (nan without a bootstrap)
    tests: dict = field(default_factory=dict)  # name -> ExponentTest
    variants: list = field(default_factory=list)  # (choice, label, {exponent: value})
    notes: list = field(default_factory=list)
    master_level: float = math.nan  # the master curve's plateau level (for the figure)

    def exponent(self, name: str) -> Exponent:
        return getattr(self, name)

    @property
    def status(self) -> str:
        """ "ok" when zeta, z and beta are all determined, else "partial" or "failed"."""
        n = sum(self.exponent(k).determined for k in ("zeta", "z", "beta"))
        return "ok" if n == 3 else ("partial" if n else "failed")

    def reasons(self) -> str:
        """Why exponents are undetermined, and the notes ("; "-separated)."""
        out = [
            f"{k}: {self.exponent(k).status}" for k in EXPONENTS if not self.exponent(k).determined
        ]
        if not self.plateau.found:
            out.append(f"plateau: {self.plateau.reason}")
        return "; ".join(out + self.notes)


# -- the estimators ------------------------------------------------------------------------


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


def _beta(spectra, replicates, z, tau, xi_lo_cells=8.0, xi_hi_fraction=0.25):
    """(beta, (t_first, t_last) used, reason or "")."""
    use_xi = math.isfinite(z) and math.isfinite(tau)
    groups, used = [], []
    for f, ds in enumerate(spectra):
        d = float(ds.attrs["grain_diameter"])
        length = float(ds.attrs["length"])
        t = ds["time"].values
        var = ds["replicate_variance"].values
        if replicates is not None:
            var = var[replicates[f]]
        sigma = np.sqrt(var.mean(axis=0))
        m = (t > 0) & (sigma > 0)
        if use_xi:
            xi = 2 * np.pi * d * (np.clip(t, 1e-300, None) / tau) ** (1.0 / z)
            m &= (xi >= xi_lo_cells * grid_spacing(ds)) & (xi <= xi_hi_fraction * length)
        if m.sum() >= 2:
            groups.append((np.log(t[m]), np.log(sigma[m]), np.ones(int(m.sum()))))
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
class _Estimate:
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


def _estimate(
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
) -> _Estimate:
    """The point estimates of a group; ``start``: search for the best collapse from there
    only (else over the whole box)."""
    spectra = _narrow(spectra, t_lo_factor, t_hi_factor)
    curves = binned_group(spectra, replicates, bins_per_decade, cut_scale=cut_scale)
    data = col.collapse_data(curves)
    best = col.best_point(data, None, start)
    tau, level = _tau(data, best.zeta, best.z)
    z_ok = not best.z_at_bound
    z_use = best.z if z_ok else math.nan
    beta, beta_window, beta_reason = _beta(spectra, replicates, z_use, tau, 8.0, beta_xi_hi)
    windows = _slope_windows(curves, k_window, z_use, tau, slope_lo_factor)
    alpha, k_used = _whittle_slope(curves, windows)
    kappa = _kappa(curves, z_use, tau)
    zeta_hdc = (
        _zeta_hdc(spectra, replicates, best.z, tau) if z_ok and math.isfinite(tau) else math.nan
    )
    lo = min(float(np.min(c.dk[c.below_cut()])) for c in curves)
    hi = max(c.k_hi for c in curves)
    return _Estimate(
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
    )


# -- the whole fit -------------------------------------------------------------------------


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
            raise AnalysisError(
                f"{name}: fewer than 2 times in the window [{lo:g}, {hi:g}] s "
                f"(the file has {t[0]:g} .. {t[-1]:g} s)"
            )
        out.append(ds.isel(time=np.flatnonzero(keep)))
    return out


def _region(grid: col.Landscape, q_best: float, threshold: float):
    """The mask of the consistent region and whether it reaches the box's zeta / z edges."""
    mask = np.isfinite(grid.q) & (grid.q - q_best <= threshold)
    return mask, bool(mask[0].any() or mask[-1].any()), bool(mask[:, 0].any() or mask[:, -1].any())


def _zoom(est: _Estimate, res: ScalingResult) -> col.Landscape:
    """A fine landscape around the best point: +-5 bootstrap errors (at least 0.05 in zeta
    and 5 % in z), inside the search box."""
    wz = max(5 * res.zeta.stat, 0.05) if math.isfinite(res.zeta.stat) else 0.05
    wl = max(5 * res.z.stat / est.z, 0.05) if math.isfinite(res.z.stat) else 0.05
    zetas = np.linspace(
        max(est.zeta - wz, col.ZETA_RANGE[0]), min(est.zeta + wz, col.ZETA_RANGE[1]), 41
    )
    zs = np.geomspace(
        max(est.z * math.exp(-wl), col.Z_RANGE[0]), min(est.z * math.exp(wl), col.Z_RANGE[1]), 41
    )
    return col.landscape(est.data, zetas, zs)


def _intervals(res: ScalingResult, est: _Estimate, grid: col.Landscape, level: float):
    """The consistent region's projections on zeta, z and gamma; zeta or z whose region
    reaches the search box's bound is not constrained (nan)."""
    mask, zeta_edge, z_edge = _region(grid, est.quality, res.threshold)
    zoom = res.zoom = _zoom(est, res)
    zmask, zoom_zeta_edge, zoom_z_edge = _region(zoom, est.quality, res.threshold)
    for m, land, edge in ((zmask, zoom, zoom_zeta_edge or zoom_z_edge), (mask, grid, False)):
        if m.any() and not edge:
            g = (1 + 2 * land.zeta[:, None]) / land.z[None, :]
            res.gamma.interval = (float(g[m].min()), float(g[m].max()))
            break
    for key, edge, zoom_edge, axis, zaxis in (
        ("zeta", zeta_edge, zoom_zeta_edge, grid.zeta, zoom.zeta),
        ("z", z_edge, zoom_z_edge, grid.z, zoom.z),
    ):
        e = res.exponent(key)
        sel = mask.any(axis=1) if key == "zeta" else mask.any(axis=0)
        zsel = zmask.any(axis=1) if key == "zeta" else zmask.any(axis=0)
        if zsel.any() and not zoom_edge:
            e.interval = (float(zaxis[zsel].min()), float(zaxis[zsel].max()))
        elif sel.any():
            e.interval = (float(axis[sel].min()), float(axis[sel].max()))
        if edge and e.determined:
            e.status = (
                f"not constrained: the {level:.0%} region reaches the search bound "
                f"({key} in [{e.interval[0]:.3g}, {e.interval[1]:.3g}])"
            )
            e.value = math.nan


def _p_value(null: np.ndarray, observed: float) -> float:
    """The bootstrap p-value (1 + #{null >= observed}) / (B + 1)."""
    return float((1 + np.sum(null >= observed)) / (null.size + 1))


def _threshold(null: np.ndarray, level: float) -> float:
    """The largest Delta whose p-value is at least 1 - level: the region {Delta <= c} is
    then exactly the set of points the test does not reject."""
    if null.size == 0:
        return math.nan
    need = math.ceil((1 - level) * (null.size + 1) - 1 - 1e-12)  # #{null >= Delta} needed
    if need <= 0:
        return math.inf
    return float(np.sort(null)[::-1][min(need, null.size) - 1])


def fit_group(
    spectra: list[xr.Dataset],
    *,
    names=None,
    n_boot: int = DEFAULT_N_BOOT,
    seed: int = 0,
    k_window: tuple[float, float] | None = None,
    bins_per_decade: int = 8,
    alternatives: dict | None = None,
    references: dict | None = None,
    level: float = LEVEL,
    progress=None,
) -> ScalingResult:
    """The exponents of a group (module docstring), with their errors.

    ``alternatives``: {choice: [group, ...]}, the same runs analysed otherwise (each group a
    list of spectra in the order of ``spectra``), e.g. {"band": [band_5d, band_20d]};
    ``references``: {name: (zeta, z, beta or nan)} to test against the data; ``progress``:
    called with (done, total) as the bootstrap and the variants go."""
    names = names or [f"spectra #{i + 1}" for i in range(len(spectra))]
    if not spectra:
        raise AnalysisError("no spectra given")
    for ds, name in zip(spectra, names, strict=True):
        check_spectra(ds, name)
    est = _estimate(spectra, k_window=k_window, bins_per_decade=bins_per_decade)
    grid = col.landscape(est.data)  # (the same grid as the search's: the figure's landscape)
    t_first = min(float(t[t > 0].min()) for t in (ds["time"].values for ds in spectra))
    t_last = max(float(ds["time"].values.max()) for ds in spectra)
    n_rep = [ds.sizes["replicate"] for ds in spectra]
    plat = plateau(est.curves, est.z if not est.z_at_bound else math.nan, est.tau)
    res = ScalingResult(
        zeta=Exponent(est.zeta),
        z=Exponent(est.z),
        gamma=Exponent((1.0 + 2.0 * est.zeta) / est.z),
        beta=Exponent(est.beta),
        tau=Exponent(est.tau),
        zeta_s=Exponent(est.zeta_s),
        kappa=Exponent(est.kappa),
        zeta_hdc=Exponent(est.zeta_hdc),
        plateau=plat,
        collapse_quality=est.quality,
        coverage=col.coverage(est.data, est.zeta, est.z),
        k_window=est.k_window,
        k_range=est.k_range,
        t_window=(t_first, t_last),
        beta_window=est.beta_window,
        n_runs=int(sum(n_rep)),
        n_boot=0,
        landscape=grid,
        master_level=est.master_level,
    )
    _point_status(res, est, k_window)

    # statistical: bootstrap over the replicates of every file
    theta = (est.zeta, est.z)
    references = dict(references or {})
    boots, delta_best, delta_ref = [], [], {k: [] for k in references}
    rng = np.random.default_rng(seed)
    n_variants = len(INTERNAL_VARIANTS) + sum(len(g) for g in (alternatives or {}).values())
    total = (n_boot if max(n_rep) > 1 else 0) + n_variants
    done = 0
    if n_boot and max(n_rep) > 1:
        for _ in range(n_boot):
            done += 1
            if progress is not None:
                progress(done, total)
            reps = [rng.integers(0, n, max(n - 1, 1)) for n in n_rep]
            try:
                b = _estimate(
                    spectra, reps, k_window=k_window, bins_per_decade=bins_per_decade, start=theta
                )
            except AnalysisError:
                continue
            boots.append(b.values())
            delta_best.append(col.quality(b.data, *theta) - b.quality)
            for name, ref in references.items():
                delta_ref[name].append(col.quality(b.data, ref[0], ref[1]) - b.quality)
        res.n_boot = len(boots)
    elif max(n_rep) > 1:
        res.notes.append(
            "no resamples (n_boot 0): statistical errors, the 95 % region and the collapse test n/a"
        )
    elif n_boot:
        res.notes.append("one replicate: no bootstrap, statistical errors n/a")
    if len(boots) > 1:
        for key in EXPONENTS:
            v = np.array([b[key] for b in boots])
            v = v[np.isfinite(v)]
            res.exponent(key).stat = float(np.std(v, ddof=1)) if v.size > 1 else math.nan
        delta_best = np.array(delta_best)
        delta_best = delta_best[np.isfinite(delta_best)]
        res.threshold = _threshold(delta_best, level)
        if math.isfinite(res.threshold):
            _intervals(res, est, grid, level)
        else:
            res.notes.append(
                f"{res.n_boot} resamples cannot bound a {level:.0%} region "
                f"(at least {math.ceil(1 / (1 - level)) - 1} needed)"
            )

    # systematic: the same runs analysed otherwise, one choice at a time
    variants = [(choice, label, spectra, kw) for choice, label, kw in INTERNAL_VARIANTS]
    for choice, groups in (alternatives or {}).items():
        for i, group in enumerate(groups):
            if len(group) != len(spectra):
                raise AnalysisError(
                    f"alternative {choice} #{i + 1}: {len(group)} files for "
                    f"a group of {len(spectra)}"
                )
            variants.append((choice, _label(group, i), group, {}))
    shifts: dict = {}
    for choice, label, group, kw in variants:
        done += 1
        if progress is not None:
            progress(done, total)
        # a variant of the slope's window alone leaves the collapse's data as they are: its
        # collapse is the nominal one (a new search could only add the search's own noise)
        same_data = group is spectra and set(kw) <= {"slope_lo_factor"}
        try:
            v = _estimate(
                group,
                k_window=k_window,
                bins_per_decade=bins_per_decade,
                start=theta if same_data else None,
                **kw,
            ).values()
        except AnalysisError as exc:
            res.notes.append(f"variant {choice} ({label}) not fitted: {exc}")
            continue
        res.variants.append((choice, label, v))
        for key in EXPONENTS:
            nominal = res.exponent(key)
            if math.isfinite(v[key]) and math.isfinite(nominal.value):
                s = shifts.setdefault(key, {})
                s[choice] = max(s.get(choice, 0.0), float(abs(v[key] - nominal.value)))
    for key in EXPONENTS:
        e = res.exponent(key)
        e.sys_parts = shifts.get(key, {})
        if e.determined:
            e.sys = math.sqrt(sum(s * s for s in e.sys_parts.values()))

    # the tests of given exponents
    for name, ref in references.items():
        res.tests[name] = _test(
            res,
            name,
            ref,
            est,
            np.array(delta_best, float),
            np.array(delta_ref[name], float),
            boots,
            level,
        )
    return res


def _label(group, i) -> str:
    a = group[0].attrs
    parts = []
    if "band_height_d" in a:
        parts.append(f"band {float(a['band_height_d']):g} d")
    if "cell_d" in a:
        parts.append(f"cell {float(a['cell_d']):g} d")
    return ", ".join(parts) or f"#{i + 1}"


def _point_status(res: ScalingResult, est: _Estimate, k_window) -> None:
    """Mark the point estimates that are undetermined, and why."""
    if est.zeta_at_bound:
        res.zeta.status = (
            f"the best collapse lies on the search bound zeta = "
            f"{est.zeta:.3g} (box {col.ZETA_RANGE})"
        )
    if est.z_at_bound:
        res.z.status = (
            f"the best collapse lies on the search bound z = {est.z:.3g} (box "
            f"{col.Z_RANGE}, or where the curves stop overlapping)"
        )
    if est.zeta_at_bound or est.z_at_bound:
        res.gamma.status = "the best collapse lies on a search bound"
    for key in ("zeta", "z", "gamma"):
        if not res.exponent(key).determined:
            res.exponent(key).value = math.nan
    if not math.isfinite(est.tau):
        res.tau.status = (
            "the master curve has no crossover inside the data" if res.z.determined else "needs z"
        )
    if not math.isfinite(est.beta):
        res.beta.status = est.beta_reason or "no fit"
    elif not res.z.determined or not res.tau.determined:
        res.notes.append("beta from all times (z or tau undetermined: no saturation window)")
    if not math.isfinite(est.zeta_s):
        if math.isfinite(est.k_window[0]):
            res.zeta_s.status = "the slope fit ends at its bound"
        elif k_window is not None:
            res.zeta_s.status = "no curve has half a decade of the k window below the cut"
        else:
            res.zeta_s.status = (
                "no curve has half a decade between 3 k_c and the cut "
                "(or z, tau undetermined; give a k window)"
            )
    if not math.isfinite(est.kappa):
        res.kappa.status = (
            "needs z and tau"
            if not (res.z.determined and res.tau.determined)
            else "no bin above 3 k_c at two times"
        )
    if not math.isfinite(est.zeta_hdc):
        res.zeta_hdc.status = (
            "needs z and tau"
            if not (res.z.determined and res.tau.determined)
            else "no time has 3 lags below 1 / (4 k_c)"
        )


def _test(res, name, ref, est, delta_best, delta_ref, boots, level) -> ExponentTest:
    zeta0, z0 = float(ref[0]), float(ref[1])
    beta0 = float(ref[2]) if len(ref) > 2 and ref[2] is not None else math.nan
    q0 = col.quality(est.data, zeta0, z0)
    p_col = rej = math.nan
    if delta_best.size:
        p_col = _p_value(delta_best, q0 - est.quality)
    if delta_ref.size and math.isfinite(res.threshold):
        rej = float(np.mean(delta_ref > res.threshold))
    keys = [
        k
        for k, v in (("zeta", zeta0), ("z", z0), ("beta", beta0))
        if math.isfinite(v) and res.exponent(k).determined
    ]
    targets = {"zeta": zeta0, "z": z0, "beta": beta0}
    chi2 = p_tot = math.nan
    if keys:
        dev = np.array([res.exponent(k).value - targets[k] for k in keys])
        cov = np.zeros((len(keys), len(keys)))
        samples = np.array([[b[k] for k in keys] for b in boots]) if len(boots) > 2 else None
        if samples is not None and np.isfinite(samples).all():
            cov += np.atleast_2d(np.cov(samples, rowvar=False))
        else:
            cov += np.diag(
                [
                    res.exponent(k).stat ** 2 if math.isfinite(res.exponent(k).stat) else 0.0
                    for k in keys
                ]
            )
        cov += np.diag(
            [res.exponent(k).sys ** 2 if math.isfinite(res.exponent(k).sys) else 0.0 for k in keys]
        )
        if np.all(np.diag(cov) > 0):
            chi2 = float(dev @ np.linalg.solve(cov, dev))
            p_tot = float(chi2_dist.sf(chi2, len(keys)))
    if not keys:
        verdict = "undetermined (zeta, z and beta all undetermined)"
    elif not math.isfinite(p_tot):
        verdict = "undetermined (no errors)"
    else:
        word = "consistent" if p_tot >= 1 - level else "inconsistent"
        only = (
            ""
            if any(math.isfinite(res.exponent(k).stat) for k in keys)
            else "; systematic errors only"
        )
        verdict = f"{word} (p = {p_tot:.2g}; {', '.join(keys)}{only})"
    return ExponentTest(
        name, zeta0, z0, beta0, q0, est.quality, p_col, rej, chi2, len(keys), p_tot, verdict
    )
