"""The exponent table (docs/design.md, section 5): one row per group, as .csv, .md and .tex side by
side. Writing a group replaces its row and keeps the others (each file atomically).

Every exponent is a value with its statistical and systematic error (columns X, X_stat,
X_sys), or nan with the reason in ``reasons``; windows are numbers (X_lo, X_hi), never text
to parse back. A group fitted with a test of given exponents (``grt scaling
--test-exponents``) carries the test's result and its verdict.
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

import numpy as np

from ..atomic import write_text
from ..errors import AnalysisError
from .results import ScalingResult, error_text

__all__ = [
    "COLUMNS",
    "result_row",
    "scatter_row",
    "write_table",
    "write_rows",
    "read_table",
    "parse_reference",
    "reference_shift",
]

_MEASURED = ("zeta", "z", "gamma", "beta", "tau", "zeta_s", "kappa", "zeta_hdc")
COLUMNS = (
    ["group", "status"]
    + [f"{k}{s}" for k in _MEASURED for s in ("", "_stat", "_sys")]
    + [
        "zeta_lo",
        "zeta_hi",
        "z_lo",
        "z_hi",
        "gamma_lo",
        "gamma_hi",
        "plateau",
        "plateau_decades",
        "plateau_x_lo",
        "plateau_x_hi",
        "collapse_quality",
        "coverage",
        "n_runs",
        "n_boot",
        "k_window_lo",
        "k_window_hi",
        "k_range_lo",
        "k_range_hi",
        "t_window_lo",
        "t_window_hi",
        "beta_t_lo",
        "beta_t_hi",
        "test_name",
        "test_zeta",
        "test_z",
        "test_beta",
        "test_quality",
        "test_p_collapse",
        "test_rejected",
        "test_chi2",
        "test_dof",
        "test_p_total",
        "verdict",
        "kappa_verdict",
        "kappa_reason",
        "kappa_x",
        "runs_by_time",
        "reasons",
        "systematics",
    ]
)


def format_value(v) -> str:
    """A table cell's text: floats to 6 digits, nan as "nan"."""
    if isinstance(v, float):
        return "nan" if not math.isfinite(v) else f"{v:.6g}"
    return str(v)


def cell_number(row: dict, key: str) -> float:
    """A row's cell as a number: nan where it is empty, missing or not a number."""
    try:
        return float(row.get(key, "nan") or "nan")
    except ValueError:
        return math.nan


def result_row(group: str, r: ScalingResult) -> dict:
    """The table row of a group's result."""
    row = {"group": group, "status": r.status}
    for key in _MEASURED:
        e = r.exponent(key)
        row[key] = e.value if e.determined else math.nan
        row[f"{key}_stat"] = e.stat if e.determined else math.nan
        row[f"{key}_sys"] = e.sys if e.determined else math.nan
    row.update(
        {
            "zeta_lo": r.zeta.interval[0],
            "zeta_hi": r.zeta.interval[1],
            "z_lo": r.z.interval[0],
            "z_hi": r.z.interval[1],
            "gamma_lo": r.gamma.interval[0],
            "gamma_hi": r.gamma.interval[1],
            "plateau": r.plateau.value,
            "plateau_decades": r.plateau.decades,
            "plateau_x_lo": r.plateau.x_lo,
            "plateau_x_hi": r.plateau.x_hi,
            "collapse_quality": r.collapse_quality,
            "coverage": r.coverage,
            "n_runs": r.n_runs,
            "n_boot": r.n_boot,
            "k_window_lo": r.k_window[0],
            "k_window_hi": r.k_window[1],
            "k_range_lo": r.k_range[0],
            "k_range_hi": r.k_range[1],
            "t_window_lo": r.t_window[0],
            "t_window_hi": r.t_window[1],
            "beta_t_lo": r.beta_window[0],
            "beta_t_hi": r.beta_window[1],
            "reasons": r.reasons(),
            "systematics": systematics_text(r),
            "runs_by_time": r.coverage_runs,
            "kappa_verdict": r.kappa_x.verdict if r.kappa_x is not None else "",
            "kappa_reason": r.kappa_x.reason if r.kappa_x is not None else "",
            "kappa_x": r.kappa_x.text() if r.kappa_x is not None else "",
        }
    )
    if r.tests:
        t = next(iter(r.tests.values()))
        row.update(
            {
                "test_name": t.name,
                "test_zeta": t.zeta,
                "test_z": t.z,
                "test_beta": t.beta,
                "test_quality": t.quality,
                "test_p_collapse": t.p_collapse,
                "test_rejected": t.rejected,
                "test_chi2": t.chi2,
                "test_dof": t.dof,
                "test_p_total": t.p_total,
                "verdict": t.verdict,
            }
        )
    return row


def systematics_text(r: ScalingResult) -> str:
    """The systematic error budget: per determined exponent, the largest shift each choice
    gave ("zeta: k range 0.12, t window 0.2; z: ..."), two significant digits."""
    parts = []
    for key in ("zeta", "z", "gamma", "beta", "zeta_s", "kappa"):
        e = r.exponent(key)
        if e.determined and e.sys_parts:
            shifts = ", ".join(f"{c} {v:.2g}" for c, v in e.sys_parts.items())
            parts.append(f"{key}: {shifts}")
    return "; ".join(parts)


def scatter_row(group: str, rows: list[dict]) -> dict:
    """The mean of rows' exponents (seeds fitted alone) with, as their statistical error,
    the standard deviation over the rows that determine each (the scatter of one run);
    no systematic part."""
    out = {"group": group, "status": "scatter", "n_runs": len(rows)}
    notes = []
    for key in _MEASURED:
        v = np.array([cell_number(r, key) for r in rows], float)
        v = v[np.isfinite(v)]
        out[key] = float(v.mean()) if v.size else math.nan
        out[f"{key}_stat"] = float(v.std(ddof=1)) if v.size > 1 else math.nan
        out[f"{key}_sys"] = math.nan
        if v.size < len(rows):
            notes.append(f"{key}: {v.size} of {len(rows)} seeds determine it")
    out["reasons"] = "; ".join(["standard deviation over the seeds as the error"] + notes)
    return out


def read_table(path: Path) -> list[dict]:
    path = Path(path)
    if not path.exists():
        return []
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


def cell_text(row: dict, key: str) -> str:
    """ "v +- stat +- sys" (errors to two digits, n/a where unknown), or "undetermined"."""
    v = cell_number(row, key)
    if not math.isfinite(v):
        return "undetermined"
    return f"{v:.3f}" + "".join(
        f" +- {error_text(cell_number(row, f'{key}_{s}'))}" for s in ("stat", "sys")
    )


def _range(row, lo, hi, digits=3) -> str:
    a, b = cell_number(row, lo), cell_number(row, hi)
    return f"[{a:.{digits}g}, {b:.{digits}g}]" if math.isfinite(a) and math.isfinite(b) else ""


def write_table(path: Path, row: dict) -> list[Path]:
    """Put ``row`` into the table at ``path`` (.csv) and rewrite its .md and .tex."""
    rows = [r for r in read_table(path) if r["group"] != row["group"]]
    return write_rows(path, rows + [row])


def reference_shift(row: dict, reference: dict) -> str:
    """How far a row's zeta, z and beta lie from reference values, in units of the row's total
    errors ("zeta +1.2 sigma, z -3.0 sigma, beta +0.4 sigma"; "n/a" where undetermined)."""
    parts = []
    for key in ("zeta", "z", "beta"):
        if key not in reference:
            continue
        v = cell_number(row, key)
        errs = [
            e
            for e in (cell_number(row, f"{key}_stat"), cell_number(row, f"{key}_sys"))
            if math.isfinite(e)
        ]
        e = math.hypot(*errs) if errs else math.nan
        shift = (v - float(reference[key])) / e if math.isfinite(v) and e > 0 else math.nan
        parts.append(f"{key} {shift:+.1f} sigma" if math.isfinite(shift) else f"{key} n/a")
    return ", ".join(parts)


def parse_reference(text: str) -> dict:
    """``NAME:zeta=0.75,z=1,beta=0.75`` -> {"name": NAME, "zeta": 0.75, ...}."""
    name, sep, values = text.partition(":")
    out: dict = {"name": name.strip()}
    if not sep or not out["name"]:
        raise ValueError(f"reference {text!r}: expected NAME:zeta=V,z=V,beta=V")
    for item in values.split(","):
        key, eq, v = item.partition("=")
        key = key.strip()
        if not eq or key not in ("zeta", "z", "beta"):
            raise ValueError(f"reference {text!r}: {item!r} is not one of zeta=V, z=V, beta=V")
        try:
            out[key] = float(v)
        except ValueError:
            raise ValueError(f"reference {text!r}: {v!r} is not a number") from None
    if len(out) == 1:
        raise ValueError(f"reference {text!r}: give at least one of zeta, z, beta")
    return out


def _verdict(row: dict) -> str:
    v = row.get("verdict", "")
    p = cell_number(row, "test_p_collapse")
    if v and math.isfinite(p):
        v += f"; collapse p = {p:.2g}"
    return v


def write_rows(path: Path, rows: list[dict], reference: dict | None = None) -> list[Path]:
    """Write the table of these rows (one per group) as .csv, .md and .tex. ``reference``
    ({"name": ..., "zeta": ..., "z": ..., "beta": ...}, e.g. the paper's values) adds a row
    with them and, in .md and .tex, a column with each group's shift from them in units of
    its total errors (the .csv keeps its columns)."""
    path = Path(path)
    if path.suffix != ".csv":
        raise AnalysisError(f"{path}: a table is written as .csv (the .md and .tex go beside it)")
    path.parent.mkdir(parents=True, exist_ok=True)
    rows = sorted(
        ({k: format_value(v) for k, v in r.items()} for r in rows), key=lambda r: r["group"]
    )
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=COLUMNS, lineterminator="\n", extrasaction="ignore")
    w.writeheader()
    for r in rows:
        w.writerow({k: r.get(k, "") for k in COLUMNS})
    write_text(path, buf.getvalue())
    ref = reference or {}
    tested = any(r.get("verdict") for r in rows)
    head = [
        "group",
        "zeta",
        "z",
        "(1+2 zeta)/z",
        "beta",
        "zeta_s",
        "kappa",
        "tau [s]",
        "plateau of zeta",
        "quality",
        "runs",
        "t window [s]",
    ]
    if ref:
        head.append(f"from {ref['name']}")
    if tested:
        head.append("test of " + next(r["test_name"] for r in rows if r.get("verdict")))
    head.append("notes")
    md = [
        "Exponents: value +- statistical +- systematic error; undetermined ones with the "
        "reason in the notes.",
        "",
        "| " + " | ".join(head) + " |",
        "|" + " --- |" * len(head),
    ]
    tex = [
        r"\begin{tabular}{l" + "c" * (len(head) - 2) + "}",
        r"\hline",
        " & ".join(
            h.replace("zeta", r"$\zeta$").replace("beta", r"$\beta$").replace("tau", r"$\tau$")
            for h in head[:-1]
        )
        + r" \\",
        r"\hline",
    ]
    for r in rows:
        plateau = (
            f"{cell_number(r, 'plateau'):.3f} over {cell_number(r, 'plateau_decades'):.2g} dec."
            if math.isfinite(cell_number(r, "plateau"))
            else "none"
        )
        tau = cell_number(r, "tau")
        cells = [
            r["group"],
            cell_text(r, "zeta"),
            cell_text(r, "z"),
            cell_text(r, "gamma"),
            cell_text(r, "beta"),
            cell_text(r, "zeta_s"),
            cell_text(r, "kappa"),
            f"{tau:.3g}" if math.isfinite(tau) else "undetermined",
            plateau,
            f"{cell_number(r, 'collapse_quality'):.3g}",
            r.get("n_runs", ""),
            _range(r, "t_window_lo", "t_window_hi"),
        ]
        if ref:
            cells.append(reference_shift(r, ref))
        if tested:
            cells.append(_verdict(r))
        md.append("| " + " | ".join(cells + [r.get("reasons", "")]) + " |")
        tex.append(
            " & ".join(c.replace("_", r"\_").replace("+-", r"$\pm$") for c in cells) + r" \\"
        )
    if ref:
        vals = {k: (f"{ref[k]:g}" if k in ref else "") for k in ("zeta", "z", "beta")}
        vals["gamma"] = (
            f"{(1 + 2 * ref['zeta']) / ref['z']:g}" if "zeta" in ref and "z" in ref else ""
        )
        cells = [
            ref["name"],
            vals["zeta"],
            vals["z"],
            vals["gamma"],
            vals["beta"],
            vals["zeta"],
            "0",
        ]
        blank = [""] * (len(head) - len(cells))
        md.append("| " + " | ".join(cells + blank) + " |")
        tex.append(" & ".join(cells + blank[:-1]) + r" \\")
    tex += [r"\hline", r"\end{tabular}"]
    write_text(path.with_suffix(".md"), "\n".join(md) + "\n")
    write_text(path.with_suffix(".tex"), "\n".join(tex) + "\n")
    return [path, path.with_suffix(".md"), path.with_suffix(".tex")]
