"""The ``grt`` command line's argument types and checks: numbers that must be finite or
counts in a range, the output files' suffixes, the options several commands share, and a
parser whose errors are one line."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from ..analysis.options import OPTIONS, AnalysisOptions

__all__ = [
    "finite",
    "count",
    "check_outputs",
    "OUTPUT_SUFFIXES",
    "MAX_N_BOOT",
    "MAX_PANELS",
    "OneLineParser",
]

#: the most bootstrap resamples a fit takes (100 give errors to ~7 %; 10,000 to ~0.7 %)
MAX_N_BOOT = AnalysisOptions.meta("n_boot")["le"]
#: the most panels of a snapshot figure
MAX_PANELS = 24


def finite(text: str) -> float:
    """A finite number (an argument's type)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r}: must be a finite number")
    return value


def count(lo: int, hi: int, what: str):
    """An integer in [lo, hi] (an argument's type)."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
        if not lo <= value <= hi:
            raise argparse.ArgumentTypeError(f"{value} {what}: must be {lo} to {hi:,}")
        return value

    return parse


FIGURE = (".png", ".pdf", ".svg", ".eps", ".ps", ".jpg", ".jpeg", ".tif", ".tiff", ".webp")
#: command -> {argument: the suffixes its file may have}, checked before any work
OUTPUT_SUFFIXES = {
    "pack": {"output": (".npz",)},
    "plot": {"output": FIGURE},
    "profiles": {"output": (".nc",)},
    "reduce": {"output": (".nc",)},
    "profiles-from-images": {"output": (".nc",)},
    "spectra": {"output": (".nc",)},
    "scaling": {"table": (".csv",), "figure": FIGURE, "dependence_table": (".csv",)},
    "windows": {"table": (".csv",)},
    "seeds": {"table": (".csv",)},
    "fingers": {"output": (".nc",), "figure": FIGURE},
    "fronts": {"output": (".csv",)},
    "table": {"output": (".csv",)},
}


def check_outputs(args) -> None:
    """Refuse an output whose suffix is not its kind's (:data:`OUTPUT_SUFFIXES`)."""
    from ..errors import InputError

    for dest, suffixes in OUTPUT_SUFFIXES.get(args.command, {}).items():
        value = getattr(args, dest, None)
        if value is None:
            continue
        if not str(value).strip() or Path(value).suffix.lower() not in suffixes:
            flag = "-o" if dest == "output" else "--" + dest.replace("_", "-")
            raise InputError(f"{flag} {value!r}: must be a file ending in {', '.join(suffixes)}")


def band_options(p) -> None:
    p.add_argument(
        "--band", type=finite, default=OPTIONS.band_d, help=AnalysisOptions.help("band_d")
    )
    p.add_argument(
        "--threshold",
        type=finite,
        default=OPTIONS.threshold,
        help=AnalysisOptions.help("threshold"),
    )


def window_options(p, k_help: str) -> None:
    """--k-window and --t-window of a fit."""
    p.add_argument("--k-window", type=finite, nargs=2, metavar=("DK_LO", "DK_HI"), help=k_help)
    p.add_argument(
        "--t-window",
        type=finite,
        nargs=2,
        metavar=("T_LO", "T_HI"),
        help="use the times T_LO <= t <= T_HI [s] only (default: all)",
    )


class Version(argparse.Action):
    """--version: the version and the commit (asked of git only when called)."""

    def __call__(self, parser, namespace, values, option_string=None):
        from .. import __version__
        from ..provenance import source_commit

        print(f"grt {__version__} (commit {source_commit()})")
        parser.exit()


class OneLineParser(argparse.ArgumentParser):
    """An argument parser whose errors are one line (exit 2), naming the command's help."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {' '.join(message.split())} (see {self.prog} -h)\n")
