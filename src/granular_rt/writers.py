"""A run's record writers: each writes its file's records on its schedule
(:class:`~granular_rt.schedule.RecordSchedule`) and counts them; the checkpoint stores the
counts, and a resumed run cuts its files back to them.

- :class:`FieldWriter`: ``fields.nc``, the 2D solid fraction on the analysis grid, the
  pressure and the run's diagnostics, every ``output.field_interval``;
- :class:`GrainWriter`: ``grains.nc``, every grain's position and velocity (in the grains'
  original numbering), every ``output.grains_interval``, if set.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .atomic import link_or_copy
from .config import Config
from .fluid import PressureGrid, deposit
from .records import FieldsFile, GrainsFile, Grid, complete, copy_records, mark_incomplete
from .schedule import RecordSchedule

__all__ = ["FieldWriter", "GrainWriter"]


class _Records:
    """A record file's three names: ``part`` while it is written, ``final`` once complete,
    ``ckpt`` its copy at the last checkpoint (a hard link of ``final`` once complete)."""

    def __init__(self, part: Path, final: Path, ckpt: Path, schedule: RecordSchedule):
        self.path, self.final, self.ckpt = Path(part), Path(final), Path(ckpt)
        self.schedule = schedule
        self.count = 0

    def restore_records(self) -> None:
        """The records of the last checkpoint back in the file being written."""
        copy_records(self.ckpt, self.path, self.count)

    def reopen(self) -> None:
        """A complete file's records back in the file being written, marked incomplete."""
        self.restore_records()
        mark_incomplete(self.path)

    def finish(self, **attrs) -> None:
        """Mark the file complete (with ``attrs``), move it to its final name, and make the
        checkpoint's copy a link of it (a removed final file is rebuilt from it at once)."""
        complete(self.path, self.final, **attrs)
        link_or_copy(self.final, self.ckpt)


class FieldWriter(_Records):
    """fields.nc's records (``files``: the run directory's names)."""

    def __init__(self, files, grid: PressureGrid, cfg: Config, dt: float, end_step: int):
        schedule = RecordSchedule(cfg.output.field_interval, dt, end_step)
        super().__init__(files.fields_part, files.fields, files.fields_ckpt, schedule)
        self.grain_diameter = cfg.grains.diameter
        self.grid = grid  # the analysis grid (granular_rt.model.Derived.analysis_grid)

    def create(self, cfg: Config, pressure_grid: PressureGrid, attrs: dict) -> None:
        g = self.grid
        FieldsFile.create(
            self.path, cfg, Grid(g.x, g.y), Grid(pressure_grid.x, pressure_grid.y), attrs
        )

    def solid_fraction(self, dem) -> np.ndarray:
        """2D solid fraction on the analysis grid, (ny, nx)."""
        g = self.grid
        return deposit(g, dem.pos, dem.vel, dem.diameter).area_fraction.reshape(g.ny, g.nx)

    def write_if_due(self, dem, coupling, wall_time: float) -> None:
        if not self.schedule.due(dem.step_count):
            return
        peak_overlap, impact_pair, impact_wall = dem.take_peaks()
        diagnostics = {
            "kinetic_energy": dem.kinetic_energy(),
            "max_overlap": dem.max_overlap() / self.grain_diameter,
            "peak_overlap": peak_overlap / self.grain_diameter,
            "peak_impact_speed": impact_pair,
            "peak_wall_impact_speed": impact_wall,
            "fluid_mass": coupling.fluid_mass(),
            "n_grains": dem.n_grains,
            "wall_time": wall_time,
            "coupling_interval": coupling.interval,
        }
        self.count = FieldsFile(self.path).append(
            dem.time, self.solid_fraction(dem), coupling.pressure, diagnostics
        )
        self.schedule.next += 1


class GrainWriter(_Records):
    """grains.nc's records (``files``: the run directory's names)."""

    def __init__(self, files, interval: float, dt: float, end_step: int):
        schedule = RecordSchedule(interval, dt, end_step)
        super().__init__(files.grains_part, files.grains, files.grains_ckpt, schedule)

    def create(self, cfg: Config, dem, attrs: dict) -> None:
        GrainsFile.create(self.path, cfg, dem.diameter[np.argsort(dem.grain_id)], attrs)

    def write_if_due(self, dem) -> None:
        if not self.schedule.due(dem.step_count):
            return
        order = np.argsort(dem.grain_id)
        self.count = GrainsFile(self.path).append(dem.time, dem.pos[order], dem.vel[order])
        self.schedule.next += 1
