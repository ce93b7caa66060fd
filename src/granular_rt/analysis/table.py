"""The exponent table (DESIGN section 5): one row per group, as .csv, .md and .tex side by
side. Writing a group replaces its row and keeps the others (each file atomically)."""

from __future__ import annotations

import csv
import io
import math
import os
from pathlib import Path

from .scaling import ScalingResult

__all__ = ["COLUMNS", "result_row", "write_table", "write_rows", "read_table", "parse_reference",
           "reference_shift"]

COLUMNS = ["group", "zeta", "zeta_err", "z", "z_err", "beta", "beta_err", "tau",
           "collapse_quality", "n_runs", "k_window", "t_window",
           "zeta_hdc", "zeta_hdc_err", "tau_err", "zeta_over_z", "n_boot"]


def _fmt(v) -> str:
    if isinstance(v, float):
        return "nan" if not math.isfinite(v) else f"{v:.6g}"
    return str(v)


def result_row(group: str, r: ScalingResult) -> dict:
    return {"group": group, "zeta": r.zeta, "zeta_err": r.zeta_err, "z": r.z,
            "z_err": r.z_err, "beta": r.beta, "beta_err": r.beta_err, "tau": r.tau,
            "collapse_quality": r.collapse_quality, "n_runs": r.n_runs,
            "k_window": r.k_window, "t_window": r.t_window, "zeta_hdc": r.zeta_hdc,
            "zeta_hdc_err": r.zeta_hdc_err, "tau_err": r.tau_err,
            "zeta_over_z": r.zeta / r.z, "n_boot": r.n_boot}


def read_table(path: Path) -> list[dict]:
    path = Path(path)
    if not path.exists():
        return []
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


def _atomic(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def _pm(row, key):
    v, e = row[key], row.get(f"{key}_err", "nan")
    return f"{float(v):.3f} +- {float(e):.3f}" if e not in ("nan", "") else f"{float(v):.3f}"


def write_table(path: Path, row: dict) -> list[Path]:
    """Put ``row`` into the table at ``path`` (.csv) and rewrite its .md and .tex."""
    rows = [r for r in read_table(path) if r["group"] != row["group"]]
    return write_rows(path, rows + [row])


def reference_shift(row: dict, reference: dict) -> str:
    """How far a row's zeta, z and beta lie from reference values, in units of the row's
    errors ("zeta +1.2 sigma, z -3.0 sigma, beta +0.4 sigma"; "n/a" where an error is missing)."""
    parts = []
    for key in ("zeta", "z", "beta"):
        if key not in reference:
            continue
        v = float(row[key])
        e = float(row.get(f"{key}_err", "nan") or "nan")
        shift = (v - float(reference[key])) / e if math.isfinite(e) and e > 0 else math.nan
        parts.append(f"{key} {shift:+.1f} sigma" if math.isfinite(shift) else f"{key} n/a")
    return ", ".join(parts)


def parse_reference(text: str) -> dict:
    """``NAME:zeta=0.75,z=1,beta=0.75`` -> {"name": NAME, "zeta": 0.75, ...}."""
    name, sep, values = text.partition(":")
    out: dict = {"name": name.strip()}
    if not sep or not out["name"]:
        raise ValueError(f"--reference {text!r}: expected NAME:zeta=V,z=V,beta=V")
    for item in values.split(","):
        key, eq, v = item.partition("=")
        key = key.strip()
        if not eq or key not in ("zeta", "z", "beta"):
            raise ValueError(f"--reference {text!r}: {item!r} is not one of zeta=V, z=V, "
                             f"beta=V")
        try:
            out[key] = float(v)
        except ValueError:
            raise ValueError(f"--reference {text!r}: {v!r} is not a number") from None
    if len(out) == 1:
        raise ValueError(f"--reference {text!r}: give at least one of zeta, z, beta")
    return out


def write_rows(path: Path, rows: list[dict], reference: dict | None = None) -> list[Path]:
    """Write the table of these rows (one per group) as .csv, .md and .tex. ``reference``
    ({"name": ..., "zeta": ..., "z": ..., "beta": ...}, e.g. the paper's values) adds a row
    with them and, in .md and .tex, a column with each group's shift from them in units of
    its errors (the .csv keeps its columns)."""
    path = Path(path)
    if path.suffix != ".csv":
        raise ValueError(f"--table {path}: must end in .csv (the .md and .tex go beside it)")
    path.parent.mkdir(parents=True, exist_ok=True)
    rows = sorted(({k: _fmt(v) for k, v in r.items()} for r in rows),
                  key=lambda r: r["group"])
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=COLUMNS, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: r.get(k, "") for k in COLUMNS})
    _atomic(path, buf.getvalue())
    ref = reference or {}
    ref_head = f" from {ref['name']} |" if ref else ""
    md = ["| group | zeta | z | beta | zeta / z | tau [s] | collapse quality | runs | k window "
          "| t window |" + ref_head,
          "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |" + (" --- |" if ref
                                                                          else "")]
    tex = [r"\begin{tabular}{lccccccc" + ("l" if ref else "") + "}", r"\hline",
           r"group & $\zeta$ & $z$ & $\beta$ & $\zeta/z$ & $\tau$ [s] & quality & runs"
           + (f" & from {ref['name']}" if ref else "") + r" \\",
           r"\hline"]
    for r in rows:
        shift = reference_shift(r, ref) if ref else ""
        md.append(f"| {r['group']} | {_pm(r, 'zeta')} | {_pm(r, 'z')} | {_pm(r, 'beta')} | "
                  f"{float(r['zeta_over_z']):.3f} | {float(r['tau']):.4g} | "
                  f"{float(r['collapse_quality']):.3g} | {r['n_runs']} | {r['k_window']} | "
                  f"{r['t_window']} |" + (f" {shift} |" if ref else ""))
        pm = {k: _pm(r, k).replace("+-", r"\pm") for k in ("zeta", "z", "beta")}
        name = r["group"].replace("_", "\\_")
        tex.append(f"{name} & ${pm['zeta']}$ & ${pm['z']}$ & "
                   f"${pm['beta']}$ & {float(r['zeta_over_z']):.3f} & "
                   f"{float(r['tau']):.3g} & {float(r['collapse_quality']):.3g} & "
                   f"{r['n_runs']}" + (f" & {shift}" if ref else "") + " \\\\")
    if ref:
        vals = {k: (f"{ref[k]:g}" if k in ref else "") for k in ("zeta", "z", "beta")}
        md.append(f"| {ref['name']} | {vals['zeta']} | {vals['z']} | {vals['beta']} | | | | "
                  f"| | | |")
        tex.append(f"{ref['name']} & {vals['zeta']} & {vals['z']} & {vals['beta']} & & & & "
                   f"& \\\\")
    tex += [r"\hline", r"\end{tabular}"]
    _atomic(path.with_suffix(".md"), "\n".join(md) + "\n")
    _atomic(path.with_suffix(".tex"), "\n".join(tex) + "\n")
    return [path, path.with_suffix(".md"), path.with_suffix(".tex")]


# -- the sensitivity table: each variant's exponents and their shift from a baseline ----------

SENSITIVITY_COLUMNS = ["group", "change", "zeta", "zeta_err", "d_zeta", "d_zeta_err", "z",
                       "z_err", "d_z", "d_z_err", "beta", "beta_err", "d_beta", "d_beta_err",
                       "n_runs"]


def sensitivity_rows(rows: list[dict], baseline: str, changes: dict | None = None
                     ) -> list[dict]:
    """Rows with the shifts d_X = X - X_baseline of zeta, z and beta and their errors
    sqrt(err^2 + err_baseline^2) (independent runs; for a re-analysis of the baseline's own
    runs the two are correlated and this error is an upper bound). ``changes`` maps a group
    to a description of what it changes."""
    by_group = {r["group"]: r for r in rows}
    if baseline not in by_group:
        raise ValueError(f"--baseline {baseline}: no such group among {sorted(by_group)}")
    base = by_group[baseline]
    changes = changes or {}
    out = []
    for r in rows:
        row = {"group": r["group"], "n_runs": r.get("n_runs", ""),
               "change": "(baseline)" if r["group"] == baseline else
               changes.get(r["group"], "")}
        for key in ("zeta", "z", "beta"):
            v, e = float(r[key]), float(r.get(f"{key}_err", "nan") or "nan")
            bv, be = float(base[key]), float(base.get(f"{key}_err", "nan") or "nan")
            row.update({key: v, f"{key}_err": e, f"d_{key}": v - bv,
                        f"d_{key}_err": math.hypot(e, be)})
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
        w.writerow({k: _fmt(r.get(k, "")) for k in SENSITIVITY_COLUMNS})
    _atomic(path, buf.getvalue())

    def pm(r, key):
        return f"{r[key]:+.3f} +- {r[f'{key}_err']:.3f}" if key.startswith("d_") else \
            f"{r[key]:.3f} +- {r[f'{key}_err']:.3f}"

    md = ["| group | change | zeta | d zeta | z | d z | beta | d beta | runs |",
          "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    tex = [r"\begin{tabular}{llcccccc}", r"\hline",
           r"group & change & $\zeta$ & $\Delta\zeta$ & $z$ & $\Delta z$ & $\beta$ & "
           r"$\Delta\beta$ \\", r"\hline"]
    for r in rows:
        md.append(f"| {r['group']} | {r['change']} | {pm(r, 'zeta')} | {pm(r, 'd_zeta')} | "
                  f"{pm(r, 'z')} | {pm(r, 'd_z')} | {pm(r, 'beta')} | {pm(r, 'd_beta')} | "
                  f"{r['n_runs']} |")
        cells = [pm(r, k).replace("+-", r"\pm") for k in ("zeta", "d_zeta", "z", "d_z",
                                                          "beta", "d_beta")]
        name = r["group"].replace("_", "\\_")
        change = str(r["change"]).replace("_", "\\_")
        tex.append(f"{name} & {change} & " + " & ".join(f"${c}$" for c in cells) + r" \\")
    tex += [r"\hline", r"\end{tabular}"]
    _atomic(path.with_suffix(".md"), "\n".join(md) + "\n")
    _atomic(path.with_suffix(".tex"), "\n".join(tex) + "\n")
    return [path, path.with_suffix(".md"), path.with_suffix(".tex")]
