"""The Family-Vicsek collapse of a group's spectra and its quality over (zeta, z).

Family-Vicsek: S(k, t) = d (dk)^-(1+2 zeta) g(dk (t / tau)^(1/z)) with any scaling function g.
In logs, each binned curve (``binning.Curve``) maps to

    x = ln(dk) + ln(t) / z,     y = ln(S / d) + (1 + 2 zeta) ln(dk),

and the exponents are right when all curves fall on one line y = G(x), whatever its shape.

The quality (a pairwise form of Houdayer and Hartmann's, PRB 70, 014418, 2004): the mean
over every point i of every curve and every other curve j *of another time* that covers its
x of (y_i - y_j(x_i))^2 / (s_i^2 + s_j(x_i)^2), with y_j and its error s_j interpolated
linearly between j's neighbouring points. It assumes nothing about g; ~1 when the curves
agree within their errors. Curves of the same time (other grain sizes) are left out: they
fall on each other or not whatever zeta and z are (the size collapse, in units of d), and
counting them would let a z so small that no two times overlap look like a good collapse.

Coverage: the comparisons made at (zeta, z) as a fraction of those when every curve overlaps
every other (1 / z = 0). Below ``MIN_COVERAGE`` (0.25) the curves barely overlap and the
quality is not computed (inf): a collapse can only be judged where the curves meet.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange
from scipy.optimize import minimize

from .binning import Curve
from .spectra import AnalysisError

__all__ = [
    "CollapseData",
    "collapse_data",
    "quality",
    "landscape",
    "best_point",
    "MIN_COVERAGE",
    "ZETA_RANGE",
    "Z_RANGE",
]

MIN_COVERAGE = 0.25
ZETA_RANGE = (0.0, 2.0)  # the search box of the collapse: zeta ...
Z_RANGE = (0.25, 8.0)  # ... and z (log-spaced)


@dataclass
class CollapseData:
    """A group's curves as packed arrays (rows: curves, the points below the cut)."""

    lndk: np.ndarray  # (curves, points) ln(d k)
    ly0: np.ndarray  # ln(S / d)
    err: np.ndarray  # errors of ln S
    n: np.ndarray  # points per curve
    lnt: np.ndarray  # ln t of each curve
    time_id: np.ndarray  # curves of the same time share an id
    full_pairs: int  # comparisons at full overlap (1 / z = 0)

    @property
    def n_curves(self) -> int:
        return self.n.size


def collapse_data(curves: list[Curve]) -> CollapseData:
    """Pack the curves' points below their cut (finite power only) for the quality."""
    use = [c.below_cut() & np.isfinite(c.log_power) for c in curves]
    nb = max(int(m.sum()) for m in use)
    nc = len(curves)
    lndk, ly0, err = np.zeros((nc, nb)), np.zeros((nc, nb)), np.ones((nc, nb))
    n = np.zeros(nc, dtype=np.int64)
    for i, (c, m) in enumerate(zip(curves, use, strict=True)):
        k = int(m.sum())
        lndk[i, :k] = np.log(c.dk[m])
        ly0[i, :k] = c.log_power[m] - math.log(c.d)
        err[i, :k] = c.log_err[m]
        n[i] = k
    times = np.array([c.time for c in curves])
    _, time_id = np.unique(np.round(np.log(times), 9), return_inverse=True)
    lnt = np.log(times)
    data = CollapseData(lndk, ly0, err, n, lnt, time_id.astype(np.int64), 0)
    data.full_pairs = int(_quality(lndk, ly0, err, n, lnt, data.time_id, 0.75, 0.0)[1])
    if data.full_pairs == 0:
        raise AnalysisError(
            "the group's curves do not overlap at any time pair: a collapse "
            "needs spectra at two or more times that share a range of d k"
        )
    return data


@njit(cache=True)
def _quality(lndk, ly0, err, n, lnt, time_id, zeta, inv_z):
    """(sum of the pairwise chi^2 terms / their count, their count) at (zeta, 1/z)."""
    a = 1.0 + 2.0 * zeta
    total = 0.0
    count = 0
    nc = lndk.shape[0]
    for p in range(nc):
        shift_p = lnt[p] * inv_z
        for i in range(n[p]):
            x = lndk[p, i] + shift_p
            y = ly0[p, i] + a * lndk[p, i]
            s2 = err[p, i] * err[p, i]
            for q in range(nc):
                if time_id[q] == time_id[p] or n[q] < 2:
                    continue
                shift_q = lnt[q] * inv_z
                if x < lndk[q, 0] + shift_q or x > lndk[q, n[q] - 1] + shift_q:
                    continue
                xq = x - shift_q  # position in q's own ln(dk)
                lo, hi = 0, n[q] - 1
                while hi - lo > 1:
                    mid = (lo + hi) // 2
                    if lndk[q, mid] <= xq:
                        lo = mid
                    else:
                        hi = mid
                w = (xq - lndk[q, lo]) / (lndk[q, hi] - lndk[q, lo])
                yq = (ly0[q, lo] + a * lndk[q, lo]) * (1.0 - w) + (ly0[q, hi] + a * lndk[q, hi]) * w
                sq = err[q, lo] * (1.0 - w) + err[q, hi] * w
                r = y - yq
                total += r * r / (s2 + sq * sq)
                count += 1
    return (total / count if count else np.inf), count


@njit(cache=True, parallel=True)
def _landscape(lndk, ly0, err, n, lnt, time_id, zetas, inv_zs, min_pairs):
    """The quality on a grid (each point on its own: the same on any number of threads)."""
    out = np.empty((zetas.size, inv_zs.size))
    for i in prange(zetas.size):
        for j in range(inv_zs.size):
            q, c = _quality(lndk, ly0, err, n, lnt, time_id, zetas[i], inv_zs[j])
            out[i, j] = q if c >= min_pairs else np.inf
    return out


def _min_pairs(data: CollapseData) -> float:
    return MIN_COVERAGE * data.full_pairs


def quality(data: CollapseData, zeta: float, z: float) -> float:
    """The collapse quality at (zeta, z); inf where the curves cover each other too little."""
    q, c = _quality(
        data.lndk, data.ly0, data.err, data.n, data.lnt, data.time_id, float(zeta), 1.0 / float(z)
    )
    return float(q) if c >= _min_pairs(data) else math.inf


def coverage(data: CollapseData, zeta: float, z: float) -> float:
    """The comparisons at (zeta, z) as a fraction of those at full overlap."""
    return (
        _quality(
            data.lndk,
            data.ly0,
            data.err,
            data.n,
            data.lnt,
            data.time_id,
            float(zeta),
            1.0 / float(z),
        )[1]
        / data.full_pairs
    )


@dataclass
class Landscape:
    """The quality on a grid: ``q[i, j]`` at ``zeta[i]``, ``z[j]``."""

    zeta: np.ndarray
    z: np.ndarray
    q: np.ndarray


def landscape(data: CollapseData, zetas=None, zs=None) -> Landscape:
    """The quality over a grid of (zeta, z) (default: the search box, 81 x 61 points)."""
    zetas = np.linspace(*ZETA_RANGE, 81) if zetas is None else np.asarray(zetas, float)
    zs = np.geomspace(*Z_RANGE, 61) if zs is None else np.asarray(zs, float)
    q = _landscape(
        data.lndk,
        data.ly0,
        data.err,
        data.n,
        data.lnt,
        data.time_id,
        zetas,
        1.0 / zs,
        _min_pairs(data),
    )
    return Landscape(zetas, zs, q)


@dataclass
class BestPoint:
    zeta: float
    z: float
    quality: float
    zeta_at_bound: bool  # the minimum lies on the search box's zeta bound
    z_at_bound: bool  # ... on its z bound, or where the curves stop overlapping


def best_point(
    data: CollapseData, grid: Landscape | None = None, start: tuple[float, float] | None = None
) -> BestPoint:
    """The (zeta, z) of the best collapse: the grid's minimum (or ``start``), refined by
    Nelder-Mead in (zeta, ln z) inside the search box."""
    if start is None:
        grid = grid or landscape(data)
        if not np.isfinite(grid.q).any():
            raise AnalysisError(
                "the curves of the group overlap too little for a collapse "
                "at any (zeta, z) of the search box"
            )
        i, j = np.unravel_index(int(np.argmin(grid.q)), grid.q.shape)
        start = (float(grid.zeta[i]), float(grid.z[j]))
    lz_lo, lz_hi = math.log(Z_RANGE[0]), math.log(Z_RANGE[1])

    def cost(p):
        zeta, lz = p
        if not (ZETA_RANGE[0] <= zeta <= ZETA_RANGE[1] and lz_lo <= lz <= lz_hi):
            return 1e300
        q = quality(data, zeta, math.exp(lz))
        return q if math.isfinite(q) else 1e300

    x0 = np.array([start[0], math.log(start[1])])
    r = minimize(
        cost,
        x0,
        method="Nelder-Mead",
        options={
            "xatol": 1e-4,
            "fatol": 1e-7,
            "maxiter": 400,
            "initial_simplex": x0 + np.array([[0, 0], [0.05, 0], [0, 0.05]]),
        },
    )
    zeta, z = float(r.x[0]), float(math.exp(r.x[1]))
    q = quality(data, zeta, z)
    zeta_edge = min(zeta - ZETA_RANGE[0], ZETA_RANGE[1] - zeta) < 0.01
    z_edge = min(math.log(z / Z_RANGE[0]), math.log(Z_RANGE[1] / z)) < 0.01
    # the edge of the admissible region: within 10 % of a z at which the curves stop
    # overlapping, the minimum is the overlap's limit, not the data's
    z_edge = z_edge or not (
        math.isfinite(quality(data, zeta, z * 0.9)) and math.isfinite(quality(data, zeta, z / 0.9))
    )
    return BestPoint(zeta, z, q, zeta_edge, z_edge)
