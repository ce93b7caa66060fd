"""kappa as a function of the scaled wavenumber X = d k (t / tau)^(1/z): does the spectrum's
drift in time above the crossover (S ~ t^kappa at fixed k) belong to anomalous scaling or
to the falling flank of a peaked Family-Vicsek scaling function?

Under Family-Vicsek scaling, S(k, t) = d (dk)^-(1+2 zeta) g(X) for some g, so at fixed k
S ~ t^kappa(X) with kappa(X) = (1/z) d ln g / d ln X: zero where g is flat, negative on the
falling flank of a g that peaks at the crossover, and tending to zero at large X. Intrinsic
anomalous scaling (Ramasco, Lopez and Rodriguez, PRL 84, 2199, 2000) has g(X) ~ X^(2 (zeta -
zeta_s)) above the crossover: one kappa = 2 (zeta - zeta_s) / z < 0 at every X.

The estimator: in bands of X a factor 2 wide (from X = 1.5), one slope of ln(S - S_g) on
ln t over the log-binned curves' points whose X lies in the band, an offset per file and k
bin, weights 1 / err^2, in bands with at least 4 such bins; S_g the grain-noise floor
(:func:`.spectra.grain_noise_floor`), points where S < 2 S_g left out. Its errors are
:mod:`.scaling`'s (bootstrap, and the shifts of the k and t windows); the verdict
(:func:`verdict`) reads the bands from X = 3 on (above the crossover, where the table's
kappa starts):

- "intrinsic anomalous": kappa is the same in every band (chi^2 of a constant, p >= 0.05)
  and that constant below zero by more than 3 of its total errors;
- "Family-Vicsek": every band within 2 total errors of zero, and their weighted mean's
  error below 0.2 (a kappa too uncertain to be told from zero is "undecided");
- "Family-Vicsek with a peaked scaling function": kappa's tail (the bands from X = 12 on,
  pooled with weights 1 / err^2) within 2 total errors of zero and its error below 0.2, the
  bands not all so: kappa goes to zero at large X;
- otherwise "undecided", with the reason.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.stats import chi2

__all__ = ["X_EDGES", "X_VERDICT", "X_TAIL", "KappaProfile", "kappa_by_x", "verdict"]

X_EDGES = 1.5 * 2.0 ** np.arange(9)  # band edges in X: 1.5, 3, 6, ..., 384
X_VERDICT = 3.0  # the verdict reads the bands from here on (above the crossover)
X_TAIL = 12.0  # kappa's tail: the bands from here on (a factor 4 above the crossover's)
ZERO_ERRORS = 2.0  # "zero": within this many total errors
NEGATIVE_ERRORS = 3.0  # "below zero": by more than this many total errors
INFORMATIVE = 0.2  # "zero" decides only with a total error below this (the tail, the mean)
NOISE_MARGIN = 2.0  # a point is used where S >= this x the grain-noise floor
MIN_CELLS = 4  # a band's kappa needs this many k bins (of any file) seen at two times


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


def kappa_by_x(curves, z: float, tau: float, edges=X_EDGES) -> tuple[np.ndarray, np.ndarray]:
    """(kappa per band of X, the bands' geometric-mean X) from binned curves
    (:class:`.binning.Curve`) at the collapse's z and tau [s]; NaN in bands with fewer
    than ``MIN_CELLS`` k bins seen at two times."""
    n = len(edges) - 1
    values, centres = np.full(n, math.nan), np.full(n, math.nan)
    if not (math.isfinite(z) and math.isfinite(tau)):
        return values, centres
    cells: list[dict] = [{} for _ in range(n)]
    for c in curves:
        x = c.dk * (c.time / tau) ** (1.0 / z)
        s = np.exp(c.log_power)
        floor = c.noise_floor
        with np.errstate(invalid="ignore"):
            use = c.below_cut() & np.isfinite(c.log_power) & (s >= NOISE_MARGIN * floor)
        band = np.digitize(x, edges) - 1
        use &= (band >= 0) & (band < n)
        for i in np.flatnonzero(use):
            signal = s[i] - floor
            cells[band[i]].setdefault((c.file, i), []).append(
                (math.log(c.time), math.log(signal), c.log_err[i] * s[i] / signal, math.log(x[i]))
            )
    for b, got in enumerate(cells):
        groups, lx = [], []
        for pts in got.values():
            if len(pts) < 2:
                continue
            t, y, e, xx = (np.array(v) for v in zip(*pts, strict=True))
            groups.append((t, y, 1.0 / e**2))
            lx.extend(xx.tolist())
        if len(groups) >= MIN_CELLS:
            values[b] = _within_slope(groups)
            centres[b] = math.exp(float(np.mean(lx)))
    return values, centres


@dataclass
class KappaProfile:
    """kappa in bands of X with its errors, and what it says (module docstring)."""

    edges: np.ndarray
    centres: np.ndarray
    value: np.ndarray
    stat: np.ndarray = field(default=None)
    sys: np.ndarray = field(default=None)
    verdict: str = "undecided"
    reason: str = ""

    def __post_init__(self):
        n = len(self.value)
        if self.stat is None:
            self.stat = np.full(n, math.nan)
        if self.sys is None:
            self.sys = np.full(n, math.nan)

    def tail(self) -> tuple[float, float]:
        """(kappa, its total error) pooled over the bands from X = 12 on, weights
        1 / err^2 (the systematic parts taken as independent); NaN without such bands."""
        e = self.error
        m = (self.edges[:-1] >= X_TAIL * (1 - 1e-9)) & np.isfinite(self.value) & (e > 0)
        if not m.any():
            return math.nan, math.nan
        w = 1.0 / e[m] ** 2
        return float(np.sum(w * self.value[m]) / np.sum(w)), float(1.0 / math.sqrt(np.sum(w)))

    @property
    def error(self) -> np.ndarray:
        """The total error per band (statistical and systematic in quadrature)."""
        stat = np.where(np.isfinite(self.stat), self.stat, 0.0)
        sys = np.where(np.isfinite(self.sys), self.sys, 0.0)
        total = np.hypot(stat, sys)
        return np.where(np.isfinite(self.stat) | np.isfinite(self.sys), total, math.nan)

    def text(self) -> str:
        """ "X 3-6: -0.41 +- 0.08; X 6-12: ...": the determined bands."""
        parts = []
        for lo, hi, v, e in zip(
            self.edges[:-1], self.edges[1:], self.value, self.error, strict=True
        ):
            if math.isfinite(v):
                err = f"{e:.2g}" if math.isfinite(e) and e > 0 else "n/a"
                parts.append(f"X {lo:g}-{hi:g}: {v:.3f} +- {err}")
        return "; ".join(parts)


def verdict(profile: KappaProfile) -> tuple[str, str]:
    """(verdict, reason) of a kappa profile with its errors (module docstring)."""
    lo = profile.edges[:-1]
    err = profile.error
    m = (lo >= X_VERDICT * (1 - 1e-9)) & np.isfinite(profile.value) & np.isfinite(err) & (err > 0)
    v, e = profile.value[m], err[m]
    if v.size < 2:
        return "undecided", (
            f"kappa has {v.size} band(s) of X >= {X_VERDICT:g} with errors: two are needed"
        )
    w = 1.0 / e**2
    mean = float(np.sum(w * v) / np.sum(w))
    chi = float(np.sum(((v - mean) / e) ** 2))
    p_const = float(chi2.sf(chi, v.size - 1))
    bands = f"{v.size} bands of X from {lo[m][0]:g}"
    mean_err = float(1.0 / math.sqrt(np.sum(w)))
    if p_const >= 0.05 and mean + NEGATIVE_ERRORS * mean_err < 0:
        return "intrinsic anomalous", (
            f"kappa {mean:.3f} +- {mean_err:.2g} in every band (constant: p = "
            f"{p_const:.2g}; {bands}), below zero by more than {NEGATIVE_ERRORS:g} total errors"
        )
    zero = np.abs(v) <= ZERO_ERRORS * e
    if zero.all() and mean_err < INFORMATIVE:
        return "Family-Vicsek", (
            f"kappa within {ZERO_ERRORS:g} total errors of zero in every band ({bands}; "
            f"together {mean:.3f} +- {mean_err:.2g})"
        )
    if zero.all():
        return "undecided", (
            f"kappa is within {ZERO_ERRORS:g} total errors of zero in every band but too "
            f"uncertain to say it is zero (together {mean:.3f} +- {mean_err:.2g}; {bands})"
        )
    tail, tail_err = profile.tail()
    tail_text = f"{tail:.3f} +- {tail_err:.2g} at X >= {X_TAIL:g}"
    if not math.isfinite(tail):
        return "undecided", f"kappa has no band of X >= {X_TAIL:g} ({bands})"
    tail_zero = abs(tail) <= ZERO_ERRORS * tail_err
    if tail_zero and tail_err < INFORMATIVE:
        return "Family-Vicsek with a peaked scaling function", (
            f"kappa goes to zero at large X ({tail_text}) from {v[0]:.3f} +- {e[0]:.2g} at "
            f"X {lo[m][0]:g}-{2 * lo[m][0]:g} ({bands}; constant: p = {p_const:.2g})"
        )
    if tail_zero:
        why = f"kappa at large X is too uncertain to decide ({tail_text})"
    elif p_const < 0.05:
        why = (
            f"kappa varies with X (constant: p = {p_const:.2g}) and does not go to zero at "
            f"large X ({tail_text})"
        )
    else:
        why = (
            f"kappa {mean:.3f} +- {mean_err:.2g} in every band (constant: p = {p_const:.2g}) "
            f"but not below zero by {NEGATIVE_ERRORS:g} total errors"
        )
    return "undecided", why
