"""What a run needs of the machine, checked before any work: a place to write, and the
memory that :func:`granular_rt.model.check` weighs a run's size against."""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["check_writable", "available_memory"]


def available_memory() -> float | None:
    """The memory available to new work [bytes] (Linux's MemAvailable; None elsewhere)."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024
    except OSError:
        return None
    return None


def check_writable(run_dir: Path) -> None:
    """Fail where the run directory cannot be made or written (a PermissionError or
    NotADirectoryError naming it: exit 1)."""
    place = Path(run_dir).resolve()
    while not place.exists():
        place = place.parent
    if not place.is_dir():
        raise NotADirectoryError(20, "a file is in the way of the run directory", str(place))
    if not os.access(place, os.W_OK | os.X_OK):
        raise PermissionError(13, "not writable, cannot hold the run directory", str(place))
