"""The times of a group's spectra that its fits use: a time window (:func:`restrict_times`),
every record of every replicate (:func:`every_time`, to see what the living windows
change), and how many runs' living fronts each time's fit then has (:func:`living_coverage`,
:func:`coverage_text`: the exponent table's ``coverage_runs``).
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from .binning import alive_mask
from .spectra import AnalysisError, runs_in

__all__ = [
    "restrict_times",
    "every_time",
    "same_time_tolerance",
    "living_coverage",
    "coverage_text",
]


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


def every_time(spectra: list[xr.Dataset]) -> list[xr.Dataset]:
    """The spectra with every time of every replicate used by the fits, the dead fronts'
    too (``grt scaling --all-times``: to see what the living window changes)."""
    out = []
    for ds in spectra:
        present = np.isfinite(ds["replicate_variance"].values)
        out.append(ds.assign(replicate_alive=(("replicate", "time"), present.astype(np.int8))))
    return out


def same_time_tolerance(datasets: list[xr.Dataset]) -> float:
    """[s] Records of runs with different time steps closer than this are one time: a run
    records at the step nearest each nominal time, so a quarter of the smallest record
    spacing of ``datasets``."""
    spacing = min(
        (float(np.min(np.diff(ds["time"].values))) for ds in datasets if ds.sizes["time"] > 1),
        default=np.inf,
    )
    return 0.25 * spacing if np.isfinite(spacing) else 1e-9


def living_coverage(spectra: list[xr.Dataset], names=None) -> list[tuple[float, int]]:
    """(time [s], runs whose living front the fits use then) over the files of a group,
    for the times t > 0 at which any is; an AnalysisError naming a file with fewer than
    two such times. A file's replicates that are segments of one run count as that run;
    the records of runs with different time steps fall a fraction of a step apart, so
    times within :func:`same_time_tolerance` are one time (the first)."""
    names = names or [f"spectra #{i + 1}" for i in range(len(spectra))]
    used_times, used_runs = [], []
    for ds, name in zip(spectra, names, strict=True):
        t = ds["time"].values
        per_run = ds.sizes["replicate"] // runs_in(ds)
        n = alive_mask(ds).sum(axis=0)
        used = (t > 0) & (n > 0)
        if used.sum() < 2:
            raise AnalysisError(
                f"{name}: {int(used.sum())} time(s) after t = 0 with a living front in the "
                f"window (its records: {t[0]:g} .. {t[-1]:g} s); a fit needs >= 2"
            )
        used_times.append(t[used])
        used_runs.append(-(-n[used] // per_run))  # (a run counts while any segment lives)
    t_all = np.concatenate(used_times)
    n_all = np.concatenate(used_runs)
    order = np.argsort(t_all, kind="stable")
    tol = same_time_tolerance(spectra)
    coverage: list[list] = []
    for ti, ni in zip(t_all[order], n_all[order], strict=True):
        if coverage and ti - coverage[-1][0] <= tol:
            coverage[-1][1] += int(ni)
        else:
            coverage.append([round(float(ti), 6), int(ni)])
    return [(t, n) for t, n in coverage]


def coverage_text(coverage: list[tuple[float, int]]) -> str:
    """ "9 runs 0.045-0.125 s, 8 0.13-0.135 s, 3 0.14 s": the runs that each time's fit uses,
    in spans of the same count."""
    spans: list[list] = []
    for t, n in coverage:
        if spans and spans[-1][2] == n:
            spans[-1][1] = t
        else:
            spans.append([t, t, n])
    parts = [
        f"{n} {'run' if n == 1 else 'runs'} {a:.4g}" + (f"-{b:.4g}" if b > a else "") + " s"
        for a, b, n in spans
    ]
    return ", ".join(parts)
