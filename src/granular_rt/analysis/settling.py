"""Whether a group's exponents stop moving as the fit window's end moves out.

A window scan (``grt windows``) fits the same runs over windows that share a start and a k
window and end later and later. An exponent has settled from the end t_j when every later
step of the end shifts it by less than the larger of the two fits' statistical errors. The
windows are nested, so for an exponent that does not move the shift's own error is about
sqrt(s_short^2 - s_long^2), below the shorter window's error: a shift beyond the larger
error is a real move, not noise. An exponent undetermined at any end after t_j has not
settled there.
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

from ..atomic import write_text
from .table import cell_number

__all__ = ["SETTLING_EXPONENTS", "SETTLING_COLUMNS", "settling_rows", "write_settling"]

SETTLING_EXPONENTS = ("zeta", "z", "kappa", "beta", "zeta_s")
SETTLING_COLUMNS = (
    "group",
    "exponent",
    "k_window_lo",
    "k_window_hi",
    "t_start",
    "t_ends",
    "values",
    "stat_errors",
    "shifts_in_stat",
    "settled_from",
    "verdict",
)


def _settled_from(ends, values, errors) -> tuple[float, str, list[float]]:
    """The first end from which every later shift is below its statistical error, the
    verdict, and each step's shift in units of the larger error of its two fits."""
    shifts = [math.nan]
    for i in range(1, len(ends)):
        tol = max(errors[i - 1], errors[i])
        d = values[i] - values[i - 1]
        shifts.append(d / tol if tol > 0 and math.isfinite(d) and math.isfinite(tol) else math.nan)
    if len(ends) < 2:
        return math.nan, "one window: nothing to compare", shifts
    if not math.isfinite(values[-1]):
        return math.nan, f"undetermined at the last end, {ends[-1]:g} s", shifts
    j = len(ends) - 1
    while j > 0 and math.isfinite(shifts[j]) and abs(shifts[j]) < 1:
        j -= 1
    if j == len(ends) - 1:
        step = shifts[-1]
        how = (
            f"the last step moves it by {abs(step):.1f} statistical errors"
            if math.isfinite(step)
            else "the last step has no statistical error"
        )
        return math.nan, f"still moving at {ends[-1]:g} s: {how}", shifts
    return ends[j], f"settled from {ends[j]:g} s (later shifts below 1 statistical error)", shifts


def settling_rows(group: str, scan: list[tuple[tuple, tuple | None, dict]]) -> list[dict]:
    """One row per exponent, k window and window start from a scan's (k_window, t_window,
    table row) triples; windows without a time window or a fit are left out."""
    series: dict[tuple, list[tuple[float, dict]]] = {}
    for k_window, t_window, row in scan:
        if t_window is None or row.get("status") == "failed":
            continue
        series.setdefault((tuple(k_window), float(t_window[0])), []).append(
            (float(t_window[1]), row)
        )
    rows = []
    for (k_window, start), fits in sorted(series.items()):
        fits.sort(key=lambda f: f[0])
        ends = [e for e, _ in fits]
        for name in SETTLING_EXPONENTS:
            values = [cell_number(r, name) for _, r in fits]
            errors = [cell_number(r, f"{name}_stat") for _, r in fits]
            settled, verdict, shifts = _settled_from(ends, values, errors)
            rows.append(
                {
                    "group": group,
                    "exponent": name,
                    "k_window_lo": k_window[0],
                    "k_window_hi": k_window[1],
                    "t_start": start,
                    "t_ends": ", ".join(f"{e:g}" for e in ends),
                    "values": ", ".join(f"{v:.3f}" if math.isfinite(v) else "-" for v in values),
                    "stat_errors": ", ".join(
                        f"{e:.2g}" if math.isfinite(e) else "-" for e in errors
                    ),
                    "shifts_in_stat": ", ".join(
                        f"{s:+.1f}" if math.isfinite(s) else "-" for s in shifts[1:]
                    ),
                    "settled_from": settled,
                    "verdict": verdict,
                }
            )
    return rows


def write_settling(path: Path, rows: list[dict]) -> list[Path]:
    """The settling table as .csv and .md (``path`` the .csv)."""
    path = Path(path)
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=SETTLING_COLUMNS, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if r[k] != r[k] else r[k]) for k in SETTLING_COLUMNS})
    write_text(path, buf.getvalue())
    md = [
        "Whether the exponents stop moving as the fit window's end moves out (each run "
        "used only while its front lives): the value at each end, each step's shift in "
        "units of the larger statistical error of its two fits, and the end from which "
        "every later shift is below 1.",
        "",
        "| group | exponent | dk window | t start [s] | ends [s] | values | shifts [stat] "
        "| verdict |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in rows:
        md.append(
            f"| {r['group']} | {r['exponent']} | {r['k_window_lo']:g}-{r['k_window_hi']:g} "
            f"| {r['t_start']:g} | {r['t_ends']} | {r['values']} | {r['shifts_in_stat']} "
            f"| {r['verdict']} |"
        )
    md_path = path.with_suffix(".md")
    write_text(md_path, "\n".join(md) + "\n")
    return [path, md_path]
