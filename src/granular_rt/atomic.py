"""Files that appear complete or not at all: written under a temporary name beside their
place, then renamed (``os.replace``, atomic on one file system).

The temporary of ``DIR/NAME.SUF`` is ``DIR/.NAME.<random>.tmp.SUF``: hidden, unique (two
writers of one file never share a temporary, so neither can rename the other's half-written
one into place), and keeping the suffix that writers such as ``numpy.savez`` insist on. It is
removed when the write fails.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

__all__ = ["atomic_path", "write_text", "link_or_copy"]

# the mode a plain open() would give the file (mkstemp's own is 0600)
_UMASK = os.umask(0)
os.umask(_UMASK)


@contextmanager
def atomic_path(path: Path) -> Iterator[Path]:
    """A temporary path (an empty file) to write ``path``'s content to; renamed to ``path``
    when the block ends without an error, removed otherwise. Nested blocks rename innermost
    first: for a group of files whose last one refers to the others, open that one first."""
    path = Path(path)
    fd, name = tempfile.mkstemp(
        dir=path.parent, prefix=f".{path.stem}.", suffix=f".tmp{path.suffix}"
    )
    try:
        os.fchmod(fd, 0o666 & ~_UMASK)
    finally:
        os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)  # (nothing there after the rename)


def write_text(path: Path, text: str) -> None:
    """Write a text file atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text)


def link_or_copy(src: Path, dst: Path) -> None:
    """``dst`` becomes a hard link of ``src`` (a copy where links are not possible),
    atomically."""
    with atomic_path(dst) as tmp:
        tmp.unlink()  # (os.link makes the name)
        try:
            os.link(src, tmp)
        except OSError:
            shutil.copyfile(src, tmp)
