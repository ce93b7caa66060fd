"""What a group's scaling fit gives: each exponent with its errors or the reason it is
undetermined, the test of given exponents, and the whole result (:func:`.scaling.fit_group`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from . import collapse as col
from .kappa import KappaProfile
from .local_exponent import Plateau

if TYPE_CHECKING:
    from .estimators import Estimate

__all__ = ["Exponent", "ExponentTest", "ScalingResult", "error_text", "EXPONENTS"]

EXPONENTS = ("zeta", "z", "gamma", "beta", "tau", "zeta_s", "kappa", "zeta_hdc")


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
    """An error to two significant digits; n/a where unknown (nan) or not measured (0, or
    rounding's 1e-16: all resamples or variants gave the same value)."""
    return f"{e:.2g}" if math.isfinite(e) and e > 1e-9 else "n/a"  # (1e-16: resamples alike)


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
    coverage_runs: str = ""  # the runs each time's fit uses (times.coverage_text)
    kappa_x: KappaProfile | None = None  # kappa in bands of X, its errors and verdict
    dependence: list = field(default_factory=list)  # (choice, label, ScalingResult)
    dependence_label: str = ""  # the nominal's band and cell ("band 10 d, cell 1 d")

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

    def mark_undetermined(self, est: Estimate, k_window) -> None:
        """Mark the point estimates of ``est`` that are undetermined, and why (a collapse on
        its search bound, an estimator without its data); ``k_window``: the one given."""
        res = self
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
                "the master curve has no crossover inside the data"
                if res.z.determined
                else "needs z"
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
