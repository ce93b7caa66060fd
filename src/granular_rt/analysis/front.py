"""The detachment front: the lower boundary of the compact pack (docs/design.md, section 7).

From the horizontally averaged solid fraction s(y, t), the pack's solid fraction s_pack is
the mean of s over the rows of the pack at the first time (rows above half the maximum). At
each time the front is where s, followed downwards from the top of the cell (past any gap
against the top wall), first falls below ``threshold`` x s_pack (default 0.5), interpolated
linearly between rows. The search starts at the top of the highest stretch of rows at or
above the level that is at least ``skin`` thick: a pack that has sunk a few d from the lid
has a ragged top, rows whose mean hovers at the level, and a dense row or two over a dilute
one there is not the pack's base (without the rule the front would read the lid at one
record and the pack's base at the next, a false break-through; ``OPTIONS.front_skin``, 2
d). NaN where no compact pack is left.

The pack's top empties when the mean of s over the rows within ``band`` (20 d) under the
pack's top at the first time falls below ``threshold`` x s_pack: the pack has left the lid,
or broken into columns hanging from it.
"""

from __future__ import annotations

import numpy as np

from .options import OPTIONS

__all__ = [
    "pack_solid_fraction",
    "front_height",
    "top_empties",
]


def pack_solid_fraction(mean_profile_t0: np.ndarray) -> float:
    """s_pack from s(y) at the first time: the mean over rows above half its maximum."""
    s = np.asarray(mean_profile_t0, dtype=np.float64)
    rows = s > 0.5 * s.max()
    return float(s[rows].mean()) if rows.any() else float("nan")


def front_height(
    y: np.ndarray,
    mean_solid: np.ndarray,
    s_pack: float,
    threshold: float = OPTIONS.threshold,
    skin: float = 0.0,
) -> np.ndarray:
    """Front height [m] per time from s(time, y) (y ascending); dense stretches thinner than
    ``skin`` [m] at the top are not the pack (module docstring)."""
    s = np.asarray(mean_solid, dtype=np.float64)
    level = threshold * s_pack
    dy = float(y[1] - y[0]) if len(y) > 1 else 1.0
    skin_rows = int(np.ceil(skin / dy - 1e-9)) if skin > 0 else 1
    out = np.full(s.shape[0], np.nan)
    for i, row in enumerate(s):
        above = row >= level
        if not above.any():
            continue
        top = int(np.nonzero(above)[0][-1])  # the highest row at the level
        while True:
            j = top
            while j > 0 and row[j - 1] >= level:
                j -= 1
            if top - j + 1 >= skin_rows or j == 0:
                break
            lower = np.nonzero(above[:j])[0]  # a thin skin: the pack starts further down
            if lower.size == 0:
                break
            top = int(lower[-1])
        if j == 0:
            out[i] = y[0]  # the pack reaches the floor
            continue
        # crossing between rows j - 1 (below the level) and j (at or above)
        a, b = row[j - 1], row[j]
        out[i] = y[j - 1] + (level - a) / (b - a) * (y[j] - y[j - 1])
    return out


def top_empties(
    times: np.ndarray,
    y: np.ndarray,
    mean_solid: np.ndarray,
    s_pack: float,
    d: float,
    band: float = OPTIONS.top_band,
    threshold: float = OPTIONS.threshold,
) -> float:
    """The first time [s] at which the pack's top ``band`` d hold less than ``threshold`` x
    s_pack (module docstring); NaN if they never do."""
    s = np.asarray(mean_solid, dtype=np.float64)
    level = threshold * s_pack
    pack = np.nonzero(s[0] >= level)[0]
    if pack.size == 0:
        return float("nan")
    rows = (y > y[pack[-1]] - band * d) & (y <= y[pack[-1]])
    empty = np.nonzero(s[:, rows].mean(axis=1) < level)[0]
    return float(times[empty[0]]) if empty.size else float("nan")
