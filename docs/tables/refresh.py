"""Copy the tables docs/reproduction.md and the README show from the workflow's results
(sources.yaml) into docs/tables/, and fill every block

    <!-- table NAME -->
    ...
    <!-- /table -->

of those pages with the kept table NAME, so that a number the pages show is the table's.

    python docs/tables/refresh.py [--results-root .] [--only NAME ...]

A source that is missing is reported and its kept copy left as it is; every copy and page
is written to a temporary file and renamed.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
from pathlib import Path

import yaml

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
PAGES = (ROOT / "docs" / "reproduction.md", ROOT / "README.md")
BLOCK = re.compile(r"(<!-- table (\S+) -->\n)(.*?)(<!-- /table -->)", re.S)


def _write(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def copy_tables(root: Path, only: list[str] | None = None, dest: Path = HERE) -> int:
    """Copy the tables of sources.yaml from under ``root`` into ``dest``; 1 if any source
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
        target = dest / name
        target.parent.mkdir(parents=True, exist_ok=True)
        _write(target, src.read_text())
        print(f"{name} <- {source}")
    return 1 if missing else 0


def filled(text: str, tables: Path = HERE) -> str:
    """``text`` with every table block holding its kept table."""

    def one(m: re.Match) -> str:
        name = m.group(2)
        path = tables / name
        if not path.exists():
            raise FileNotFoundError(f"table block {name}: no {path}")
        return m.group(1) + path.read_text() + m.group(4)

    return BLOCK.sub(one, text)


def fill_pages(pages=PAGES, tables: Path = HERE) -> None:
    for page in pages:
        text = page.read_text()
        new = filled(text, tables)
        if new != text:
            _write(page, new)
            print(f"{page.relative_to(ROOT)}: tables filled")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results-root", type=Path, default=ROOT, help="the folder results/ lies in")
    ap.add_argument("--only", nargs="+", help="these tables only (names in sources.yaml)")
    args = ap.parse_args()
    code = copy_tables(args.results_root, args.only)
    fill_pages()
    return code


if __name__ == "__main__":
    sys.exit(main())
