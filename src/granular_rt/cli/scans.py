"""The scans of one group: grt windows (the exponents over several fit windows, and whether
they settle as the window's end moves out) and grt seeds (each seed fitted alone)."""

from __future__ import annotations

import sys
from pathlib import Path

from ..errors import FileError
from .analyze import _open_group, _summary

__all__ = ["cmd_windows", "cmd_seeds"]


def cmd_windows(args) -> int:
    """One table row per (k window, t window): how the exponents move with the fit window;
    beside it TABLE_settling.{csv,md}, whether they stop moving as its end moves out."""
    from ..analysis.scaling import fit_group
    from ..analysis.settling import settling_rows, write_settling
    from ..analysis.spectra import AnalysisError
    from ..analysis.table import result_row, write_rows

    names = [str(p) for p in args.spectra]
    group = args.group or Path(args.spectra[0]).stem
    rows, scan = [], []
    for k_window in args.k_window:
        for t_window in args.t_window or [None]:
            label = f"{group} dk {k_window[0]:g}-{k_window[1]:g}" + (
                f" t {t_window[0]:g}-{t_window[1]:g} s" if t_window else ""
            )
            try:
                res = fit_group(
                    _open_group(args.spectra, t_window, args.all_times),
                    names=names,
                    n_boot=args.n_boot,
                    k_window=tuple(k_window),
                )
            except AnalysisError as exc:  # a window with no fit is a result too
                rows.append({"group": label, "status": "failed", "reasons": f"no fit: {exc}"})
                print(f"{label}: no fit: {exc}", file=sys.stderr)
                continue
            rows.append(result_row(label, res))
            scan.append((k_window, t_window, rows[-1]))
            print(_summary(label, res), file=sys.stderr)
    table = Path(args.table)
    written = write_rows(table, rows)
    settling = table.with_name(f"{table.stem}_settling.csv")
    written += write_settling(settling, settling_rows(group, scan))
    for p in written:
        print(p)
    return 0


def cmd_seeds(args) -> int:
    """One table row per replicate (seed) fitted alone, and their scatter: how much a single
    run's exponents vary from seed to seed."""
    from ..analysis.scaling import fit_group
    from ..analysis.spectra import AnalysisError
    from ..analysis.table import result_row, scatter_row, write_rows

    spectra = _open_group(args.spectra, args.t_window, args.all_times)
    names = [str(p) for p in args.spectra]
    group = args.group or Path(args.spectra[0]).stem
    n = {ds.sizes["replicate"] for ds in spectra}
    if len(n) != 1:
        raise FileError(
            f"the files hold {sorted(n)} replicates: seeds are fitted alone only "
            "where every file has the same seeds"
        )
    window = tuple(args.k_window) if args.k_window else None
    rows = []
    for r in range(n.pop()):
        label = f"{group} seed {r}"
        try:
            res = fit_group(
                [ds.isel(replicate=[r]) for ds in spectra], names=names, n_boot=0, k_window=window
            )
        except AnalysisError as exc:
            rows.append({"group": label, "status": "failed", "reasons": f"no fit: {exc}"})
            continue
        rows.append(result_row(label, res))
        print(_summary(label, res), file=sys.stderr)
    rows.append(scatter_row(f"{group} seed to seed", rows))
    for p in write_rows(Path(args.table), rows):
        print(p)
    return 0
