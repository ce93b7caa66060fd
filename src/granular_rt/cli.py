"""The ``grt`` command (DESIGN section 6). Exit codes: 0 done, 2 bad input, 1 other failure.

Sub-commands so far:
  grt config CONFIG.yaml [--set section.key=value ...]   validate, print the effective config
  grt pack CONFIG.yaml [--set ...] -o PACK.npz           build the t = 0 pack (section 4)
  grt simulate CONFIG.yaml [--set ...] -o RUN_DIR [-q]   run the protocol, write fields.nc
  grt resume RUN_DIR [-q] [--t-end T]                    continue (or extend) a run
  grt info FILE.nc                                       what a file holds, its provenance
  grt plot snapshots RUN/fields.nc -o FIG.png [--times T ...]   solid-fraction maps
  grt plot sizes RUN1/fields.nc RUN2/fields.nc ... -o FIG.png [--times T ...]   side by side
  grt profiles RUN/fields.nc -o profiles.nc [--band D] [--threshold S] [--cell D]
  grt reduce RUN/fields.nc -o reduced.nc                 the field near the front, compact
  grt profiles-from-images DIR --grain-diameter M --pixel-size M --frame-rate HZ -o P.nc
  grt spectra P1.nc [P2.nc ...] -o spectra.nc [--periodic | --no-periodic]   replicates
  grt scaling S1.nc [S2.nc ...] [--group NAME] --table exponents.csv [--figure FIG.png]
      [--k-window LO HI] [--t-window T0 T1] [--systematic CHOICE S1' S2' ...]
      [--test-exponents ZETA Z [BETA] --test-name NAME]
  grt windows S1.nc [S2.nc ...] --table windows.csv --k-window LO HI [--k-window ...]
      [--t-window T0 T1 ...]                             exponents per fit window
  grt seeds S1.nc [S2.nc ...] --table seeds.csv [--k-window LO HI] [--t-window T0 T1]
                                                         each seed alone, their scatter
  grt fingers S1.nc [S2.nc ...] -o fingers.nc [--figure FIG.png]   size invariance in d
  grt table T1.csv [T2.csv ...] -o exponents.csv [--baseline GROUP --change GROUP=TEXT]
      [--reference NAME:zeta=V,z=V,beta=V]
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from .analysis import defaults
from .atomic import atomic_path
from .config import config_json, describe_config, load_config
from .errors import ConfigError, FileError, InputError
from .progress import settling_progress, work_bar

__all__ = ["main"]


def _load(args):
    return load_config(args.config, overrides=args.set or ())


def cmd_config(args) -> int:
    cfg = _load(args)
    print(json.dumps(json.loads(config_json(cfg)), indent=2) if args.json else describe_config(cfg))
    return 0


def cmd_pack(args) -> int:
    import numpy as np

    from .packing import prepare_pack

    cfg = _load(args)
    out = Path(args.output)
    if out.suffix != ".npz":
        raise ConfigError(f"-o {out}: the pack is written as .npz")
    t0 = time.perf_counter()
    with settling_progress(enabled=not args.quiet) as progress:
        dem, info = prepare_pack(cfg, progress=progress)
    out.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(out) as tmp:  # a finished file appears only when complete
        np.savez(
            tmp,
            pos=dem.pos,
            vel=dem.vel,
            omega=dem.omega,
            diameter=dem.diameter,
            config_json=config_json(cfg),
        )
    print(
        f"{info.n_grains} grains, solid fraction {info.solid_fraction:.3f}, k_n = "
        f"{info.k_n:.4g} N/m, dt = {info.dt:.4g} s (t_c = {info.contact_time:.4g} s), "
        f"settled in {info.settle_steps} steps, max overlap {info.max_overlap:.4f} d, "
        f"{time.perf_counter() - t0:.1f} s -> {out}"
    )
    return 0


def cmd_simulate(args) -> int:
    from .rundir import AlreadyComplete
    from .simulation import Simulation

    cfg = _load(args)  # every check before anything is written
    if not args.output.strip():
        raise ConfigError("-o '': give a run directory")
    _console_log(args.quiet)
    try:
        sim = Simulation.start(cfg, Path(args.output), progress=not args.quiet)
    except AlreadyComplete as done:
        print(
            f"grt simulate: {args.output} holds this run, complete; nothing to do", file=sys.stderr
        )
        print(done.fields)
        return 0
    return _run(sim, args)


def cmd_resume(args) -> int:
    from .simulation import Simulation

    _console_log(args.quiet)
    sim = Simulation.resume(Path(args.run_dir), t_end=args.t_end)
    return _run(sim, args)


def _run(sim, args) -> int:
    from .errors import RunError

    try:
        code = sim.run(progress=not args.quiet)
    except RunError as exc:
        print(f"grt {args.command}: run stopped: {exc}", file=sys.stderr)
        return 1
    if code == 0:
        print(f"{sim.files.fields}")
    else:
        print(
            f"grt {args.command}: interrupted at t = {sim.dem.time:.6g} s; checkpoint "
            f"written, continue with: grt resume {sim.run_dir}",
            file=sys.stderr,
        )
    return code


def _console_log(quiet: bool) -> None:
    import logging

    log = logging.getLogger("granular_rt.run")
    if not any(
        isinstance(h, logging.StreamHandler) and not isinstance(h, logging.FileHandler)
        for h in log.handlers
    ):
        h = logging.StreamHandler(sys.stderr)
        h.setFormatter(logging.Formatter("%(message)s"))
        h.addFilter(lambda record: not getattr(record, "file_only", False))
        h.setLevel(logging.WARNING if quiet else logging.INFO)
        log.addHandler(h)


def cmd_info(args) -> int:
    from .io import describe

    print(describe(Path(args.file)))
    return 0


def cmd_plot(args) -> int:
    from .plotting import plot_snapshots

    if args.kind == "snapshots":
        if len(args.file) != 1:
            raise FileError("plot snapshots: one fields.nc (plot sizes takes several)")
        out = plot_snapshots(Path(args.file[0]), Path(args.output), times=args.times, n=args.n)
        print(out)
    elif args.kind == "sizes":
        from .plotting.snapshots import plot_size_grid

        print(plot_size_grid([Path(f) for f in args.file], Path(args.output), args.times))
    return 0


def _complete_fields(path: Path, allow: bool):
    """A fields (or reduced) dataset, refused where it is marked incomplete (a run still
    going, or stopped) unless ``allow``."""
    from .io import open_input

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
    from .analysis.profiles import profiles_from_fields
    from .io import write_atomic

    fields = _complete_fields(Path(args.fields), args.allow_incomplete)
    out = profiles_from_fields(
        fields, band=args.band, threshold=args.threshold, name=str(args.fields), cell=args.cell
    )
    print(write_atomic(out, Path(args.output)))
    return 0


def cmd_reduce(args) -> int:
    from .analysis.reduced import encoding, reduce_fields
    from .io import write_atomic

    fields = _complete_fields(Path(args.fields), args.allow_incomplete)
    out = reduce_fields(fields, below=args.below, above=args.above, name=str(args.fields))
    path = write_atomic(out, Path(args.output), encoding(out))
    print(path)
    size, source = path.stat().st_size / 1e6, Path(args.fields).stat().st_size / 1e6
    print(f"{path}: {size:.2f} MB ({source:.1f} MB of fields)", file=sys.stderr)
    return 0


def cmd_profiles_from_images(args) -> int:
    from .analysis.images import profiles_from_images
    from .io import write_atomic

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
    from .analysis.spectra import spectra_dataset
    from .io import open_input, write_atomic

    profiles = [open_input(Path(p), "a profiles.nc") for p in args.profiles]
    out = spectra_dataset(profiles, names=[str(p) for p in args.profiles], periodic=args.periodic)
    print(write_atomic(out, Path(args.output)))
    return 0


def _open_group(paths, t_window):
    from .analysis.scaling import restrict_times
    from .io import open_input

    spectra = [open_input(Path(p), "a spectra.nc") for p in paths]
    return restrict_times(spectra, t_window, names=[str(p) for p in paths])


def _alternatives(args, n_files, t_window) -> dict:
    """--systematic CHOICE FILE ...: the same runs analysed otherwise, by choice."""
    out: dict = {}
    for item in args.systematic or []:
        choice, files = item[0], item[1:]
        if len(files) != n_files:
            raise FileError(
                f"--systematic {choice}: {len(files)} files for a group of "
                f"{n_files} (one per file of the group, in its order)"
            )
        out.setdefault(choice, []).append(_open_group(files, t_window))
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
    for n in res.notes:
        lines.append(f"  note: {n}")
    return "\n".join(lines)


def cmd_scaling(args) -> int:
    from .analysis.scaling import fit_group
    from .analysis.table import result_row, write_table

    if args.n_boot < 0:
        raise FileError(f"--n-boot {args.n_boot}: must be >= 0")
    spectra = _open_group(args.spectra, args.t_window)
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
            progress=bar.step if bar else None,
        )
    finally:
        if bar:
            bar.close()
    if args.table:
        for p in write_table(Path(args.table), result_row(group, res)):
            print(p)
    if args.figure:
        from .plotting.scaling import plot_scaling

        print(plot_scaling(spectra, res, Path(args.figure), group=group))
    print(_summary(group, res), file=sys.stderr)
    return 0


def cmd_windows(args) -> int:
    """One table row per (k window, t window): how the exponents move with the fit window."""
    from .analysis.scaling import fit_group
    from .analysis.spectra import AnalysisError
    from .analysis.table import result_row, write_rows

    if args.n_boot < 0:
        raise FileError(f"--n-boot {args.n_boot}: must be >= 0")
    names = [str(p) for p in args.spectra]
    group = args.group or Path(args.spectra[0]).stem
    rows = []
    for k_window in args.k_window:
        for t_window in args.t_window or [None]:
            label = f"{group} dk {k_window[0]:g}-{k_window[1]:g}" + (
                f" t {t_window[0]:g}-{t_window[1]:g} s" if t_window else ""
            )
            try:
                res = fit_group(
                    _open_group(args.spectra, t_window),
                    names=names,
                    n_boot=args.n_boot,
                    k_window=tuple(k_window),
                )
            except AnalysisError as exc:  # a window with no fit is a result too
                rows.append({"group": label, "status": "failed", "reasons": f"no fit: {exc}"})
                print(f"{label}: no fit: {exc}", file=sys.stderr)
                continue
            rows.append(result_row(label, res))
            print(_summary(label, res), file=sys.stderr)
    for p in write_rows(Path(args.table), rows):
        print(p)
    return 0


def cmd_seeds(args) -> int:
    """One table row per replicate (seed) fitted alone, and their scatter: how much a single
    run's exponents vary from seed to seed."""
    from .analysis.scaling import fit_group
    from .analysis.spectra import AnalysisError
    from .analysis.table import result_row, scatter_row, write_rows

    spectra = _open_group(args.spectra, args.t_window)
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


def cmd_fingers(args) -> int:
    from .analysis.fingers import invariance_spread, size_invariance
    from .io import open_input, write_atomic

    spectra = [open_input(Path(p), "a spectra.nc") for p in args.spectra]
    inv = size_invariance(spectra, names=[Path(p).stem for p in args.spectra])
    print(write_atomic(inv, Path(args.output)))
    if args.figure:
        from .plotting.fingers import plot_size_invariance

        print(plot_size_invariance(inv, Path(args.figure), group=args.group or ""))
    for name in ("front_rise_d", "wavelength_d"):
        spread = invariance_spread(inv[name].values)
        print(
            f"{name}: spread across sizes (max - min) / mean: median "
            f"{np.nanmedian(spread):.3f} over {spread.size} times",
            file=sys.stderr,
        )
    return 0


def _band_options(p) -> None:
    p.add_argument(
        "--band", type=float, default=defaults.BAND, help="band height under the front [d]"
    )
    p.add_argument(
        "--threshold",
        type=float,
        default=defaults.THRESHOLD,
        help="front: fraction of the pack's solid fraction (0..1)",
    )


def cmd_table(args) -> int:
    from .analysis.table import read_table, write_rows

    rows = []
    for p in args.tables:
        if not Path(p).exists():
            raise FileError(f"{p}: no such file")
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
    groups = [r["group"] for r in rows]
    if len(set(groups)) != len(groups):
        raise FileError(f"the tables repeat a group: {sorted(groups)}")
    if args.baseline:
        from .analysis.table import sensitivity_rows, write_sensitivity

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
        from .analysis.table import parse_reference

        try:
            reference = parse_reference(args.reference)
        except ValueError as exc:
            raise FileError(str(exc)) from None
    for p in write_rows(Path(args.output), rows, reference):
        print(p)
    return 0


class _Version(argparse.Action):
    """--version: the version and the commit (asked of git only when called)."""

    def __call__(self, parser, namespace, values, option_string=None):
        from . import __version__
        from .provenance import source_commit

        print(f"grt {__version__} (commit {source_commit()})")
        parser.exit()


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="grt", description="granular Rayleigh-Taylor toolkit")
    ap.add_argument(
        "--debug",
        action="store_true",
        help="show the traceback of an error (grt --debug COMMAND ...)",
    )
    ap.add_argument(
        "--version",
        action=_Version,
        nargs=0,
        help="the package's version and its source tree's commit",
    )
    sub = ap.add_subparsers(dest="command", required=True)
    for name, func, help_ in (
        ("config", cmd_config, "validate and print a configuration"),
        ("pack", cmd_pack, "build the initial pack (t = 0 state)"),
    ):
        p = sub.add_parser(name, help=help_)
        p.add_argument("config", help="YAML configuration file")
        p.add_argument(
            "--set",
            action="append",
            metavar="SECTION.KEY=VALUE",
            help="override a key (repeatable)",
        )
        p.set_defaults(func=func)
    sub.choices["config"].add_argument(
        "--json", action="store_true", help="print the effective configuration as JSON"
    )
    sub.choices["pack"].add_argument("-o", "--output", required=True, help="PACK.npz")
    sub.choices["pack"].add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p = sub.add_parser("simulate", help="run the experiment's protocol to t_end")
    p.add_argument("config", help="YAML configuration file")
    p.add_argument(
        "--set", action="append", metavar="SECTION.KEY=VALUE", help="override a key (repeatable)"
    )
    p.add_argument("-o", "--output", required=True, help="run directory")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar, warnings only")
    p.set_defaults(func=cmd_simulate)
    p = sub.add_parser("resume", help="continue a run from its last checkpoint")
    p.add_argument("run_dir", help="run directory")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar, warnings only")
    p.add_argument(
        "--t-end",
        type=float,
        metavar="T",
        help="a new end time [s], later than the run's present time: extends a "
        "finished run, or moves the end of an unfinished one",
    )
    p.set_defaults(func=cmd_resume)
    p = sub.add_parser("plot", help="figures: snapshots of a run, or of runs of several sizes")
    p.add_argument(
        "kind",
        choices=["snapshots", "sizes"],
        help="snapshots: one run at several times; sizes: several runs (one per "
        "grain size, columns) at the same --times (rows)",
    )
    p.add_argument("file", nargs="+", help="RUN_DIR/fields.nc (sizes: several)")
    p.add_argument("-o", "--output", required=True, help="FIG.png (or .pdf, .svg)")
    p.add_argument(
        "--times",
        type=float,
        nargs="+",
        metavar="T",
        help="times [s] of the panels (default: --n evenly spaced records)",
    )
    p.add_argument("--n", type=int, default=4, help="number of panels without --times")
    p.set_defaults(func=cmd_plot)
    p = sub.add_parser("profiles", help="density profiles under the detachment front")
    p.add_argument("fields", help="RUN_DIR/fields.nc, or its reduced.nc (grt reduce)")
    p.add_argument("-o", "--output", required=True, help="profiles.nc")
    _band_options(p)
    p.add_argument(
        "--cell",
        type=float,
        metavar="D",
        help="analysis cell [d]: a multiple of the field's cell (block means; "
        "default: the field's)",
    )
    p.add_argument(
        "--allow-incomplete",
        action="store_true",
        help="analyse a file marked incomplete (the output is marked so)",
    )
    p.set_defaults(func=cmd_profiles)
    p = sub.add_parser(
        "reduce",
        help="the solid fraction near the front, all records, "
        "compact: what re-analyses need (docs/analysis.md)",
    )
    p.add_argument("fields", help="RUN_DIR/fields.nc")
    p.add_argument("-o", "--output", required=True, help="reduced.nc")
    p.add_argument(
        "--below", type=float, default=25.0, metavar="D", help="rows kept under the front [d]"
    )
    p.add_argument(
        "--above", type=float, default=5.0, metavar="D", help="rows kept over the front [d]"
    )
    p.add_argument(
        "--allow-incomplete",
        action="store_true",
        help="reduce a file marked incomplete (the output is marked so)",
    )
    p.set_defaults(func=cmd_reduce)
    p = sub.add_parser("profiles-from-images", help="profiles from a grey-value image sequence")
    p.add_argument("directory", help="folder of PNG or TIFF images (sorted by name)")
    p.add_argument("--grain-diameter", type=float, required=True, help="d [m]")
    p.add_argument("--pixel-size", type=float, required=True, help="[m]")
    p.add_argument("--frame-rate", type=float, required=True, help="[Hz]")
    p.add_argument(
        "--cell-size",
        type=float,
        help="average pixels into cells of about this size [m] first (default: "
        "the grain diameter, as in the simulations' fields)",
    )
    p.add_argument("-o", "--output", required=True, help="profiles.nc")
    _band_options(p)
    p.set_defaults(func=cmd_profiles_from_images)
    p = sub.add_parser("spectra", help="power spectra of profiles, averaged over replicates")
    p.add_argument("profiles", nargs="+", help="profiles.nc files (replicates)")
    p.add_argument("-o", "--output", required=True, help="spectra.nc")
    p.add_argument(
        "--periodic",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="the profiles are periodic in x (no window) or not (Hann window); "
        "default: the files' periodic attribute",
    )
    p.set_defaults(func=cmd_spectra)
    p = sub.add_parser("scaling", help="Family-Vicsek exponents of a group of spectra")
    p.add_argument("spectra", nargs="+", help="spectra.nc files forming one group")
    p.add_argument("--group", help="the group's name in the table (default: first file)")
    p.add_argument("--table", help="exponents.csv (.md and .tex are written beside it)")
    p.add_argument("--figure", help="FIG.png: spectra and the master curve")
    p.add_argument(
        "--k-window",
        type=float,
        nargs=2,
        metavar=("DK_LO", "DK_HI"),
        help="zeta fit window in d k (default: automatic, 3 k_c .. the cut)",
    )
    p.add_argument(
        "--t-window",
        type=float,
        nargs=2,
        metavar=("T_LO", "T_HI"),
        help="use the times T_LO <= t <= T_HI [s] only (default: all)",
    )
    p.add_argument("--n-boot", type=int, default=defaults.N_BOOT, help="bootstrap resamples")
    p.add_argument(
        "--systematic",
        nargs="+",
        action="append",
        metavar=("CHOICE", "FILE"),
        help="the same runs analysed otherwise (say the band under the front): "
        "CHOICE then one spectra.nc per file of the group, in its order; "
        "repeatable; each choice's largest shift enters the systematic error",
    )
    p.add_argument(
        "--test-exponents",
        type=float,
        nargs="+",
        metavar="V",
        help="ZETA Z [BETA, default ZETA / Z]: are these exponents consistent with "
        "the group? (collapse test and verdict in the table)",
    )
    p.add_argument("--test-name", default="test", help="the tested exponents' name (e.g. paper)")
    p.set_defaults(func=cmd_scaling)
    p = sub.add_parser(
        "windows",
        help="Family-Vicsek exponents of a group over several fit windows (one table row each)",
    )
    p.add_argument("spectra", nargs="+", help="spectra.nc files forming one group")
    p.add_argument("--group", help="the group's name (default: first file)")
    p.add_argument("--table", required=True, help="windows.csv (.md and .tex beside it)")
    p.add_argument(
        "--k-window",
        type=float,
        nargs=2,
        action="append",
        required=True,
        metavar=("DK_LO", "DK_HI"),
        help="a zeta fit window in d k (repeatable)",
    )
    p.add_argument(
        "--t-window",
        type=float,
        nargs=2,
        action="append",
        metavar=("T_LO", "T_HI"),
        help="a time window [s] (repeatable; default: all times)",
    )
    p.add_argument("--n-boot", type=int, default=defaults.N_BOOT, help="bootstrap resamples")
    p.set_defaults(func=cmd_windows)
    p = sub.add_parser(
        "seeds",
        help="the exponents of each seed (replicate) alone, and their scatter from seed to seed",
    )
    p.add_argument("spectra", nargs="+", help="spectra.nc files forming one group")
    p.add_argument("--group", help="the group's name (default: first file)")
    p.add_argument("--table", required=True, help="seeds.csv (.md and .tex beside it)")
    p.add_argument(
        "--k-window",
        type=float,
        nargs=2,
        metavar=("DK_LO", "DK_HI"),
        help="the zeta slope's window in d k (default: automatic)",
    )
    p.add_argument(
        "--t-window",
        type=float,
        nargs=2,
        metavar=("T_LO", "T_HI"),
        help="use the times T_LO <= t <= T_HI [s] only (default: all)",
    )
    p.set_defaults(func=cmd_seeds)
    p = sub.add_parser(
        "fingers",
        help="front rise and finger wavelength in units of d, per grain size (size invariance)",
    )
    p.add_argument("spectra", nargs="+", help="spectra.nc files, one per grain size")
    p.add_argument("-o", "--output", required=True, help="size_invariance.nc")
    p.add_argument("--figure", help="FIG.png: both quantities versus time")
    p.add_argument("--group", help="a title for the figure")
    p.set_defaults(func=cmd_fingers)
    p = sub.add_parser("table", help="merge exponent tables (one row per group)")
    p.add_argument("tables", nargs="+", help="exponents .csv files")
    p.add_argument("-o", "--output", required=True, help="exponents.csv (.md, .tex beside it)")
    p.add_argument(
        "--baseline",
        metavar="GROUP",
        help="a sensitivity table instead: each group's shift of zeta, z and beta "
        "from this group's",
    )
    p.add_argument(
        "--change",
        action="append",
        metavar="GROUP=TEXT",
        help="with --baseline: what a group changes (repeatable)",
    )
    p.add_argument(
        "--reference",
        metavar="NAME:zeta=V,z=V,beta=V",
        help="published values to compare with: a row of them and a column of "
        "each group's shift from them in units of its errors (.md, .tex)",
    )
    p.set_defaults(func=cmd_table)
    p = sub.add_parser("info", help="what a NetCDF file holds, its provenance, completeness")
    p.add_argument("file", help="FILE.nc")
    p.set_defaults(func=cmd_info)
    return ap


def _environment_error(exc: OSError) -> str:
    """One line for a fault of the machine: the file and what the system said."""
    where = exc.filename if exc.filename is not None else ""
    return f"{where}: {exc.strerror or exc}" if where else str(exc.strerror or exc)


def main(argv=None) -> int:
    """Exit codes: 0 done, 2 bad input (one line: the key, the file, what is allowed),
    1 a fault of the machine (disk full, read-only, permission, memory: one line naming the
    file or resource) or a run stopped by a guard; ``--debug`` shows the traceback."""
    args = build_parser().parse_args(argv)
    from .io import allow_concurrent_access

    allow_concurrent_access()
    try:
        return args.func(args)
    except InputError as exc:
        if args.debug:
            raise
        print(f"grt {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"grt {args.command}: interrupted", file=sys.stderr)
        return 1
    except OSError as exc:
        if args.debug:
            raise
        print(f"grt {args.command}: error: {_environment_error(exc)}", file=sys.stderr)
        return 1
    except MemoryError:
        if args.debug:
            raise
        print(f"grt {args.command}: error: out of memory", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
