"""Family-Vicsek exponents of a group of spectra, each with a statistical and a systematic
error, or undetermined with the reason (docs/analysis.md has the method and its tests).

A group is a list of spectra datasets (``grt spectra`` output), for example all grain sizes of
the air runs; lengths are in units of the grain diameter d, curves are those of
:mod:`.binning`. The point estimates are :mod:`.estimators`'s (zeta and z from the collapse,
tau, beta, gamma, zeta_s, kappa, the local exponent's plateau, zeta_hdc), the result's
classes :mod:`.results`'s; this module adds the errors and the consistency test.

Errors:

- statistical: the standard deviation over ``n_boot`` bootstrap resamples of the replicates of
  every file (the windows held at those chosen on all the data). A resample draws n - 1 of a
  file's n replicates (with replacement): for a mean that has the variance of the n-replicate
  mean, where drawing n underestimates it by a factor (n - 1) / n, a third for three seeds;
- systematic: paired re-analyses of the same runs, one "choice" at a time, among the choices
  that estimate the same quantity: the k range (the cut at 8 cells and 4 d instead of 6 and
  3; the slope window's start x/ 2^(1/2)), the time window inside the fronts' lives (its
  start x 1.5, its end / 1.5, beta's window ending at L/8), and any alternative spectra of
  the same runs the caller gives as such (``alternatives``). Per choice the largest shift
  from the nominal value; the choices in quadrature.

The choices that define the observable (the band under the front, the analysis cell) change
what is measured, not how well: the same runs analysed with them (``dependences``) are fitted
in full, each with its own errors, and reported beside the nominal fit as a dependence
(``ScalingResult.dependence``), never inside its error bar. They keep the nominal's high-k
cut, so that no choice counts a k range twice (a cell of 0.5 d would move the cut from
d k 1.05 to 2.09, which the k range's own choice already covers).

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
import warnings

import numpy as np
import xarray as xr

from . import collapse as col
from .binning import check_spectra
from .consistency import region, test_exponents, threshold
from .estimators import Estimate, estimate
from .kappa import X_EDGES, KappaProfile, verdict
from .local_exponent import plateau
from .options import OPTIONS
from .results import EXPONENTS, Exponent, ExponentTest, ScalingResult, error_text
from .spectra import AnalysisError, check_one_kind, runs_in
from .times import coverage_text, living_coverage

__all__ = [
    "Exponent",
    "ExponentTest",
    "ScalingResult",
    "fit_group",
    "error_text",
    "LEVEL",
    "EXPONENTS",
]

LEVEL = 0.95  # confidence level of the consistent region and the tests
#: the systematic variants made from the same spectra: (choice, label, settings)
INTERNAL_VARIANTS = (
    ("k range", "cut at 8 cells and 4 d", {"cut_scale": 4.0 / 3.0}),
    ("k range", "slope window starts 2^(1/2) higher", {"slope_lo_factor": 2**0.5}),
    ("k range", "slope window starts 2^(1/2) lower", {"slope_lo_factor": 2**-0.5}),
    ("t window", "starts 1.5x later", {"t_lo_factor": 1.5}),
    ("t window", "ends 1.5x earlier", {"t_hi_factor": 1.0 / 1.5}),
    ("t window", "beta before xi = L/8", {"beta_xi_hi": 0.125}),
)


# -- the whole fit -------------------------------------------------------------------------


def _zoom(est: Estimate, res: ScalingResult) -> col.Landscape:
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


def _intervals(res: ScalingResult, est: Estimate, grid: col.Landscape, level: float):
    """The consistent region's projections on zeta, z and gamma; zeta or z whose region
    reaches the search box's bound is not constrained (nan)."""
    mask, zeta_edge, z_edge = region(grid, est.quality, res.threshold)
    zoom = res.zoom = _zoom(est, res)
    zmask, zoom_zeta_edge, zoom_z_edge = region(zoom, est.quality, res.threshold)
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


def fit_group(
    spectra: list[xr.Dataset],
    *,
    names=None,
    n_boot: int = OPTIONS.n_boot,
    seed: int = 0,
    k_window: tuple[float, float] | None = None,
    bins_per_decade: int = 8,
    alternatives: dict | None = None,
    references: dict | None = None,
    level: float = LEVEL,
    progress=None,
    k_max: float | None = None,
    dependences: dict | None = None,
) -> ScalingResult:
    """The exponents of a group (module docstring), with their errors.

    ``alternatives``: {choice: [group, ...]}, the same runs analysed otherwise (each group a
    list of spectra in the order of ``spectra``) whose shifts estimate the same quantity;
    ``dependences``: {choice: [group, ...]} in the same form, the same runs analysed with
    another observable (the band's height, the analysis cell): each fitted in full at the
    nominal's high-k cut, in ``res.dependence`` as (choice, label, result);
    ``references``: {name: (zeta, z, beta or nan)} to test against the data; ``progress``:
    called with (done, total) as the bootstrap and the variants go; ``k_max``: a high-k cut
    in d k below the files' own (another analysis cell over the nominal's k range).
    Each file's replicates enter at the times its ``replicate_alive`` marks (their living
    fronts, :func:`granular_rt.analysis.spectra.spectra_dataset`)."""
    names = names or [f"spectra #{i + 1}" for i in range(len(spectra))]
    if not spectra:
        raise AnalysisError("no spectra given")
    for ds, name in zip(spectra, names, strict=True):
        check_spectra(ds, name)
    check_one_kind(spectra, names, "power", same_fluid=False)  # (points may differ in fluid)
    coverage = living_coverage(spectra, names)
    est = estimate(spectra, k_window=k_window, bins_per_decade=bins_per_decade, k_max=k_max)
    grid = col.landscape(est.data)  # (the same grid as the search's: the figure's landscape)
    t_first, t_last = coverage[0][0], coverage[-1][0]
    n_rep = [ds.sizes["replicate"] for ds in spectra]  # (the bootstrap's samples)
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
        n_runs=sum(runs_in(ds) for ds in spectra),
        n_boot=0,
        landscape=grid,
        master_level=est.master_level,
        coverage_runs=coverage_text(coverage),
        kappa_x=KappaProfile(X_EDGES, est.kappa_x_centres, est.kappa_x),
        dependence_label=_label(spectra, 0),
    )
    res.mark_undetermined(est, k_window)

    # statistical: bootstrap over the replicates of every file
    theta = (est.zeta, est.z)
    references = dict(references or {})
    boots, delta_best, delta_ref = [], [], {k: [] for k in references}
    boot_kx = []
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
                b = estimate(
                    spectra,
                    reps,
                    k_window=k_window,
                    bins_per_decade=bins_per_decade,
                    start=theta,
                    k_max=k_max,
                )
            except AnalysisError:
                continue
            boots.append(b.values())
            boot_kx.append(b.kappa_x)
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
        kx = np.array(boot_kx)
        with warnings.catch_warnings():  # (bands no resample sees)
            warnings.simplefilter("ignore", RuntimeWarning)
            res.kappa_x.stat = np.nanstd(kx, axis=0, ddof=1)
        res.kappa_x.stat[np.isfinite(kx).sum(axis=0) < 2] = math.nan
        delta_best = np.array(delta_best)
        delta_best = delta_best[np.isfinite(delta_best)]
        res.threshold = threshold(delta_best, level)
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
    kx_shifts: dict = {}
    for choice, label, group, kw in variants:
        done += 1
        if progress is not None:
            progress(done, total)
        # a variant of the slope's window alone leaves the collapse's data as they are: its
        # collapse is the nominal one (a new search could only add the search's own noise)
        same_data = group is spectra and set(kw) <= {"slope_lo_factor"}
        try:
            got = estimate(
                group,
                k_window=k_window,
                bins_per_decade=bins_per_decade,
                start=theta if same_data else None,
                k_max=k_max,
                **kw,
            )
        except AnalysisError as exc:
            res.notes.append(f"variant {choice} ({label}) not fitted: {exc}")
            continue
        v = got.values()
        res.variants.append((choice, label, v))
        shift = np.abs(got.kappa_x - res.kappa_x.value)
        old = kx_shifts.get(choice, np.full(shift.size, math.nan))
        kx_shifts[choice] = np.fmax(old, shift)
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
    if kx_shifts:
        parts = np.array(list(kx_shifts.values()))
        seen = np.isfinite(parts).any(axis=0)
        res.kappa_x.sys = np.where(seen, np.sqrt(np.nansum(parts**2, axis=0)), math.nan)
    res.kappa_x.verdict, res.kappa_x.reason = verdict(res.kappa_x)

    # the observable's dependence: the same runs with another band or cell, fitted in full
    cut = min(c.k_hi for c in est.curves)
    for choice, groups in (dependences or {}).items():
        for i, group in enumerate(groups):
            if len(group) != len(spectra):
                raise AnalysisError(
                    f"dependence {choice} #{i + 1}: {len(group)} files for "
                    f"a group of {len(spectra)}"
                )
            label = _label(group, i)
            try:
                other = fit_group(
                    group,
                    names=[f"{n} ({label})" for n in names],
                    n_boot=n_boot,
                    seed=seed,
                    k_window=k_window,
                    bins_per_decade=bins_per_decade,
                    references=references,
                    level=level,
                    k_max=cut,
                )
            except AnalysisError as exc:
                res.notes.append(f"{choice} {label} not fitted: {exc}")
                continue
            res.dependence.append((choice, label, other))

    # the tests of given exponents
    for name, ref in references.items():
        res.tests[name] = test_exponents(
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
