"""A run of the experiment's protocol: pack, release, coupled grains and fluid to t_end, with
output on a simulated-time schedule, checkpoints on a wall-time schedule, a progress bar,
logging and clean stops (DESIGN sections 4-6).

A run directory holds:

- ``config.yaml``: the effective configuration (written first, after validation);
- ``run.log``: what the run did;
- ``fields.nc.part`` while running, renamed ``fields.nc`` when the run is complete;
- ``grains.nc.part`` / ``grains.nc`` likewise, if ``output.grains_interval`` is set;
- ``checkpoint.npz`` (the full state) and ``fields.nc.ckpt`` (the records up to it).

The run advances in segments that end at fixed steps (every ``SEGMENT_STEPS`` steps and at
every output step); checkpoints are taken only at segment ends and never change the state,
so with a fixed thread count a run that is interrupted at any point (even by kill -9) and
resumed from its last checkpoint ends with fields bit-identical to an uninterrupted run.
"""

from __future__ import annotations

import json
import logging
import math
import os
import shutil
import signal
import time
import zipfile
from contextlib import ExitStack
from pathlib import Path

import numpy as np

from . import __version__
from .atomic import atomic_path, write_text
from .config import Config, ConfigError, config_to_dict, config_yaml, load_config, load_run_config
from .coupling import FluidCoupling
from .dem import DEMError
from .errors import RunError
from .fluid import FluidError, PressureGrid, deposit
from .io import (
    FieldsFile,
    FileError,
    GrainsFile,
    Grid,
    allow_concurrent_access,
    complete,
    copy_records,
    mark_incomplete,
)
from .packing import contact_law_from_config, dem_from_config, prepare_pack
from .progress import settling_progress, time_bar
from .rundir import RunLock, check_new_run
from .state import capture, restore

__all__ = ["Simulation", "RunError", "SEGMENT_STEPS"]

SEGMENT_STEPS = 500
CHECKPOINT_FORMAT = "granular-rt checkpoint 1"

log = logging.getLogger("granular_rt.run")
#: a record for run.log only (the caller reports it on the console in one line of its own)
FILE_ONLY = {"file_only": True}



class Simulation:
    """One run in its directory. Build with :meth:`start` or :meth:`resume`, then
    :meth:`run`."""

    def __init__(self, cfg: Config, run_dir: Path, dem, coupling: FluidCoupling):
        allow_concurrent_access()  # (readers of fields.nc.part must not block the run)
        self.cfg = cfg
        self.run_dir = Path(run_dir)
        self.dem = dem
        self.coupling = coupling
        d = cfg.grains.diameter
        w, h = cfg.domain.width_d * d, cfg.domain.height_d * d
        self.analysis_grid = PressureGrid.for_box(w, h, cfg.output.analysis_cell * d,
                                                  cfg.domain.periodic_x)
        self.end_step = int(round(cfg.run.t_end / dem.dt))
        self.n_field_records = 0
        self.n_grain_records = 0
        # the nominal indices k of the next records (due at step round(k interval / dt)): the
        # record counts, except after a final record at an end between two nominal times
        self._next_field = 0
        self._next_grain = 0
        self.wall_before = 0.0  # wall time of earlier sessions [s]
        self._stop_signal = None
        self.lock: RunLock | None = None  # the run directory's, held for the run's life
        self._session_start = time.perf_counter()
        self._last_checkpoint = self._session_start

    # -- files ---------------------------------------------------------------------------
    @property
    def fields_part(self) -> Path:
        return self.run_dir / "fields.nc.part"

    @property
    def fields_final(self) -> Path:
        return self.run_dir / "fields.nc"

    @property
    def grains_part(self) -> Path:
        return self.run_dir / "grains.nc.part"

    @property
    def checkpoint_path(self) -> Path:
        return self.run_dir / "checkpoint.npz"

    def _extra_attrs(self) -> dict:
        c = self.coupling
        g = c.grid
        a = self.analysis_grid
        return {"grid_pressure": f"{g.nx} x {g.ny} cells of {g.dx:.6g} x {g.dy:.6g} m",
                "grid_analysis": f"{a.nx} x {a.ny} cells of {a.dx:.6g} x {a.dy:.6g} m",
                "coupling": ("fixed interval of "
                             f"{c.fixed_interval} DEM steps" if c.fixed_interval else
                             f"adaptive: grain travel <= {c.max_travel:g} d, seepage-force "
                             f"change <= {c.max_force_change:g} of the buoyant weight "
                             "between solves") + (
                                 "; the seepage force follows its trend between solves"
                                 if c.predictor == "trend" else
                                 "; the seepage force is held between solves"),
                "dem_time_step": self.dem.dt}

    # -- schedule ------------------------------------------------------------------------
    def _index_after(self, step: int, interval: float) -> int:
        """The first nominal record index whose step lies after ``step``."""
        dt = self.dem.dt
        k = max(0, int(step * dt / interval) - 1)
        while int(round(k * interval / dt)) <= step:
            k += 1
        return k

    def _schedule_after_checkpoint(self) -> None:
        """Every record due at or before the checkpoint's step has been written."""
        step = self.dem.step_count
        self._next_field = self._index_after(step, self.cfg.output.field_interval)
        if self.cfg.output.grains_interval is not None:
            self._next_grain = self._index_after(step, self.cfg.output.grains_interval)

    def _field_step(self, k: int) -> int:
        return min(int(round(k * self.cfg.output.field_interval / self.dem.dt)),
                   self.end_step)

    def _grain_step(self, k: int) -> int | None:
        gi = self.cfg.output.grains_interval
        if gi is None:
            return None
        return min(int(round(k * gi / self.dem.dt)), self.end_step)

    # -- start / resume ------------------------------------------------------------------
    @classmethod
    def start(cls, cfg: Config, run_dir: Path, progress: bool = False) -> Simulation:
        """Prepare the pack and the run directory, which must be new or empty
        (:func:`rundir.check_new_run`: the same run there, complete, raises
        :class:`rundir.AlreadyComplete`); the directory is locked for the run's life.
        ``progress``: a bar for the settling of the pack on a terminal."""
        run_dir = Path(run_dir)
        _check_size(cfg)  # the derived checks (time step, steps, memory), before any output
        check_new_run(cfg, run_dir)
        _check_writable(run_dir)
        state = cls._prepare(cfg, progress)  # (nothing written yet: a config that cannot run is a
        run_dir.mkdir(parents=True, exist_ok=True)  # bad config, and leaves no directory)
        lock = RunLock(run_dir).acquire()
        check_new_run(cfg, run_dir)  # again, now that nobody else can write there
        _setup_log(run_dir)
        log.info("granular-rt %s: new run in %s", __version__, run_dir)
        write_text(run_dir / "config.yaml", config_yaml(cfg))
        return cls._begin(cfg, run_dir, lock, state)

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
    def _begin(cls, cfg: Config, run_dir: Path, lock: RunLock, state=None) -> Simulation:
        """Write the run's first records and checkpoint (t = 0) from ``state``
        (:meth:`_prepare`'s, made here if None); the run directory holds its config.yaml
        already, and ``lock``."""
        dem, info, coupling, seconds = state or cls._prepare(cfg)
        log.info("pack: %d grains, 2D solid fraction %.3f, k_n = %.4g N/m, dt = %.4g s, "
                 "settled in %d steps (%.1f s)", info.n_grains, info.solid_fraction, info.k_n,
                 info.dt, info.settle_steps, seconds)
        sim = cls(cfg, run_dir, dem, coupling)
        sim.lock = lock
        g = coupling.grid
        log.info("fluid: %s (%s), pressure grid %d x %d, coupling %s", cfg.fluid.name,
                 "compressible" if cfg.fluid.compressible else "incompressible", g.nx, g.ny,
                 sim._extra_attrs()["coupling"])
        FieldsFile.create(sim.fields_part, cfg, Grid(sim.analysis_grid.x,
                                                     sim.analysis_grid.y),
                          Grid(g.x, g.y), sim._extra_attrs())
        if cfg.output.grains_interval is not None:
            GrainsFile.create(sim.grains_part, cfg, dem.diameter[np.argsort(dem.grain_id)],
                              sim._extra_attrs())
        sim._write_records()
        sim.checkpoint()
        return sim

    @classmethod
    def resume(cls, run_dir: Path, t_end: float | None = None) -> Simulation:
        """Rebuild a run from its last checkpoint. ``t_end`` [s]: a new end time, later than
        the checkpoint's (a finished run is then extended: its records go back to
        fields.nc.part, and fields.nc is removed only once they are there). A run stopped before
        its first checkpoint (while its pack was built) is started again from its config."""
        run_dir = Path(run_dir)
        if not (run_dir / "config.yaml").exists():
            raise FileError(f"{run_dir}: not a run directory (no config.yaml)")
        load_run_config(run_dir / "config.yaml")  # (a directory that is no run stays as it is)
        lock = RunLock(run_dir).acquire()
        cfg = load_run_config(run_dir / "config.yaml")  # (as the lock's holder found it)
        if t_end is not None:
            return cls._extend(run_dir, cfg, float(t_end), lock)
        path = run_dir / "checkpoint.npz"
        try:
            with np.load(path, allow_pickle=False) as z:
                arrays = {k: z[k] for k in z.files}
        except FileNotFoundError:
            if (run_dir / "fields.nc").exists():
                raise FileError(f"{path}: no checkpoint to resume from") from None
            # stopped before its first checkpoint (while its pack was built): nothing was
            # computed that a new start from the stored config would not give again
            _setup_log(run_dir)
            log.info("no checkpoint: the run stopped before its first one; starting it again "
                     "from its config.yaml")
            return cls._begin(cfg, run_dir, lock)
        except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
            raise FileError(f"{path}: not a readable checkpoint ({exc})") from None
        try:
            meta = json.loads(str(arrays.pop("meta")))
            assert meta["format"] == CHECKPOINT_FORMAT
        except (KeyError, ValueError, AssertionError):
            raise FileError(f"{path}: not a granular-rt checkpoint") from None
        _setup_log(run_dir)
        dem = dem_from_config(cfg, arrays["dem/pos"], arrays["dem/diameter"])
        coupling = FluidCoupling.from_config(cfg, dem)  # (it sets the DEM's external force)
        restore(dem, "dem", arrays, meta["scalars"])
        dem.derive_list_arrays()
        restore(coupling, "coupling", arrays, meta["scalars"])
        restore(coupling.solver, "solver", arrays, meta["scalars"])
        restore(coupling.deposit, "deposit", arrays, meta["scalars"])
        sim = cls(cfg, run_dir, dem, coupling)
        sim.lock = lock
        sim.n_field_records = meta["n_field_records"]
        sim.n_grain_records = meta["n_grain_records"]
        sim._schedule_after_checkpoint()
        sim.wall_before = meta["wall_time"]
        if sim.fields_final.exists():
            return sim  # complete: run() has nothing to do
        copy_records(run_dir / "fields.nc.ckpt", sim.fields_part, sim.n_field_records)
        if cfg.output.grains_interval is not None:
            copy_records(run_dir / "grains.nc.ckpt", sim.grains_part, sim.n_grain_records)
        log.info("resumed at step %d (t = %.6g s) with %d records", dem.step_count, dem.time,
                 sim.n_field_records)
        return sim

    @classmethod
    def _extend(cls, run_dir: Path, cfg: Config, t_end: float, lock: RunLock) -> Simulation:
        """resume(run_dir, t_end): move the run's end to t_end (the run rebuilt once)."""
        lock.release()  # (resume takes it again)
        sim = cls.resume(run_dir)
        now = sim.dem.time
        if not t_end > now + 0.5 * sim.dem.dt:
            state = "finished" if sim.fields_final.exists() else "checkpointed"
            raise ConfigError(f"--t-end {t_end:g} s: the run is {state} at t = {now:.6g} s; "
                              f"a new end must be later")
        if math.isclose(t_end, cfg.run.t_end, rel_tol=1e-12):
            return sim
        data = config_to_dict(cfg)
        data["run"]["t_end"] = t_end
        new = load_config(data)  # the new end checked like any config value
        if sim.fields_final.exists():
            # the final records live on in fields.nc.ckpt (a hard link of fields.nc, or its
            # copy): continue them in fields.nc.part, marked incomplete again
            copy_records(run_dir / "fields.nc.ckpt", sim.fields_part, sim.n_field_records)
            mark_incomplete(sim.fields_part)
            if cfg.output.grains_interval is not None:
                copy_records(run_dir / "grains.nc.ckpt", sim.grains_part, sim.n_grain_records)
                mark_incomplete(sim.grains_part)
        write_text(run_dir / "config.yaml",
                           config_yaml(new))
        for name in ("fields.nc", "grains.nc"):
            (run_dir / name).unlink(missing_ok=True)
        log.info("end of the run moved from t = %.6g s to %.6g s (at t = %.6g s now)",
                 cfg.run.t_end, t_end, now)
        # the state is the same; only the end (and the config that records it) moved
        sim.cfg = new
        sim.end_step = int(round(t_end / sim.dem.dt))
        return sim

    # -- output --------------------------------------------------------------------------
    def solid_fraction(self) -> np.ndarray:
        """2D solid fraction on the analysis grid, (ny, nx)."""
        g = self.analysis_grid
        dep = deposit(g, self.dem.pos, self.dem.vel, self.dem.diameter)
        return dep.area_fraction.reshape(g.ny, g.nx)

    def wall_time(self) -> float:
        return self.wall_before + time.perf_counter() - self._session_start

    def _write_records(self) -> None:
        """Write the records due at the current step."""
        dem = self.dem
        step = dem.step_count
        if self._field_step(self._next_field) <= step:
            diag = {"kinetic_energy": dem.kinetic_energy(),
                    "max_overlap": dem.max_overlap() / self.cfg.grains.diameter,
                    "fluid_mass": self.coupling.fluid_mass(),
                    "n_grains": dem.n_grains,
                    "wall_time": self.wall_time(),
                    "coupling_interval": self.coupling.interval}
            self.n_field_records = FieldsFile(self.fields_part).append(
                dem.time, self.solid_fraction(), self.coupling.pressure, diag)
            self._next_field += 1
        gs = self._grain_step(self._next_grain)
        if gs is not None and gs <= step:
            order = np.argsort(dem.grain_id)
            self.n_grain_records = GrainsFile(self.grains_part).append(
                dem.time, dem.pos[order], dem.vel[order])
            self._next_grain += 1

    def _next_stop(self) -> int:
        step = self.dem.step_count
        stops = [self.end_step, (step // SEGMENT_STEPS + 1) * SEGMENT_STEPS,
                 self._field_step(self._next_field)]
        gs = self._grain_step(self._next_grain)
        if gs is not None:
            stops.append(gs)
        return min(s for s in stops if s > step) if any(s > step for s in stops) else step

    # -- checkpoints ---------------------------------------------------------------------
    def checkpoint(self) -> None:
        """Write the full state and the records so far (atomically, records first)."""
        t0 = time.perf_counter()
        self._checkpoint()
        self.last_checkpoint_seconds = time.perf_counter() - t0

    def _checkpoint(self) -> None:
        arrays, scalars = {}, {}
        capture(self.dem, "dem", arrays, scalars)
        capture(self.coupling, "coupling", arrays, scalars)
        capture(self.coupling.solver, "solver", arrays, scalars)
        capture(self.coupling.deposit, "deposit", arrays, scalars)
        meta = {"format": CHECKPOINT_FORMAT, "version": __version__, "scalars": scalars,
                "n_field_records": self.n_field_records,
                "n_grain_records": self.n_grain_records,
                "wall_time": self.wall_time()}
        rd = self.run_dir
        copies = [(self.fields_part, rd / "fields.nc.ckpt")]
        if self.cfg.output.grains_interval is not None:
            copies.append((self.grains_part, rd / "grains.nc.ckpt"))
        # the records' copies are renamed before the checkpoint that counts them (a failed
        # write leaves the last good checkpoint and its copies alone)
        with ExitStack() as stack:
            tmp = stack.enter_context(atomic_path(self.checkpoint_path))
            for src, dst in copies:
                shutil.copyfile(src, stack.enter_context(atomic_path(dst)))
            np.savez(tmp, meta=np.array(json.dumps(meta)), **arrays)
        self._last_checkpoint = time.perf_counter()

    def _output_error(self, exc: OSError) -> RunError:
        """A failed write (disk full, read-only, gone): said in run.log if it can be, and
        one line for the caller; the last checkpoint and its records stay."""
        what = f"{exc.filename or self.run_dir}: {exc.strerror or exc}"
        try:
            log.error("stopped: writing output failed (%s)", what, extra=FILE_ONLY)
        except OSError:
            pass
        return RunError(f"writing output failed ({what}). The last checkpoint and the "
                        f"records up to it are kept in {self.run_dir}; free space, then "
                        f"'grt resume {self.run_dir}'")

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
        self._session_start = time.perf_counter()
        if self.fields_final.exists():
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
                    raise RunError(f"{exc}. The last checkpoint (step <= {dem.step_count}) "
                                   f"and the {self.n_field_records} records written so far "
                                   f"are kept in {self.run_dir}") from None
                try:
                    self._write_records()
                except OSError as exc:
                    raise self._output_error(exc) from None
                if bar is not None:
                    rate = (dem.step_count - s_before) / max(time.perf_counter() - w_before,
                                                             1e-9)
                    bar.set_postfix_str(f"{rate:,.0f} steps/s", refresh=False)
                    bar.update(dem.time - t_before)
                if self._stop_signal is not None:
                    self._checkpoint_or_stop()
                    name = signal.Signals(self._stop_signal).name
                    log.warning("%s: checkpoint written at step %d (t = %.6g s); continue "
                                "with 'grt resume %s'", name, dem.step_count, dem.time,
                                self.run_dir)
                    return 128 + int(self._stop_signal)
                if time.perf_counter() - self._last_checkpoint \
                        >= self.cfg.output.checkpoint_interval:
                    self._checkpoint_or_stop()
            if bar is not None:
                bar.close()  # before the closing messages
                bar = None
            self._checkpoint_or_stop()
            complete(self.fields_part, self.fields_final, wall_time_total=self.wall_time(),
                     fluid_wall_time=self.coupling.solver_time,
                     n_fluid_solves=self.coupling.n_solves, n_dem_steps=dem.step_count)
            if self.cfg.output.grains_interval is not None:
                complete(self.grains_part, self.run_dir / "grains.nc")
            # the records of the final checkpoint become the final files themselves (a hard
            # link, no copy): if a workflow manager removes fields.nc after all (a job killed
            # just as it ended), resume rebuilds it from them at once
            finals = [("fields.nc", "fields.nc.ckpt")]
            if self.cfg.output.grains_interval is not None:
                finals.append(("grains.nc", "grains.nc.ckpt"))
            for final, ckpt in finals:
                _link_or_copy(self.run_dir / final, self.run_dir / ckpt)
            log.info("complete: t = %.6g s in %d steps and %d fluid solves, %.1f s wall (the "
                     "fluid %.1f s, %.0f %%) -> %s", dem.time, dem.step_count,
                     self.coupling.n_solves, self.wall_time(), self.coupling.solver_time,
                     100 * self.coupling.solver_time / max(self.wall_time(), 1e-9),
                     self.fields_final)
            return 0
        finally:
            if bar is not None:
                bar.close()
            for s, h in old.items():
                signal.signal(s, h)


#: a conservative peak memory per grain and per grid cell [bytes] (the DEM holds ~410 bytes a
#: grain and peaks at 0.58 GB for 10^6 grains; packing and fluid add less than as much again)
BYTES_PER_GRAIN = 2000
BYTES_PER_CELL = 400


def _check_size(cfg: Config) -> None:
    """Refuse, before any work, a run whose step count or memory is out of reach: t_end / dt
    above numerics.max_steps, or an estimated peak memory above what the machine has free."""
    _, dt, _ = contact_law_from_config(cfg)
    steps = cfg.run.t_end / dt
    if steps > cfg.numerics.max_steps:
        raise ConfigError(f"run.t_end = {cfg.run.t_end:g} s at dt = {dt:.3g} s is {steps:.3g} "
                          f"DEM steps, above numerics.max_steps = {cfg.numerics.max_steps:g} "
                          "(raise it to run that long)")
    dom = cfg.domain
    grains = dom.width_d * dom.pack_height_d * 1.05  # a 2D solid fraction of ~0.82
    cells = dom.width_d * dom.height_d * (1.0 / cfg.output.analysis_cell ** 2
                                          + 2.0 / cfg.numerics.pressure_cell ** 2)
    need = grains * BYTES_PER_GRAIN + cells * BYTES_PER_CELL
    free = _available_memory()
    if free is not None and need > 0.9 * free:
        raise ConfigError(f"domain {dom.width_d:g} d x {dom.height_d:g} d ({grains:.3g} grains): "
                          f"the run needs ~{need / 2**30:.3g} GiB, {free / 2**30:.3g} GiB are "
                          "free here")


def _available_memory() -> float | None:
    """The memory available to new work [bytes] (Linux's MemAvailable; None elsewhere)."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024
    except OSError:
        return None
    return None


def _check_writable(run_dir: Path) -> None:
    """Fail before any work where the run directory cannot be made or written (a
    PermissionError or NotADirectoryError naming it: exit 1)."""
    place = run_dir.resolve()
    while not place.exists():
        place = place.parent
    if not place.is_dir():
        raise NotADirectoryError(20, "a file is in the way of the run directory", str(place))
    if not os.access(place, os.W_OK | os.X_OK):
        raise PermissionError(13, "not writable, cannot hold the run directory", str(place))


def _link_or_copy(src: Path, dst: Path) -> None:
    with atomic_path(dst) as tmp:
        try:
            os.link(src, tmp)
        except OSError:
            shutil.copyfile(src, tmp)


def _setup_log(run_dir: Path) -> None:
    handler = logging.FileHandler(run_dir / "run.log")
    handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(message)s"))
    for h in list(log.handlers):
        if isinstance(h, logging.FileHandler):
            log.removeHandler(h)
            h.close()
    log.addHandler(handler)
    log.setLevel(logging.INFO)

