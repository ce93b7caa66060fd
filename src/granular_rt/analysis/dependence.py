"""The dependence table (docs/design.md, section 5): each group's exponents at each band under
the front and analysis cell (a row each, the nominal first), as .csv and .md. The band and
the cell define the observable, so their shifts are shown here and left out of the
exponents' errors (:mod:`.scaling`)."""

from __future__ import annotations

import csv
import io
import re
from pathlib import Path

from ..atomic import write_text
from ..errors import AnalysisError
from .results import ScalingResult
from .table import cell_text, format_value, result_row

__all__ = ["DEPENDENCE_COLUMNS", "dependence_rows", "write_dependence"]
DEPENDENCE_COLUMNS = (
    ["group", "choice", "setting"]
    + [
        f"{k}{s}"
        for k in ("zeta", "z", "gamma", "beta", "zeta_s", "kappa")
        for s in ("", "_stat", "_sys")
    ]
    + ["kappa_verdict", "t_window_lo", "t_window_hi", "n_runs", "reasons"]
)


def dependence_rows(group: str, r: ScalingResult) -> list[dict]:
    """The rows of a group's dependence table: the nominal fit and each of the same runs'
    fits with another band or cell (``ScalingResult.dependence``)."""
    out = []
    for choice, label, res in [("nominal", r.dependence_label, r)] + list(r.dependence):
        row = {k: v for k, v in result_row(group, res).items() if k in DEPENDENCE_COLUMNS}
        row.update(
            choice=choice,
            setting=label,
            kappa_verdict=res.kappa_x.verdict if res.kappa_x is not None else "",
        )
        out.append(row)
    return out


def write_dependence(path: Path, rows: list[dict]) -> list[Path]:
    """tables/dependence.{csv,md}: every group's exponents at each band and cell (a row
    each), the nominal first; the band and the cell are part of what is measured, so their
    shifts are shown here and left out of the exponents' errors."""
    path = Path(path)
    if path.suffix != ".csv":
        raise AnalysisError(f"{path}: a table is written as .csv (the .md goes beside it)")
    path.parent.mkdir(parents=True, exist_ok=True)
    order = {"nominal": 0}

    def numbers(setting: str) -> list[float]:  # "band 5 d, cell 1 d" -> [5, 1]
        return [float(v) for v in re.findall(r"[0-9.]+(?= d)", setting)]

    rows = sorted(
        ({k: format_value(v) for k, v in r.items()} for r in rows),
        key=lambda r: (r["group"], order.get(r["choice"], 1), r["choice"], numbers(r["setting"])),
    )
    buf = io.StringIO()
    w = csv.DictWriter(
        buf, fieldnames=DEPENDENCE_COLUMNS, lineterminator="\n", extrasaction="ignore"
    )
    w.writeheader()
    for r in rows:
        w.writerow({k: r.get(k, "") for k in DEPENDENCE_COLUMNS})
    write_text(path, buf.getvalue())
    head = ["group", "band, cell", "zeta", "z", "(1+2 zeta)/z", "beta", "zeta_s", "kappa(X)"]
    md = [
        "The exponents of each group with the band under the front and the analysis cell "
        "that define the observable (the nominal first): value +- statistical +- "
        "systematic, the systematic part from the k and t windows only, at the nominal's "
        "high-k cut. How they move with the band is a dependence of the measured quantity, "
        "not an error of it.",
        "",
        "| " + " | ".join(head) + " |",
        "|" + " --- |" * len(head),
    ]
    for r in rows:
        cells = [
            r["group"],
            r["setting"] + (" (nominal)" if r["choice"] == "nominal" else ""),
            cell_text(r, "zeta"),
            cell_text(r, "z"),
            cell_text(r, "gamma"),
            cell_text(r, "beta"),
            cell_text(r, "zeta_s"),
            r.get("kappa_verdict", ""),
        ]
        md.append("| " + " | ".join(cells) + " |")
    write_text(path.with_suffix(".md"), "\n".join(md) + "\n")
    return [path, path.with_suffix(".md")]
