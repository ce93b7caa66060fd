"""Copy the figures of docs/reproduction.md from the workflow's results (sources.yaml),
palette-reduced (64 colours for the snapshots, 128 for the line plots) to keep the
repository small.

    python docs/img/reproduction/refresh.py [--results-root .] [--only NAME ...]

A source that is missing is reported and left as it is here; the copy is written to a
temporary file and renamed, so an interrupted refresh leaves no half-written figure.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

import yaml
from PIL import Image

HERE = Path(__file__).resolve().parent


def refresh(root: Path, only: list[str] | None = None, dest: Path = HERE) -> int:
    """Copy the figures of sources.yaml from under ``root`` into ``dest``; 1 if any source
    was missing (the others are copied), else 0."""
    sources = yaml.safe_load((HERE / "sources.yaml").read_text())
    missing = 0
    for name, source in sources.items():
        if only and name not in only:
            continue
        src = root / source
        if not src.exists():
            print(f"missing: {src} (for {name}; kept as it is)", file=sys.stderr)
            missing += 1
            continue
        colours = 64 if ("snapshots" in source or "stages" in source or "sizes_" in source) else 128
        tmp = dest / f".{name}.tmp.png"
        Image.open(src).convert("RGB").quantize(colors=colours).save(tmp, optimize=True)
        os.replace(tmp, dest / name)
        print(f"{name} <- {source}")
    return 1 if missing else 0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--results-root",
        type=Path,
        default=Path("."),
        help="the folder results/ lies in (default: here)",
    )
    ap.add_argument("--only", nargs="+", help="these figures only (names in sources.yaml)")
    args = ap.parse_args()
    return refresh(args.results_root, args.only)


if __name__ == "__main__":
    sys.exit(main())
