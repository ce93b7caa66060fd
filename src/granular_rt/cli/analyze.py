"""The commands of the analysis: profiles, reduce, profiles-from-images, spectra, scaling,
fingers, fronts, table (windows and seeds: cli/scans.py)."""

from __future__ import annotations

import csv
import math
import sys
from pathlib import Path

import numpy as np

from ..errors import FileError
from ..inputfile import check_input_file
from ..progress import work_bar

#: the largest exponent table read [bytes] (a sweep's is a few kB)
TABLE_MAX_BYTES = 16 << 20

__all__ = [
    "cmd_profiles",
    "cmd_reduce",
    "cmd_profiles_from_images",
    "cmd_spectra",
    "cmd_scaling",
    "cmd_fingers",
    "cmd_fronts",
    "cmd_table",
]


def _complete_fields(path: Path, allow: bool):
    """A fields (or reduced) dataset, refused where it is marked incomplete (a run still
    going, or stopped) unless ``allow``."""
    from ..io import open_input

    fields = open_input(path, "a fields.nc of grt simulate or a reduced.nc")
    if int(fields.attrs.get("complete", 1)) != 1:
        if not allow:
            raise FileError(
                f"{path}: marked incomplete (complete = 0: a run still going, "
                "or stopped before its end); --allow-incomplete analyses what it "
                "holds, and marks the output incomplete"
            )
        fields.attrs["complete"] = 0
    return fields


def cmd_profiles(args) -> int:
    from ..analysis.profiles import profiles_from_fields
    from ..io import write_atomic

    fields = _complete_fields(Path(args.fields), args.allow_incomplete)
    out = profiles_from_fields(
        fields, band=args.band, threshold=args.threshold, name=str(args.fields), cell=args.cell
    )
    print(write_atomic(out, Path(args.output)))
    return 0


def cmd_reduce(args) -> int:
    from ..analysis.reduced import encoding, reduce_fields
    from ..io import write_atomic

    fields = _complete_fields(Path(args.fields), args.allow_incomplete)
    out = reduce_fields(fields, below=args.below, above=args.above, name=str(args.fields))
    path = write_atomic(out, Path(args.output), encoding(out))
    print(path)
    size, source = path.stat().st_size / 1e6, Path(args.fields).stat().st_size / 1e6
    print(f"{path}: {size:.2f} MB ({source:.1f} MB of fields)", file=sys.stderr)
    return 0


def cmd_profiles_from_images(args) -> int:
    from ..analysis.images import profiles_from_images
    from ..io import write_atomic

    out = profiles_from_images(
        Path(args.directory),
        grain_diameter=args.grain_diameter,
        pixel_size=args.pixel_size,
        frame_rate=args.frame_rate,
        band=args.band,
        threshold=args.threshold,
        cell_size=args.cell_size,
    )
    print(write_atomic(out, Path(args.output)))
    return 0


def cmd_spectra(args) -> int:
    from ..analysis.spectra import spectra_dataset
    from ..io import open_input, write_atomic

    profiles = [open_input(Path(p), "a profiles.nc") for p in args.profiles]
    out = spectra_dataset(
        profiles,
        names=[str(p) for p in args.profiles],
        periodic=args.periodic,
        living=not args.all_times,
    )
    print(write_atomic(out, Path(args.output)))
    return 0


def _open_group(paths, t_window, all_times=False):
    from ..analysis.binning import check_spectra
    from ..analysis.times import every_time, restrict_times
    from ..io import open_input

    spectra = [open_input(Path(p), "a spectra.nc") for p in paths]
    for ds, p in zip(spectra, paths, strict=True):
        check_spectra(ds, str(p))
    spectra = restrict_times(spectra, t_window, names=[str(p) for p in paths])
    return every_time(spectra) if all_times else spectra


def _alternatives(args, n_files, t_window, option="systematic") -> dict:
    """--systematic (or --dependence) CHOICE FILE ...: the same runs analysed otherwise,
    by choice."""
    out: dict = {}
    for item in getattr(args, option) or []:
        choice, files = item[0], item[1:]
        if len(files) != n_files:
            raise FileError(
                f"--{option} {choice}: {len(files)} files for a group of "
                f"{n_files} (one per file of the group, in its order)"
            )
        out.setdefault(choice, []).append(_open_group(files, t_window, args.all_times))
    return out


def _references(args) -> dict:
    if not args.test_exponents:
        return {}
    v = args.test_exponents
    if len(v) not in (2, 3):
        raise FileError(f"--test-exponents: ZETA Z [BETA], got {len(v)} numbers")
    return {args.test_name: (v[0], v[1], v[2] if len(v) == 3 else v[0] / v[1])}


def _summary(group, res) -> str:
    lines = [
        f"{group}: "
        + "; ".join(
            f"{k} = {res.exponent(k).text()}" for k in ("zeta", "z", "gamma", "beta", "tau")
        )
    ]
    lines.append(
        f"  collapse quality {res.collapse_quality:.3g} (coverage "
        f"{res.coverage:.2f}); zeta_s = {res.zeta_s.text()}; kappa = "
        f"{res.kappa.text()}; zeta_hdc = {res.zeta_hdc.text()}"
    )
    p = res.plateau
    lines.append(
        f"  plateau: {p.value:.3f} over {p.decades:.2g} decade (X in [{p.x_lo:.3g}, {p.x_hi:.3g}])"
        if p.found
        else f"  plateau: {p.reason}"
    )
    for key in ("zeta", "z", "gamma", "beta", "zeta_s", "kappa"):
        e = res.exponent(key)
        if e.sys_parts:
            lines.append(
                f"  {key} systematic parts: "
                + ", ".join(f"{c} {v:.3g}" for c, v in e.sys_parts.items())
            )
    for t in res.tests.values():
        collapse = (
            f"collapse p = {t.p_collapse:.3g}, rejected by {t.rejected:.0%} of the resamples"
            if math.isfinite(t.rejected)
            else "collapse test n/a"
        )
        lines.append(
            f"  test {t.name} (zeta {t.zeta:g}, z {t.z:g}, beta {t.beta:.3g}): "
            f"quality {t.quality:.3g} against {t.quality_best:.3g} at the best; "
            f"{collapse}; with total errors {t.verdict}"
        )
    if res.coverage_runs:
        lines.append(f"  living fronts: {res.coverage_runs}")
    if res.kappa_x is not None:
        lines.append(f"  kappa(X): {res.kappa_x.text() or 'no band'}")
        lines.append(f"  kappa(X) verdict: {res.kappa_x.verdict} ({res.kappa_x.reason})")
    for choice, label, other in res.dependence:
        lines.append(
            f"  with {label} ({choice}): "
            + "; ".join(f"{k} = {other.exponent(k).text()}" for k in ("zeta", "z", "beta"))
        )
    for n in res.notes:
        lines.append(f"  note: {n}")
    return "\n".join(lines)


def cmd_scaling(args) -> int:
    from ..analysis.scaling import fit_group
    from ..analysis.table import result_row, write_table

    spectra = _open_group(args.spectra, args.t_window, args.all_times)
    group = args.group or Path(args.spectra[0]).stem
    window = tuple(args.k_window) if args.k_window else None
    bar = work_bar("resamples and variants")
    try:
        res = fit_group(
            spectra,
            names=[str(p) for p in args.spectra],
            n_boot=args.n_boot,
            k_window=window,
            references=_references(args),
            alternatives=_alternatives(args, len(spectra), args.t_window),
            dependences=_alternatives(args, len(spectra), args.t_window, "dependence"),
            progress=bar.step if bar else None,
        )
    finally:
        if bar:
            bar.close()
    if args.table:
        for p in write_table(Path(args.table), result_row(group, res)):
            print(p)
    if args.dependence_table:
        from ..analysis.dependence import dependence_rows, write_dependence

        for p in write_dependence(Path(args.dependence_table), dependence_rows(group, res)):
            print(p)
    if args.figure:
        from ..plotting.scaling import plot_scaling

        print(plot_scaling(spectra, res, Path(args.figure), group=group))
    print(_summary(group, res), file=sys.stderr)
    return 0


def cmd_fingers(args) -> int:
    from ..analysis.binning import check_spectra
    from ..analysis.fingers import invariance_spread, size_invariance
    from ..io import open_input, write_atomic

    spectra = [open_input(Path(p), "a spectra.nc") for p in args.spectra]
    for ds, p in zip(spectra, args.spectra, strict=True):
        check_spectra(ds, str(p))
    inv = size_invariance(spectra, names=[Path(p).stem for p in args.spectra])
    print(write_atomic(inv, Path(args.output)))
    if args.figure:
        from ..plotting.fingers import plot_size_invariance

        print(plot_size_invariance(inv, Path(args.figure), group=args.group or ""))
    for name in ("front_rise_d", "wavelength_d"):
        spread = invariance_spread(inv[name].values)
        print(
            f"{name}: spread across sizes (max - min) / mean: median "
            f"{np.nanmedian(spread):.3f} over {spread.size} times",
            file=sys.stderr,
        )
    return 0


def cmd_fronts(args) -> int:
    from ..analysis.lifetime import lifetime_row, write_lifetimes
    from ..analysis.spectra import check_profiles
    from ..io import open_input

    rows = []
    for p in args.profiles:
        profiles = open_input(Path(p), "a profiles.nc")
        check_profiles(profiles, str(p))
        rows.append(lifetime_row(profiles, Path(p).stem, args.fall, args.jump))
    for p in write_lifetimes(Path(args.output), rows, args.fall, args.jump):
        print(p)
    return 0


def cmd_table(args) -> int:
    from ..analysis.table import read_table, write_rows

    rows = []
    for p in args.tables:
        check_input_file(p, "an exponent table (.csv)", TABLE_MAX_BYTES)
        try:
            got = read_table(Path(p))
        except (UnicodeDecodeError, csv.Error) as exc:
            raise FileError(f"{p}: not a CSV table ({exc})") from None
        if not got or any(not r.get("group") for r in got):
            raise FileError(
                f"{p}: not an exponent table of grt scaling (no 'group' column, "
                "or rows without one)"
            )
        rows += got
    if args.dependence:
        from ..analysis.dependence import DEPENDENCE_COLUMNS, write_dependence

        if any(set(r) != set(DEPENDENCE_COLUMNS) for r in rows):
            raise FileError("not dependence tables of grt scaling --dependence-table")
        keys = [(r["group"], r["setting"]) for r in rows]
        if len(set(keys)) != len(keys):
            raise FileError(f"the tables repeat a group's setting: {sorted(keys)}")
        for p in write_dependence(Path(args.output), rows):
            print(p)
        return 0
    groups = [r["group"] for r in rows]
    if len(set(groups)) != len(groups):
        raise FileError(f"the tables repeat a group: {sorted(groups)}")
    if args.baseline:
        from ..analysis.sensitivity import sensitivity_rows, write_sensitivity

        changes = {}
        for item in args.change or []:
            group, sep, text = item.partition("=")
            if not sep:
                raise FileError(f"--change {item!r}: expected GROUP=TEXT")
            changes[group] = text
        try:
            table = sensitivity_rows(rows, args.baseline, changes)
        except ValueError as exc:
            raise FileError(str(exc)) from None
        for p in write_sensitivity(Path(args.output), table):
            print(p)
        return 0
    reference = None
    if args.reference:
        from ..analysis.table import parse_reference

        try:
            reference = parse_reference(args.reference)
        except ValueError as exc:
            raise FileError(str(exc)) from None
    for p in write_rows(Path(args.output), rows, reference):
        print(p)
    return 0
