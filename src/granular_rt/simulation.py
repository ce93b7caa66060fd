"""A run of the experiment's protocol: pack, release, coupled grains and fluid to t_end, with
output on a simulated-time schedule, checkpoints on a wall-time schedule, a progress bar,
logging and clean stops (docs/design.md, sections 4-6).

A run is built by :mod:`granular_rt.lifecycle` (``Simulation.start``, ``Simulation.resume``).
The run directory's files are :class:`granular_rt.rundir.RunDirectory`'s; the records follow
:class:`granular_rt.schedule.RecordSchedule`, the checkpoints their
:class:`granular_rt.checkpoint.Checkpointer`; a checkpoint holds each component's declared
state (:mod:`granular_rt.checkpoint`).

The run advances in segments that end at fixed steps (every ``SEGMENT_STEPS`` steps and at
every output step); checkpoints are taken only at segment ends and never change the state,
so with a fixed thread count a run that is interrupted at any point (even by kill -9) and
resumed from its last checkpoint ends with fields bit-identical to an uninterrupted run.
"""

from __future__ import annotations

import signal
import time
from pathlib import Path

from . import lifecycle
from .atomic import write_text
from .checkpoint import Checkpointer
from .config import Config, load_config
from .coupling import FluidCoupling
from .dem import DEMError
from .errors import AlreadyComplete, RunError
from .fluid import FluidError, PressureGrid
from .identity import RunIdentity
from .io import allow_concurrent_access
from .model import Derived
from .progress import time_bar
from .rundir import FILE_ONLY, RunDirectory, RunLock
from .rundir import RUN_LOG as log
from .writers import FieldWriter, GrainWriter

__all__ = ["Simulation", "run", "RunError", "SEGMENT_STEPS"]

SEGMENT_STEPS = 500


class Simulation:
    """One run in its directory. Build with :meth:`start` or :meth:`resume`, then
    :meth:`run`."""

    def __init__(
        self,
        cfg: Config,
        run_dir: Path,
        dem,
        coupling: FluidCoupling,
        identity: RunIdentity,
        derived: Derived,
    ):
        allow_concurrent_access()  # (readers of fields.nc.part must not block the run)
        self.cfg = cfg
        self.identity = identity
        self.derived = derived  # the parameters the config derives (granular_rt.model)
        self.run_dir = Path(run_dir)
        self.files = RunDirectory(self.run_dir)
        self.dem = dem
        dem.take_peaks()  # (the pack's settling is not the run's; a resume restores its own)
        self.coupling = coupling
        self.end_step = derived.steps
        self.field_writer = FieldWriter(
            self.files, derived.analysis_grid, cfg, dem.dt, self.end_step
        )
        gi = cfg.output.grains_interval
        self.grain_writer = (
            None if gi is None else GrainWriter(self.files, gi, dem.dt, self.end_step)
        )
        self.wall_before = 0.0  # wall time of the run's earlier processes [s]
        self._stop_signal = None
        self.lock: RunLock | None = None  # the run directory's, held for the run's life
        self._process_start = time.perf_counter()
        self.checkpointer = Checkpointer(self.files.checkpoint, cfg.output.checkpoint_interval)

    @property
    def writers(self) -> list:
        return [w for w in (self.field_writer, self.grain_writer) if w is not None]

    @property
    def analysis_grid(self) -> PressureGrid:
        return self.field_writer.grid

    @property
    def n_field_records(self) -> int:
        return self.field_writer.count

    @property
    def n_grain_records(self) -> int:
        return 0 if self.grain_writer is None else self.grain_writer.count

    @property
    def components(self) -> dict:
        """What a checkpoint holds the state of, by name."""
        c = self.coupling
        return {
            "dem": self.dem,
            "coupling": c,
            "solver": c.solver,
            "deposit": c.deposit,
            "interval": c.controller,
            "predictor": c.predictor,
        }

    def run_attrs(self) -> dict:
        """The record files' attributes of the run: the derived parameters (grids, time
        step, contacts' stiffness, coupling bounds), the coupling rule, identity."""
        return {
            **self.derived.attrs(),
            "coupling": self.coupling.describe(),
            **self.identity.attrs(),
        }

    # -- start / resume (granular_rt.lifecycle) -------------------------------------------
    start = classmethod(lifecycle.start)
    resume = classmethod(lifecycle.resume)

    # -- output --------------------------------------------------------------------------
    def wall_time(self) -> float:
        return self.wall_before + time.perf_counter() - self._process_start

    def write_records(self) -> None:
        """Write the records due at the current step."""
        self.field_writer.write_if_due(self.dem, self.coupling, self.wall_time())
        if self.grain_writer is not None:
            self.grain_writer.write_if_due(self.dem)

    def _next_stop(self) -> int:
        step = self.dem.step_count
        stops = [self.end_step, (step // SEGMENT_STEPS + 1) * SEGMENT_STEPS]
        stops += [writer.schedule.next_step for writer in self.writers]
        return min(s for s in stops if s > step) if any(s > step for s in stops) else step

    # -- checkpoints ---------------------------------------------------------------------
    def checkpoint(self) -> None:
        """Write the full state and the records so far (atomically, records first)."""
        meta = {
            "run": self.identity.meta(self.cfg),
            "n_field_records": self.n_field_records,
            "n_grain_records": self.n_grain_records,
            "wall_time": self.wall_time(),
        }
        copies = [(writer.path, writer.ckpt) for writer in self.writers]
        self.checkpointer.write(self.components, meta, copies)

    def _output_error(self, exc: OSError) -> RunError:
        """A failed write (disk full, read-only, gone): said in run.log if it can be, and
        one line for the caller; the last checkpoint and its records stay."""
        what = f"{exc.filename or self.run_dir}: {exc.strerror or exc}"
        try:
            log.error("stopped: writing output failed (%s)", what, extra=FILE_ONLY)
        except OSError:
            pass
        return RunError(
            f"writing output failed ({what}). The last checkpoint and the "
            f"records up to it are kept in {self.run_dir}; free space, then "
            f"'grt resume {self.run_dir}'"
        )

    def checkpoint_or_stop(self) -> None:
        """:meth:`checkpoint`, a failed write a RunError in one line (the last good
        checkpoint stays)."""
        try:
            self.checkpoint()
        except OSError as exc:
            raise self._output_error(exc) from None

    # -- running -------------------------------------------------------------------------
    def _on_signal(self, signum, frame):  # noqa: ARG002
        self._stop_signal = signum

    def run(self, progress: bool = True) -> int:
        """Run to t_end. Returns 0 when complete, 128 + signal number when stopped by
        SIGINT / SIGTERM (after writing a checkpoint); raises :class:`RunError` when a guard
        fires (the last good checkpoint and the records so far stay)."""
        self._process_start = time.perf_counter()
        files = self.files
        if files.fields.exists():
            log.info("%s is complete; nothing to do", self.run_dir)
            return 0
        self.checkpointer.restart()
        old = {s: signal.signal(s, self._on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
        bar = time_bar(self.cfg.run.t_end, self.dem.time, enabled=progress)
        dem = self.dem
        try:
            while dem.step_count < self.end_step:
                stop = self._next_stop()
                t_before, s_before, w_before = dem.time, dem.step_count, time.perf_counter()
                try:
                    self.coupling.advance(stop - dem.step_count)
                except (DEMError, FluidError) as exc:
                    log.error("stopped: %s", exc, extra=FILE_ONLY)
                    write_text(files.stopped, f"{exc}\n")
                    raise RunError(
                        f"{exc}. The last checkpoint (step <= {dem.step_count}) "
                        f"and the {self.n_field_records} records written so far "
                        f"are kept in {self.run_dir}"
                    ) from None
                try:
                    self.write_records()
                except OSError as exc:
                    raise self._output_error(exc) from None
                if bar is not None:
                    rate = (dem.step_count - s_before) / max(time.perf_counter() - w_before, 1e-9)
                    bar.set_postfix_str(f"{rate:,.0f} steps/s", refresh=False)
                    bar.update(dem.time - t_before)
                if self._stop_signal is not None:
                    self.checkpoint_or_stop()
                    name = signal.Signals(self._stop_signal).name
                    log.warning(
                        "%s: checkpoint written at step %d (t = %.6g s); continue "
                        "with 'grt resume %s'",
                        name,
                        dem.step_count,
                        dem.time,
                        self.run_dir,
                    )
                    return 128 + int(self._stop_signal)
                if self.checkpointer.due():
                    self.checkpoint_or_stop()
            if bar is not None:
                bar.close()  # before the closing messages
                bar = None
            self.checkpoint_or_stop()
            # fields.nc last: its presence says the run is complete (a kill before it leaves
            # a run that resume finishes from its final checkpoint)
            if self.grain_writer is not None:
                self.grain_writer.finish()
            self.field_writer.finish(
                wall_time_total=self.wall_time(),
                fluid_wall_time=self.coupling.solver_time,
                n_fluid_solves=self.coupling.n_solves,
                n_dem_steps=dem.step_count,
            )
            log.info(
                "complete: t = %.6g s in %d steps and %d fluid solves, %.1f s wall (the "
                "fluid %.1f s, %.0f %%) -> %s",
                dem.time,
                dem.step_count,
                self.coupling.n_solves,
                self.wall_time(),
                self.coupling.solver_time,
                100 * self.coupling.solver_time / max(self.wall_time(), 1e-9),
                files.fields,
            )
            return 0
        finally:
            if bar is not None:
                bar.close()
            for s, h in old.items():
                signal.signal(s, h)


def run(cfg, run_dir: Path, *, overrides=(), progress: bool = False) -> Path:
    """Simulate a run to its end in ``run_dir`` and return its ``fields.nc``.

    ``cfg``: a :class:`~granular_rt.config.Config` or a YAML file (with ``overrides``,
    ``section.key=value`` strings). ``run_dir`` must be new or empty; if it holds this run
    complete, its fields are returned at once (an unfinished one is continued with
    :meth:`Simulation.resume`). Raises :class:`~granular_rt.errors.RunError` if a guard
    stops the run or a signal interrupts it (its checkpoint is kept)."""
    if not isinstance(cfg, Config):
        cfg = load_config(cfg, overrides=list(overrides))
    try:
        sim = Simulation.start(cfg, run_dir, progress=progress)
    except AlreadyComplete as done:
        return Path(done.fields)
    code = sim.run(progress=progress)
    if code:
        raise RunError(
            f"interrupted by {signal.Signals(code - 128).name} at t = "
            f"{sim.dem.time:.6g} s; continue with Simulation.resume({str(run_dir)!r})"
        )
    return sim.files.fields
