"""The ``grt`` command line: every sub-command, its options and its function."""

from __future__ import annotations

import argparse

from ..analysis.options import OPTIONS, AnalysisOptions

__all__ = ["build_parser", "reference_markdown"]

from .analyze import (
    cmd_fingers,
    cmd_fronts,
    cmd_profiles,
    cmd_profiles_from_images,
    cmd_reduce,
    cmd_scaling,
    cmd_spectra,
    cmd_table,
)
from .arguments import (
    MAX_N_BOOT,
    MAX_PANELS,
    OneLineParser,
    Version,
    band_options,
    count,
    finite,
    window_options,
)
from .run import (
    cmd_adopt,
    cmd_config,
    cmd_info,
    cmd_pack,
    cmd_plot,
    cmd_resume,
    cmd_simulate,
)
from .scans import cmd_seeds, cmd_windows


def build_parser() -> argparse.ArgumentParser:
    ap = OneLineParser(prog="grt", description="granular Rayleigh-Taylor toolkit")
    ap.add_argument(
        "--debug",
        action="store_true",
        help="show the traceback of an error (grt --debug COMMAND ...)",
    )
    ap.add_argument(
        "--version",
        action=Version,
        nargs=0,
        help="the package's version and its source tree's commit",
    )
    sub = ap.add_subparsers(dest="command", required=True, parser_class=OneLineParser)
    for name, func, help_ in (
        ("config", cmd_config, "validate a configuration; print it and what it derives"),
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
        "--json",
        action="store_true",
        help="print the effective configuration alone, as JSON (it loads again as a config)",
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
        type=finite,
        metavar="T",
        help="a new end time [s], later than the run's present time: extends a "
        "finished run, or moves the end of an unfinished one",
    )
    p.set_defaults(func=cmd_resume)
    p = sub.add_parser(
        "adopt",
        help="give a run written before runs had identities (checkpoint format 2) its "
        "identity, after checking that its files agree, so that resume takes it",
    )
    p.add_argument("run_dir", help="run directory")
    p.set_defaults(func=cmd_adopt)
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
        type=finite,
        nargs="+",
        metavar="T",
        help="times [s] of the panels (default: --n evenly spaced records)",
    )
    p.add_argument(
        "--n",
        type=count(1, MAX_PANELS, "panels"),
        default=4,
        help=f"number of panels without --times (at most {MAX_PANELS})",
    )
    p.set_defaults(func=cmd_plot)
    p = sub.add_parser("profiles", help="density profiles under the detachment front")
    p.add_argument("fields", help="RUN_DIR/fields.nc, or its reduced.nc (grt reduce)")
    p.add_argument("-o", "--output", required=True, help="profiles.nc")
    band_options(p)
    p.add_argument(
        "--cell",
        type=finite,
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
        "--below",
        type=finite,
        default=OPTIONS.window_below,
        metavar="D",
        help=AnalysisOptions.help("window_below"),
    )
    p.add_argument(
        "--above",
        type=finite,
        default=OPTIONS.window_above,
        metavar="D",
        help=AnalysisOptions.help("window_above"),
    )
    p.add_argument(
        "--allow-incomplete",
        action="store_true",
        help="reduce a file marked incomplete (the output is marked so)",
    )
    p.set_defaults(func=cmd_reduce)
    p = sub.add_parser("profiles-from-images", help="profiles from a grey-value image sequence")
    p.add_argument("directory", help="folder of PNG or TIFF images (sorted by name)")
    p.add_argument("--grain-diameter", type=finite, required=True, help="d [m]")
    p.add_argument("--pixel-size", type=finite, required=True, help="[m]")
    p.add_argument("--frame-rate", type=finite, required=True, help="[Hz]")
    p.add_argument(
        "--cell-size",
        type=finite,
        help="average pixels into cells of about this size [m] first (default: "
        "the grain diameter, as in the simulations' fields)",
    )
    p.add_argument("-o", "--output", required=True, help="profiles.nc")
    band_options(p)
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
    p.add_argument(
        "--all-times",
        action="store_true",
        help="mark every time of every replicate for the fits, not only its living front "
        "(from its band's filling to its front's end)",
    )
    p.set_defaults(func=cmd_spectra)
    p = sub.add_parser("scaling", help="Family-Vicsek exponents of a group of spectra")
    p.add_argument("spectra", nargs="+", help="spectra.nc files forming one group")
    p.add_argument("--group", help="the group's name in the table (default: first file)")
    p.add_argument("--table", help="exponents.csv (.md and .tex are written beside it)")
    p.add_argument("--figure", help="FIG.png: spectra and the master curve")
    window_options(p, "zeta fit window in d k (default: automatic, 3 k_c .. the cut)")
    p.add_argument(
        "--n-boot",
        type=count(0, MAX_N_BOOT, "resamples"),
        default=OPTIONS.n_boot,
        help=f"bootstrap resamples (at most {MAX_N_BOOT:,})",
    )
    p.add_argument(
        "--systematic",
        nargs="+",
        action="append",
        metavar=("CHOICE", "FILE"),
        help="the same runs analysed otherwise, estimating the same quantity: CHOICE then "
        "one spectra.nc per file of the group, in its order; repeatable; each choice's "
        "largest shift enters the systematic error",
    )
    p.add_argument(
        "--dependence",
        nargs="+",
        action="append",
        metavar=("CHOICE", "FILE"),
        help="the same runs with another observable (the band under the front, the "
        "analysis cell): CHOICE then one spectra.nc per file of the group, in its order; "
        "repeatable; each fitted in full at the nominal's high-k cut and reported beside "
        "it (--dependence-table, the figure), not in its errors",
    )
    p.add_argument(
        "--dependence-table",
        help="dependence.csv: the nominal fit and each --dependence (.md beside it)",
    )
    p.add_argument(
        "--all-times",
        action="store_true",
        help="fit every time of every replicate, the dead fronts' too (to see what the "
        "living window changes)",
    )
    p.add_argument(
        "--test-exponents",
        type=finite,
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
    p.add_argument(
        "--table",
        required=True,
        help="windows.csv (.md and .tex beside it, and windows_settling.{csv,md}: whether the "
        "exponents stop moving as the time window's end moves out)",
    )
    p.add_argument(
        "--k-window",
        type=finite,
        nargs=2,
        action="append",
        required=True,
        metavar=("DK_LO", "DK_HI"),
        help="a zeta fit window in d k (repeatable)",
    )
    p.add_argument(
        "--t-window",
        type=finite,
        nargs=2,
        action="append",
        metavar=("T_LO", "T_HI"),
        help="a time window [s] (repeatable; default: all times)",
    )
    p.add_argument(
        "--n-boot",
        type=count(0, MAX_N_BOOT, "resamples"),
        default=OPTIONS.n_boot,
        help=f"bootstrap resamples (at most {MAX_N_BOOT:,})",
    )
    p.add_argument("--all-times", action="store_true", help="fit every time, the dead fronts' too")
    p.set_defaults(func=cmd_windows)
    p = sub.add_parser(
        "seeds",
        help="the exponents of each seed (replicate) alone, and their scatter from seed to seed",
    )
    p.add_argument("spectra", nargs="+", help="spectra.nc files forming one group")
    p.add_argument("--group", help="the group's name (default: first file)")
    p.add_argument("--table", required=True, help="seeds.csv (.md and .tex beside it)")
    window_options(p, "the zeta slope's window in d k (default: automatic)")
    p.add_argument("--all-times", action="store_true", help="fit every time, the dead fronts' too")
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
    p = sub.add_parser(
        "fronts",
        help="how long each run's detachment front lasts (the pack stays up), from profiles",
    )
    p.add_argument("profiles", nargs="+", help="profiles.nc files of grt profiles, one per run")
    p.add_argument("-o", "--output", required=True, help="fronts.csv (.md beside it)")
    p.add_argument(
        "--fall",
        type=finite,
        default=OPTIONS.front_fall,
        help=AnalysisOptions.help("front_fall"),
    )
    p.add_argument(
        "--jump",
        type=finite,
        default=OPTIONS.front_jump,
        help=AnalysisOptions.help("front_jump"),
    )
    p.set_defaults(func=cmd_fronts)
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
    p.add_argument(
        "--dependence",
        action="store_true",
        help="merge dependence tables (grt scaling --dependence-table) instead",
    )
    p.set_defaults(func=cmd_table)
    p = sub.add_parser("info", help="what a NetCDF file holds, its provenance, completeness")
    p.add_argument("file", help="FILE.nc")
    p.set_defaults(func=cmd_info)
    return ap


def reference_markdown() -> str:
    """The command-line reference (docs/cli.md): every sub-command's usage and help, from the
    parser itself, wrapped at 100 columns whatever the terminal."""
    import os

    columns = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = "100"  # (argparse wraps at the terminal's width)
    try:
        ap = build_parser()
        sub = next(a for a in ap._actions if isinstance(a, argparse._SubParsersAction))
        helps = {name: parser.format_help().rstrip() for name, parser in sub.choices.items()}
    finally:
        if columns is None:
            del os.environ["COLUMNS"]
        else:
            os.environ["COLUMNS"] = columns
    lines = [
        "# Command-line reference",
        "",
        "Every `grt` sub-command, its arguments and their help, made from the parser",
        "(`granular_rt/cli/parser.py`) by `python -m granular_rt.cli.reference >",
        "docs/cli.md`; a test keeps it current. Exit codes: 0 done, 2 bad input (one line naming",
        "the key, the file or the value and what is allowed), 1 a fault of the machine or a run",
        "stopped by a guard; `grt --debug COMMAND ...` shows the traceback.",
    ]
    for name, text in helps.items():
        lines += ["", f"## `grt {name}`", "", "```", text, "```"]
    return "\n".join(lines) + "\n"
