"""The region of (zeta, z) the data allow and the test of given exponents against a group's
fit (:func:`.scaling.fit_group` calls them; the calibration is its module docstring's)."""

from __future__ import annotations

import math

import numpy as np
from scipy.stats import chi2 as chi2_dist

from . import collapse as col
from .results import ExponentTest

__all__ = ["region", "p_value", "threshold", "test_exponents"]


def region(grid: col.Landscape, q_best: float, threshold: float):
    """The mask of the consistent region and whether it reaches the box's zeta / z edges."""
    mask = np.isfinite(grid.q) & (grid.q - q_best <= threshold)
    return mask, bool(mask[0].any() or mask[-1].any()), bool(mask[:, 0].any() or mask[:, -1].any())


def p_value(null: np.ndarray, observed: float) -> float:
    """The bootstrap p-value (1 + #{null >= observed}) / (B + 1)."""
    return float((1 + np.sum(null >= observed)) / (null.size + 1))


def threshold(null: np.ndarray, level: float) -> float:
    """The largest Delta whose p-value is at least 1 - level: the region {Delta <= c} is
    then exactly the set of points the test does not reject."""
    if null.size == 0:
        return math.nan
    need = math.ceil((1 - level) * (null.size + 1) - 1 - 1e-12)  # #{null >= Delta} needed
    if need <= 0:
        return math.inf
    return float(np.sort(null)[::-1][min(need, null.size) - 1])


def test_exponents(res, name, ref, est, delta_best, delta_ref, boots, level) -> ExponentTest:
    zeta0, z0 = float(ref[0]), float(ref[1])
    beta0 = float(ref[2]) if len(ref) > 2 and ref[2] is not None else math.nan
    q0 = col.quality(est.data, zeta0, z0)
    p_col = rej = math.nan
    if delta_best.size:
        p_col = p_value(delta_best, q0 - est.quality)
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
