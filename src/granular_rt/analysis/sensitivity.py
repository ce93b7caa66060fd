"""The sensitivity table of a study (``grt table --baseline``): each variant's exponents and
their shift from the baseline, as .csv, .md and .tex."""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

from ..atomic import write_text
from .table import cell_number, error_text, format_value

__all__ = ["SENSITIVITY_COLUMNS", "sensitivity_rows", "write_sensitivity"]


SENSITIVITY_COLUMNS = [
    "group",
    "change",
    "zeta",
    "zeta_err",
    "d_zeta",
    "d_zeta_err",
    "z",
    "z_err",
    "d_z",
    "d_z_err",
    "beta",
    "beta_err",
    "d_beta",
    "d_beta_err",
    "n_runs",
]


def sensitivity_rows(rows: list[dict], baseline: str, changes: dict | None = None) -> list[dict]:
    """Rows with the shifts d_X = X - X_baseline of zeta, z and beta. The variants change the
    model (other runs), analysed alike: the shift's error is the statistical errors in
    quadrature (the systematic part, the same analysis choices on both, cancels to first
    order); the rows' own errors are their total errors. ``changes`` maps a group to a
    description of what it changes."""
    by_group = {r["group"]: r for r in rows}
    if baseline not in by_group:
        raise ValueError(f"baseline {baseline}: no such group among {sorted(by_group)}")
    base = by_group[baseline]
    changes = changes or {}
    out = []

    def total(r, key):
        errs = [
            e
            for e in (cell_number(r, f"{key}_stat"), cell_number(r, f"{key}_sys"))
            if math.isfinite(e)
        ]
        return math.hypot(*errs) if errs else math.nan

    for r in rows:
        row = {
            "group": r["group"],
            "n_runs": r.get("n_runs", ""),
            "change": "(baseline)" if r["group"] == baseline else changes.get(r["group"], ""),
        }
        for key in ("zeta", "z", "beta"):
            v, bv = cell_number(r, key), cell_number(base, key)
            row.update(
                {
                    key: v,
                    f"{key}_err": total(r, key),
                    f"d_{key}": v - bv,
                    f"d_{key}_err": math.hypot(
                        cell_number(r, f"{key}_stat"), cell_number(base, f"{key}_stat")
                    ),
                }
            )
        out.append(row)
    # the baseline first, then the variants in the order given
    return sorted(out, key=lambda r: r["group"] != baseline)


def write_sensitivity(path: Path, rows: list[dict]) -> list[Path]:
    """The sensitivity rows as .csv, .md and .tex side by side."""
    path = Path(path)
    if path.suffix != ".csv":
        raise ValueError(f"{path}: must end in .csv (the .md and .tex go beside it)")
    path.parent.mkdir(parents=True, exist_ok=True)
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=SENSITIVITY_COLUMNS, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: format_value(r.get(k, "")) for k in SENSITIVITY_COLUMNS})
    write_text(path, buf.getvalue())

    def pm(r, key):
        v, e = r[key], r[f"{key}_err"]
        if not math.isfinite(v):
            return "undetermined"
        sign = "+" if key.startswith("d_") else ""
        return f"{v:{sign}.3f} +- {error_text(e)}"

    md = [
        "Total errors on the exponents; statistical errors on the shifts.",
        "",
        "| group | change | zeta | d zeta | z | d z | beta | d beta | runs |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    tex = [
        r"\begin{tabular}{llcccccc}",
        r"\hline",
        r"group & change & $\zeta$ & $\Delta\zeta$ & $z$ & $\Delta z$ & $\beta$ & "
        r"$\Delta\beta$ \\",
        r"\hline",
    ]
    for r in rows:
        md.append(
            f"| {r['group']} | {r['change']} | {pm(r, 'zeta')} | {pm(r, 'd_zeta')} | "
            f"{pm(r, 'z')} | {pm(r, 'd_z')} | {pm(r, 'beta')} | {pm(r, 'd_beta')} | "
            f"{r['n_runs']} |"
        )
        cells = [
            pm(r, k).replace("+-", r"\pm") for k in ("zeta", "d_zeta", "z", "d_z", "beta", "d_beta")
        ]
        name = r["group"].replace("_", "\\_")
        change = str(r["change"]).replace("_", "\\_")
        tex.append(f"{name} & {change} & " + " & ".join(f"${c}$" for c in cells) + r" \\")
    tex += [r"\hline", r"\end{tabular}"]
    write_text(path.with_suffix(".md"), "\n".join(md) + "\n")
    write_text(path.with_suffix(".tex"), "\n".join(tex) + "\n")
    return [path, path.with_suffix(".md"), path.with_suffix(".tex")]
