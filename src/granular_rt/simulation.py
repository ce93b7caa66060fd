"""A run of the experiment's protocol: pack, release, coupled grains and fluid to t_end, with
output on a simulated-time schedule, checkpoints on a wall-time schedule, a progress bar,
logging and clean stops (docs/design.md, sections 4-6).

The run directory's files are :class:`granular_rt.rundir.RunDirectory`'s; the records follow
:class:`granular_rt.schedule.RecordSchedule`; a checkpoint holds each component's declared
state (:mod:`granular_rt.checkpoint`).

The run advances in segments that end at fixed steps (every ``SEGMENT_STEPS`` steps and at
every output step); checkpoints are taken only at segment ends and never change the state,
so with a fixed thread count a run that is interrupted at any point (even by kill -9) and
resumed from its last checkpoint ends with fields bit-identical to an uninterrupted run.
"""

from __future__ import annotations

import math
import signal
import time
from pathlib import Path

from . import __version__
from .atomic import write_text
from .checkpoint import read_checkpoint, restore_components, write_checkpoint
from .config import Config, ConfigError, config_to_dict, config_yaml, load_config
from .coupling import FluidCoupling
from .dem import DEMError
from .errors import AlreadyComplete, RunError
from .fluid import FluidError, PressureGrid
from .identity import RunIdentity
from .io import FileError, allow_concurrent_access, read_attrs
from .packing import dem_from_config, prepare_pack, stiffness_criteria
from .preflight import check_size, check_writable
from .progress import settling_progress, time_bar
from .rundir import FILE_ONLY, RunDirectory, RunLock, check_new_run, log_to_run_dir
from .rundir import RUN_LOG as log
from .writers import FieldWriter, GrainWriter

__all__ = ["Simulation", "run", "RunError", "SEGMENT_STEPS"]

SEGMENT_STEPS = 500


class Simulation:
    """One run in its directory. Build with :meth:`start` or :meth:`resume`, then
    :meth:`run`."""

    def __init__(
        self, cfg: Config, run_dir: Path, dem, coupling: FluidCoupling, identity: RunIdentity
    ):
        allow_concurrent_access()  # (readers of fields.nc.part must not block the run)
        self.cfg = cfg
        self.identity = identity
        self.run_dir = Path(run_dir)
        self.files = RunDirectory(self.run_dir)
        self.dem = dem
        dem.take_peaks()  # (the pack's settling is not the run's; a resume restores its own)
        self.coupling = coupling
        self.end_step = int(round(cfg.run.t_end / dem.dt))
        self.field_writer = FieldWriter(self.files, cfg, dem.dt, self.end_step)
        gi = cfg.output.grains_interval
        self.grain_writer = (
            None if gi is None else GrainWriter(self.files, gi, dem.dt, self.end_step)
        )
        self.wall_before = 0.0  # wall time of the run's earlier processes [s]
        self._stop_signal = None
        self.lock: RunLock | None = None  # the run directory's, held for the run's life
        self._process_start = time.perf_counter()
        self._last_checkpoint = self._process_start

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

    def _extra_attrs(self) -> dict:
        g = self.coupling.grid
        a = self.analysis_grid
        return {
            "grid_pressure": f"{g.nx} x {g.ny} cells of {g.dx:.6g} x {g.dy:.6g} m",
            "grid_analysis": f"{a.nx} x {a.ny} cells of {a.dx:.6g} x {a.dy:.6g} m",
            "coupling": self.coupling.describe(),
            "dem_time_step": self.dem.dt,
            **self._stiffness_attrs(),
            **self.identity.attrs(),
        }

    def _stiffness_attrs(self) -> dict:
        """k_n and what it came from [N/m, m/s] (``contact.normal_stiffness`` given: that)."""
        attrs = {"normal_stiffness": self.dem.law.k_n}
        if not self.cfg.contact.normal_stiffness:
            k = stiffness_criteria(self.cfg)
            attrs |= {
                "normal_stiffness_weight": k["weight"],
                "normal_stiffness_impact": k["impact"],
                "impact_speed": k["impact_speed"],
            }
        return attrs

    # -- start / resume ------------------------------------------------------------------
    @classmethod
    def start(cls, cfg: Config, run_dir: Path, progress: bool = False) -> Simulation:
        """Prepare the pack and the run directory, which must be new or empty
        (:func:`rundir.check_new_run`: the same run there, complete, raises
        :class:`rundir.AlreadyComplete`); the directory is locked for the run's life.
        ``progress``: a bar for the settling of the pack on a terminal."""
        run_dir = Path(run_dir)
        check_size(cfg)  # the derived checks (time step, steps, memory), before any output
        check_new_run(cfg, run_dir)
        check_writable(run_dir)
        state = cls._prepare(cfg, progress)  # (nothing written yet: a config that cannot run is a
        run_dir.mkdir(parents=True, exist_ok=True)  # bad config, and leaves no directory)
        lock = RunLock(run_dir).acquire()
        check_new_run(cfg, run_dir)  # again, now that nobody else can write there
        log_to_run_dir(run_dir)
        identity = RunIdentity.new(cfg, state[1].n_grains)
        log.info("granular-rt %s: new run %s in %s", __version__, identity.run_id, run_dir)
        write_text(RunDirectory(run_dir).config, identity.header() + config_yaml(cfg))
        return cls._begin(cfg, run_dir, lock, identity, state)

    @staticmethod
    def _prepare(cfg: Config, progress: bool = False):
        """The pack and the fluid at t = 0, in memory: (dem, pack info, coupling, seconds).
        What fails here is the configuration's fault (a ConfigError)."""
        t0 = time.perf_counter()
        try:
            with settling_progress(enabled=progress) as settling:
                dem, info = prepare_pack(cfg, progress=settling)
            coupling = FluidCoupling.from_config(cfg, dem)
        except (DEMError, FluidError) as exc:
            raise ConfigError(f"the configuration cannot run: at t = 0, {exc}") from None
        return dem, info, coupling, time.perf_counter() - t0

    @classmethod
    def _begin(
        cls, cfg: Config, run_dir: Path, lock: RunLock, identity: RunIdentity, state=None
    ) -> Simulation:
        """Write the run's first records and checkpoint (t = 0) from ``state``
        (:meth:`_prepare`'s, made here if None); the run directory holds its config.yaml
        already, and ``lock``."""
        dem, info, coupling, seconds = state or cls._prepare(cfg)
        if info.n_grains != identity.grains:
            raise RunError(
                f"{run_dir}: the pack built from its config.yaml has {info.n_grains} grains, "
                f"the run began with {identity.grains} (another version of granular-rt?); "
                "simulate it again in a new directory"
            )
        log.info(
            "pack: %d grains, 2D solid fraction %.3f, k_n = %.4g N/m, dt = %.4g s, "
            "settled in %d steps (%.1f s)",
            info.n_grains,
            info.solid_fraction,
            info.k_n,
            info.dt,
            info.settle_steps,
            seconds,
        )
        sim = cls(cfg, run_dir, dem, coupling, identity)
        sim.lock = lock
        g = coupling.grid
        log.info(
            "fluid: %s (%s), pressure grid %d x %d, coupling %s",
            cfg.fluid.name,
            "compressible" if cfg.fluid.compressible else "incompressible",
            g.nx,
            g.ny,
            coupling.describe(),
        )
        sim.field_writer.create(cfg, g, sim._extra_attrs())
        if sim.grain_writer is not None:
            sim.grain_writer.create(cfg, dem, sim._extra_attrs())
        sim._write_records()
        sim.checkpoint()
        return sim

    @classmethod
    def resume(
        cls, run_dir: Path, t_end: float | None = None, *, _moving_end: bool = False
    ) -> Simulation:
        """Rebuild a run from its last checkpoint. ``t_end`` [s]: a new end time, later than
        the checkpoint's (a finished run is then extended: its records go back to
        fields.nc.part, and fields.nc is removed only once they are there). A run stopped before
        its first checkpoint (while its pack was built) is started again from its config."""
        files = RunDirectory(run_dir)
        if not files.config.exists():
            raise FileError(f"{run_dir}: not a run directory (no config.yaml)")
        load_config(files.config)  # (a directory that is no run stays as it is)
        lock = RunLock(run_dir).acquire()
        cfg = load_config(files.config)  # (as the lock's holder found it)
        identity = RunIdentity.of_config_file(files.config)
        if files.stopped.exists():
            # (the steps from the last checkpoint are deterministic: they would stop again)
            reason = files.stopped.read_text().strip().splitlines()[0]
            raise RunError(
                f"{files.path} was stopped: {reason}. Resuming would replay the steps from "
                "its last checkpoint to the same stop; simulate it again with other settings "
                "in a new directory"
            )
        if t_end is not None:
            return cls._extend(files.path, cfg, float(t_end), lock)
        try:
            arrays, meta = read_checkpoint(files.checkpoint)
        except FileNotFoundError:
            identity.check_config(cfg, files.config)
            check_size(cfg)  # (every check of a new run's)
            if files.fields.exists():
                raise FileError(f"{files.checkpoint}: no checkpoint to resume from") from None
            # stopped before its first checkpoint (while its pack was built): nothing was
            # computed that a new start from the stored config would not give again
            log_to_run_dir(files.path)
            log.info(
                "no checkpoint: the run stopped before its first one; starting it again "
                "from its config.yaml"
            )
            return cls._begin(cfg, files.path, lock, identity)
        identity.check_checkpoint(meta, len(arrays.get("dem/pos", ())), files.checkpoint)
        identity.check_config(cfg, files.config, meta["run"].get("config"))
        if not _moving_end:
            identity.check_end(cfg, meta, files.config)
        for writer in cls._record_files(cfg, files):
            if writer.exists():
                identity.check_records(read_attrs(writer), writer)
        check_size(cfg)  # (every check of a new run's)
        log_to_run_dir(files.path)
        dem = dem_from_config(cfg, arrays["dem/pos"], arrays["dem/diameter"])
        coupling = FluidCoupling.from_config(cfg, dem)  # (it sets the DEM's external force)
        sim = cls(cfg, files.path, dem, coupling, identity)
        restore_components(sim.components, arrays, meta, files.checkpoint)
        saved_chunks = dem.restored()
        if saved_chunks != dem.n_chunks:
            log.info(
                "the checkpoint was written with %d thread(s), this run has %d: its neighbour "
                "list is split again, and the run continues as one with %d thread(s) (not bit "
                "for bit the uninterrupted run)",
                saved_chunks,
                dem.n_chunks,
                dem.n_chunks,
            )
        sim.lock = lock
        sim.field_writer.count = meta["n_field_records"]
        if sim.grain_writer is not None:
            sim.grain_writer.count = meta["n_grain_records"]
        for writer in sim.writers:
            writer.schedule.restart_after(dem.step_count)
        sim.wall_before = meta["wall_time"]
        if files.fields.exists():
            return sim  # complete: run() has nothing to do
        for writer in sim.writers:
            writer.restore_records()
        log.info(
            "resumed at step %d (t = %.6g s) with %d records",
            dem.step_count,
            dem.time,
            sim.n_field_records,
        )
        return sim

    @staticmethod
    def _record_files(cfg: Config, files: RunDirectory) -> list[Path]:
        """The record files a resume reads: the checkpoint's copies, and the complete files."""
        paths = [files.fields_ckpt, files.fields]
        if cfg.output.grains_interval is not None:
            paths += [files.grains_ckpt, files.grains]
        return paths

    @classmethod
    def _extend(cls, run_dir: Path, cfg: Config, t_end: float, lock: RunLock) -> Simulation:
        """resume(run_dir, t_end): move the run's end to t_end (the run rebuilt once)."""
        lock.release()  # (resume takes it again)
        sim = cls.resume(run_dir, _moving_end=True)
        files = sim.files
        now = sim.dem.time
        if not t_end > now + 0.5 * sim.dem.dt:
            state = "finished" if files.fields.exists() else "checkpointed"
            raise ConfigError(
                f"new end t_end = {t_end:g} s: the run is {state} at t = {now:.6g} s; "
                f"a new end must be later"
            )
        if math.isclose(t_end, cfg.run.t_end, rel_tol=1e-12):
            return sim
        data = config_to_dict(cfg)
        data["run"]["t_end"] = t_end
        new = load_config(data)  # the new end checked like any config value
        check_size(new)  # (its step count, as simulate checks it)
        if files.fields.exists():
            # the final records live on in fields.nc.ckpt (a hard link of fields.nc, or its
            # copy): continue them in fields.nc.part, marked incomplete again
            for writer in sim.writers:
                writer.reopen()
        files.fields.unlink(missing_ok=True)  # (a run that looks complete at its old end
        files.grains.unlink(missing_ok=True)  # never says it is at the new one)
        # the state is the same; only the end (and the config that records it) moved
        sim.cfg = new
        sim.end_step = int(round(t_end / sim.dem.dt))
        for writer in sim.writers:
            writer.schedule.end_step = sim.end_step
        write_text(files.config, sim.identity.header() + config_yaml(new))
        sim._checkpoint_or_stop()  # (config.yaml and the checkpoint name the same end again)
        log.info(
            "end of the run moved from t = %.6g s to %.6g s (at t = %.6g s now)",
            cfg.run.t_end,
            t_end,
            now,
        )
        return sim

    # -- output --------------------------------------------------------------------------
    def wall_time(self) -> float:
        return self.wall_before + time.perf_counter() - self._process_start

    def _write_records(self) -> None:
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
        t0 = time.perf_counter()
        self._checkpoint()
        self.last_checkpoint_seconds = time.perf_counter() - t0

    def _checkpoint(self) -> None:
        files = self.files
        copies = [(writer.path, writer.ckpt) for writer in self.writers]
        write_checkpoint(
            files.checkpoint,
            self.components,
            {
                "run": self.identity.meta(self.cfg),
                "n_field_records": self.n_field_records,
                "n_grain_records": self.n_grain_records,
                "wall_time": self.wall_time(),
            },
            copies,
        )
        self._last_checkpoint = time.perf_counter()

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

    def _checkpoint_or_stop(self) -> None:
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
        self._last_checkpoint = time.perf_counter()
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
                    self._write_records()
                except OSError as exc:
                    raise self._output_error(exc) from None
                if bar is not None:
                    rate = (dem.step_count - s_before) / max(time.perf_counter() - w_before, 1e-9)
                    bar.set_postfix_str(f"{rate:,.0f} steps/s", refresh=False)
                    bar.update(dem.time - t_before)
                if self._stop_signal is not None:
                    self._checkpoint_or_stop()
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
                if (
                    time.perf_counter() - self._last_checkpoint
                    >= self.cfg.output.checkpoint_interval
                ):
                    self._checkpoint_or_stop()
            if bar is not None:
                bar.close()  # before the closing messages
                bar = None
            self._checkpoint_or_stop()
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
