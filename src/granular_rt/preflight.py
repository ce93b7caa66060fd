"""What a run needs, checked before any work: its step count, its memory and a place to
write."""

from __future__ import annotations

import os
from pathlib import Path

from .config import Config
from .errors import ConfigError

__all__ = ["check_size", "check_writable", "available_memory", "BYTES_PER_GRAIN", "BYTES_PER_CELL"]

#: a conservative peak memory per grain and per grid cell [bytes] (the DEM holds ~410 bytes a
#: grain and peaks at 0.58 GB for 10^6 grains; packing and fluid add less than as much again)
BYTES_PER_GRAIN = 2000
BYTES_PER_CELL = 400


def check_size(cfg: Config) -> None:
    """Refuse a run whose step count or memory is out of reach: t_end / dt above
    numerics.max_steps, or an estimated peak memory above what the machine has free."""
    from .packing import contact_law_from_config

    _, dt, _ = contact_law_from_config(cfg)
    steps = cfg.run.t_end / dt
    if steps > cfg.numerics.max_steps:
        raise ConfigError(
            f"run.t_end = {cfg.run.t_end:g} s at dt = {dt:.3g} s is {steps:.3g} "
            f"DEM steps, above numerics.max_steps = {cfg.numerics.max_steps:g} "
            "(raise it to run that long)"
        )
    dom = cfg.domain
    grains = dom.width_d * dom.pack_height_d * 1.05  # a 2D solid fraction of ~0.82
    cells = (
        dom.width_d
        * dom.height_d
        * (1.0 / cfg.output.analysis_cell**2 + 2.0 / cfg.numerics.pressure_cell**2)
    )
    need = grains * BYTES_PER_GRAIN + cells * BYTES_PER_CELL
    free = available_memory()
    if free is not None and need > 0.9 * free:
        raise ConfigError(
            f"domain {dom.width_d:g} d x {dom.height_d:g} d ({grains:.3g} grains): "
            f"the run needs ~{need / 2**30:.3g} GiB, {free / 2**30:.3g} GiB are "
            "free here"
        )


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
