"""How long a run's detachment front lasts: the pack stays up while its lower boundary rises
as grains leave it, and the front ends when the pack stops being one.

From a run's profiles (``grt profiles``: the front at every kept record, the dropped records
listed), the front's last time is the last record before the first of

- **lost**: a record without a front, or whose band no longer fits above the floor (the pack
  has emptied, or lies on the floor);
- **fell back**: once the front has risen ``fall`` d (default 5) above its first height, it
  lies more than ``fall`` d below its highest rise so far at two records in a row, as when
  the pack slides down between side walls as a plug (its lower boundary moves down with it,
  where grains leaving it can only move it up). A dip at one record that comes back is a
  dense blob under the front, and before the first fingers detach the front may sink by a
  few d as the pack's base dilates; neither is a fall;
- **broke through**: the front jumps more than ``jump`` d (default 25) up in one record, as
  when bubbles reach the top wall and the rows under it no longer hold a compact pack;
- **top emptied**: the pack's top has emptied (below): the pack has left the lid, or broken
  into columns hanging from it, and is no longer the pack hanging under the lid whose base
  the front is.

A front that meets none of them lasts to the run's end (``reason`` "the run's end": the true
lifetime is longer). Both thresholds lie well above the front's fluctuations from record to
record in fingering cells (1-3 d at records 5 ms apart, docs/analysis.md) and well below the
plug's fall and the break-through (tens of d).

A run's front is alive, and its profiles a measurement of the interface under it, from the
record at which the band under the front has filled to the front's last time
(:func:`living_window`): the band has filled at the first record at which its mean solid
fraction reaches ``fill`` (0.75) of its median over the records up to the front's end. Before
that the band lies in the clear gap under a pack whose fingers are only starting to detach
(its mean rises from a few % to its usual value within 10-20 ms in air), and its fluctuations
measure how much solid has arrived, not how the interface roughens. Every fit uses a run's
profiles only inside its living window (:func:`granular_rt.analysis.spectra.spectra_dataset`).

Beside it the table gives when the pack's top empties (``pack_top_empties`` of the profiles,
:func:`granular_rt.analysis.front.top_empties`): the pack has left the lid, or broken into
columns hanging from it.
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr

from ..atomic import write_text
from .options import OPTIONS
from .spectra import AnalysisError

__all__ = [
    "LivingWindow",
    "front_lifetime",
    "band_filled",
    "living_window",
    "lifetime_row",
    "write_lifetimes",
]


LOST, FELL_BACK, BROKE_THROUGH, RUN_END = "lost", "fell back", "broke through", "the run's end"
TOP_EMPTIED = "top emptied"
NO_FRONT = "no front"


def front_lifetime(
    times: np.ndarray,
    kept: np.ndarray,
    height: np.ndarray,
    d: float,
    fall: float = OPTIONS.front_fall,
    jump: float = OPTIONS.front_jump,
    top_empties: float = float("nan"),
) -> tuple[float, str, float]:
    """(last time of the front [s], why it ended, its highest rise [d] until then).

    ``times`` [s] are all the run's records, ``kept`` [s] those with a front, ``height`` [m]
    the front at the kept records, ``top_empties`` [s] when the pack's top emptied (NaN:
    never; module docstring)."""
    if fall <= 0 or jump <= 0:
        raise AnalysisError(f"fall {fall:g} d and jump {jump:g} d: must be > 0")
    times = np.sort(np.asarray(times, dtype=np.float64))
    kept = np.asarray(kept, dtype=np.float64)
    if kept.size == 0:
        raise AnalysisError("no record with a front")
    height = np.asarray(height, dtype=np.float64)
    rise = (height - height[0]) / d
    # records of the same time: within a quarter of their spacing
    tol = 0.25 * (np.min(np.diff(times)) if times.size > 1 else 1.0)
    start = int(np.argmin(np.abs(times - kept[0])))
    highest, last, previous = rise[0], float(kept[0]), rise[0]
    below = None  # (the last time before it, the highest rise) while the front is down
    for t in times[start + 1 :]:
        if t >= top_empties - tol:
            return last, TOP_EMPTIED, highest
        i = int(np.argmin(np.abs(kept - t)))
        if abs(kept[i] - t) > tol:
            return last, LOST, highest
        r = rise[i]
        if r - previous > jump:
            return last, BROKE_THROUGH, highest
        if highest > fall and r < highest - fall:
            if below is not None:  # a second record down: the pack is falling
                return below[0], FELL_BACK, below[1]
            below = (last, highest)
        else:
            below = None  # a dip that came back: a blob under the front, not a fall
            highest = max(highest, r)
        last, previous = float(t), r
    if below is not None:  # the run ends during a fall
        return below[0], FELL_BACK, below[1]
    return last, RUN_END, highest


def band_filled(
    times: np.ndarray, band_mean: np.ndarray, end: float, fill: float = OPTIONS.band_fill
):
    """The first time [s] at which the band's mean solid fraction ``band_mean`` (at
    ``times``) reaches ``fill`` of its median over the times up to ``end`` (the front's
    last time); the first time where that median is not above 0."""
    if not 0.0 < fill <= 1.0:
        raise AnalysisError(f"band fill fraction {fill:g}: must be > 0 and <= 1")
    times = np.asarray(times, dtype=np.float64)
    band_mean = np.asarray(band_mean, dtype=np.float64)
    alive = times <= end * (1 + 1e-9)
    if not alive.any():
        raise AnalysisError(f"no record up to the front's end {end:g} s")
    level = fill * float(np.median(band_mean[alive]))
    if not level > 0:
        return float(times[0])
    reached = np.flatnonzero(alive & (band_mean >= level))
    return float(times[reached[0]])


@dataclass(frozen=True)
class LivingWindow:
    """A run's living front: from ``start`` (its band filled) to ``end`` (its last time)
    [s]; ``reason``: why it ends (one of the reasons of :func:`front_lifetime`, or
    "no front" for profiles without one, whose every time is used)."""

    start: float
    end: float
    reason: str

    def text(self) -> str:
        return f"{self.start:.4g}-{self.end:.4g} s ({self.reason})"


def living_window(
    profiles: xr.Dataset,
    name: str = "profiles",
    fall: float = OPTIONS.front_fall,
    jump: float = OPTIONS.front_jump,
    fill: float = OPTIONS.band_fill,
) -> LivingWindow:
    """The times [s] over which a run's profiles measure a living front (module
    docstring). Profiles without ``front_height`` (synthetic interfaces) live throughout."""
    t = profiles["time"].values.astype(np.float64)
    if "front_height" not in profiles or "grain_diameter" not in profiles.attrs:
        return LivingWindow(float(t[0]), float(t[-1]), NO_FRONT)
    d = float(profiles.attrs["grain_diameter"])
    end, reason, _ = front_lifetime(*_front_series(profiles), d, fall, jump, _top(profiles))
    band_mean = profiles["density_profile"].values.mean(axis=-1)
    start = band_filled(t, band_mean, end, fill)
    return LivingWindow(start, end, reason)


def _times_of(profiles: xr.Dataset) -> np.ndarray:
    if "record_time" in profiles:
        return np.asarray(profiles["record_time"].values, dtype=np.float64)
    kept = profiles["time"].values
    dropped = str(profiles.attrs.get("dropped_times", "none"))
    extra = [float(v) for v in dropped.split(",")] if dropped.strip() != "none" else []
    return np.sort(np.concatenate([kept, np.array(extra, dtype=np.float64)]))


def _top(profiles: xr.Dataset) -> float:
    """When the pack's top emptied [s] (NaN: never, or profiles that do not say)."""
    return float(profiles.attrs.get("pack_top_empties", float("nan")))


def _front_series(profiles: xr.Dataset) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(every record's time, the times with a front, the front there [m]): from
    ``front_height_all`` where the profiles have it (the front also at records whose band a
    reduced field does not hold), else from the profiles' own records."""
    if "front_height_all" in profiles:
        times = _times_of(profiles)
        h = np.asarray(profiles["front_height_all"].values, dtype=np.float64)
        ok = np.isfinite(h)
        return times, times[ok], h[ok]
    return _times_of(profiles), profiles["time"].values, profiles["front_height"].values


def lifetime_row(
    profiles: xr.Dataset,
    name: str,
    fall: float = OPTIONS.front_fall,
    jump: float = OPTIONS.front_jump,
):
    """One run's row: its name, grain diameter [um], seed, when its band filled [s], its
    front's last time [s], why it ended, its highest rise [d], the run's last record [s],
    when the pack's top empties [s]."""
    if "grain_diameter" not in profiles.attrs or "front_height" not in profiles:
        raise AnalysisError(
            f"{name}: no grain_diameter or front_height (not a profiles.nc of grt profiles)"
        )
    d = float(profiles.attrs["grain_diameter"])
    times = _times_of(profiles)
    last, reason, highest = front_lifetime(*_front_series(profiles), d, fall, jump, _top(profiles))
    band_mean = profiles["density_profile"].values.mean(axis=-1)
    return {
        "run": name,
        "fluid": str(profiles.attrs.get("fluid", "")),
        "diameter_um": round(d * 1e6, 3),
        "seed": profiles.attrs.get("seed", ""),
        "band_filled_s": band_filled(profiles["time"].values, band_mean, last),
        "front_ends_s": last,
        "reason": reason,
        "highest_rise_d": highest,
        "run_end_s": float(times[-1]),
        "top_empties_s": float(profiles.attrs.get("pack_top_empties", float("nan"))),
    }


COLUMNS = [
    "run",
    "fluid",
    "diameter_um",
    "seed",
    "band_filled_s",
    "front_ends_s",
    "reason",
    "highest_rise_d",
    "run_end_s",
    "top_empties_s",
]


def _point(run: str) -> str:
    return run.rsplit("_seed~", 1)[0]


def write_lifetimes(
    path: Path, rows: list[dict], fall: float = OPTIONS.front_fall, jump: float = OPTIONS.front_jump
):
    """tables/fronts.csv (a row per run) and .md (a row per point: the seeds' times)."""
    path = Path(path)
    if path.suffix != ".csv":
        raise AnalysisError(f"{path}: must end in .csv (the .md goes beside it)")
    path.parent.mkdir(parents=True, exist_ok=True)
    rows = sorted(rows, key=lambda r: (_point(r["run"]), str(r["seed"])))
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=COLUMNS, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    write_text(path, buf.getvalue())
    md = [
        f"How long the detachment front lasts: its last time before it is lost, falls back "
        f"{fall:g} d below its highest rise (the pack sliding down), jumps {jump:g} d in "
        "a record (broken through) or the pack's top empties; '>' where it lasted to the "
        f"run's end. The pack's top empties when its top {OPTIONS.top_band:g} d hold less "
        "than half its solid fraction (it has left the lid, or broken into hanging columns); "
        "'>' where it had not by the run's end. The band has filled when its mean solid "
        f"fraction first reaches {OPTIONS.band_fill:g} of its median up to the front's end: "
        "the fits use each run from then to its front's end.",
        "",
        "| point | runs | band filled, each seed [s] | front ends [s], mean (min-max) "
        "| each seed [s] | why | highest rise [d] | the pack's top empties, each seed [s] |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    points: dict[str, list[dict]] = {}
    for r in rows:
        points.setdefault(_point(r["run"]), []).append(r)
    for point, got in points.items():
        ends = np.array([r["front_ends_s"] for r in got])
        censored = any(r["reason"] == RUN_END for r in got)
        each = ", ".join(
            (">" if r["reason"] == RUN_END else "") + f"{r['front_ends_s']:.3g}" for r in got
        )
        reasons = sorted({r["reason"] for r in got})
        rise = ", ".join(f"{r['highest_rise_d']:.0f}" for r in got)
        top = ", ".join(
            f"{r['top_empties_s']:.3g}"
            if np.isfinite(r["top_empties_s"])
            else f">{r['run_end_s']:.3g}"
            for r in got
        )
        mean = f"{'>' if censored else ''}{ends.mean():.3g} ({ends.min():.3g}-{ends.max():.3g})"
        filled = ", ".join(f"{r['band_filled_s']:.3g}" for r in got)
        md.append(
            f"| {point} | {len(got)} | {filled} | {mean} | {each} | {', '.join(reasons)} "
            f"| {rise} | {top} |"
        )
    write_text(path.with_suffix(".md"), "\n".join(md) + "\n")
    return [path, path.with_suffix(".md")]
