"""Where an output file comes from: the package's version and commit, the interpreter, numba
and the thread count (which changes a run's last bits), for the files' attributes."""

from __future__ import annotations

import functools
import platform
import subprocess
from pathlib import Path

from . import __version__

__all__ = ["provenance", "source_commit", "history", "file_attrs"]


@functools.lru_cache(maxsize=1)
def source_commit() -> str:
    """The commit of the package's source tree ("+dirty" with uncommitted changes to it), or
    "unknown" outside a git checkout (an installed wheel: its version says which)."""
    src = Path(__file__).resolve().parent
    try:
        head = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=src, capture_output=True, text=True, timeout=10
        )
        if head.returncode != 0:
            return "unknown"
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--", "."],
            cwd=src,
            capture_output=True,
            text=True,
            timeout=10,
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return head.stdout.strip() + ("+dirty" if dirty else "")


def provenance(threads: int | None = None) -> dict:
    """The provenance attributes of an output file (``threads``: the numba threads a run
    used; None: not a run)."""
    import numba

    out = {
        "granular_rt_version": __version__,
        "granular_rt_commit": source_commit(),
        "python": platform.python_version(),
        "numba": numba.__version__,
    }
    if threads is not None:
        out["numba_threads"] = int(threads)
    return out


def history(previous: str, step: str) -> str:
    """A file's ``history`` (CF): the input's lines, then this step's, dated, with the
    package's version and commit."""
    import datetime as dt

    now = dt.datetime.now(dt.UTC).isoformat(timespec="seconds")
    line = f"{now}: {step} (granular-rt {__version__}, {source_commit()})"
    return f"{previous}\n{line}" if previous else line


def file_attrs(title: str, previous: dict, step: str) -> dict:
    """CF-1.8 identification of an analysis file made from ``previous``'s attributes."""
    return {
        "Conventions": "CF-1.8",
        "title": title,
        "source": "granular-rt analysis",
        "history": history(str(previous.get("history", "")), step),
        **provenance(),
    }
