"""The ``grt`` command (docs/design.md, section 6). Exit codes: 0 done, 2 bad input, 1 other
failure.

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
      (each used by the fits over its living front only; --all-times: every record)
  grt scaling S1.nc [S2.nc ...] [--group NAME] --table exponents.csv [--figure FIG.png]
      [--k-window LO HI] [--t-window T0 T1] [--dependence CHOICE S1' S2' ...
      --dependence-table dependence.csv] [--test-exponents ZETA Z [BETA] --test-name NAME]
  grt windows S1.nc [S2.nc ...] --table windows.csv --k-window LO HI [--k-window ...]
      [--t-window T0 T1 ...]                             exponents per fit window
  grt seeds S1.nc [S2.nc ...] --table seeds.csv [--k-window LO HI] [--t-window T0 T1]
                                                         each seed alone, their scatter
  grt fingers S1.nc [S2.nc ...] -o fingers.nc [--figure FIG.png]   size invariance in d
  grt table T1.csv [T2.csv ...] -o exponents.csv [--baseline GROUP --change GROUP=TEXT]
      [--reference NAME:zeta=V,z=V,beta=V] [--dependence]
"""

from __future__ import annotations

import sys

from ..errors import InputError
from .arguments import check_outputs
from .parser import build_parser

__all__ = ["main", "build_parser"]


def _environment_error(exc: OSError) -> str:
    """One line for a fault of the machine: the file and what the system said."""
    where = exc.filename if exc.filename is not None else ""
    return f"{where}: {exc.strerror or exc}" if where else str(exc.strerror or exc)


def _one_line(exc) -> str:
    """An error's message on one line (a library's own message may span several)."""
    return " ".join(str(exc).split())


def main(argv=None) -> int:
    """Exit codes: 0 done, 2 bad input (one line: the key, the file, what is allowed),
    1 a fault of the machine (disk full, read-only, permission, memory: one line naming the
    file or resource) or a run stopped by a guard; ``--debug`` shows the traceback."""
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exc:  # (-h, or an argument error: said in one line already)
        return int(exc.code or 0)
    from ..io import allow_concurrent_access

    allow_concurrent_access()
    try:
        check_outputs(args)
        return args.func(args)
    except InputError as exc:
        if args.debug:
            raise
        print(f"grt {args.command}: error: {_one_line(exc)}", file=sys.stderr)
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
