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

from .config import Config
from .fluid import PressureGrid, deposit
from .io import FieldsFile, GrainsFile, Grid
from .schedule import RecordSchedule

__all__ = ["FieldWriter", "GrainWriter"]


class FieldWriter:
    """fields.nc's records (``path``: the file being written, fields.nc.part)."""

    def __init__(self, path: Path, cfg: Config, dt: float, end_step: int):
        d = cfg.grains.diameter
        self.path = Path(path)
        self.grain_diameter = d
        self.grid = PressureGrid.for_box(
            cfg.domain.width_d * d,
            cfg.domain.height_d * d,
            cfg.output.analysis_cell * d,
            cfg.domain.periodic_x,
        )
        self.schedule = RecordSchedule(cfg.output.field_interval, dt, end_step)
        self.count = 0

    def create(self, cfg: Config, pressure_grid: PressureGrid, attrs: dict) -> None:
        g = self.grid
        FieldsFile.create(self.path, cfg, Grid(g.x, g.y), Grid(pressure_grid.x, pressure_grid.y),
                          attrs)  # fmt: skip

    def solid_fraction(self, dem) -> np.ndarray:
        """2D solid fraction on the analysis grid, (ny, nx)."""
        g = self.grid
        return deposit(g, dem.pos, dem.vel, dem.diameter).area_fraction.reshape(g.ny, g.nx)

    def write_if_due(self, dem, coupling, wall_time: float) -> None:
        if not self.schedule.due(dem.step_count):
            return
        diagnostics = {
            "kinetic_energy": dem.kinetic_energy(),
            "max_overlap": dem.max_overlap() / self.grain_diameter,
            "fluid_mass": coupling.fluid_mass(),
            "n_grains": dem.n_grains,
            "wall_time": wall_time,
            "coupling_interval": coupling.interval,
        }
        self.count = FieldsFile(self.path).append(
            dem.time, self.solid_fraction(dem), coupling.pressure, diagnostics
        )
        self.schedule.next += 1


class GrainWriter:
    """grains.nc's records (``path``: the file being written, grains.nc.part)."""

    def __init__(self, path: Path, interval: float, dt: float, end_step: int):
        self.path = Path(path)
        self.schedule = RecordSchedule(interval, dt, end_step)
        self.count = 0

    def create(self, cfg: Config, dem, attrs: dict) -> None:
        GrainsFile.create(self.path, cfg, dem.diameter[np.argsort(dem.grain_id)], attrs)

    def write_if_due(self, dem) -> None:
        if not self.schedule.due(dem.step_count):
            return
        order = np.argsort(dem.grain_id)
        self.count = GrainsFile(self.path).append(dem.time, dem.pos[order], dem.vel[order])
        self.schedule.next += 1
