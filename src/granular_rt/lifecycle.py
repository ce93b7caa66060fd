"""How a :class:`~granular_rt.simulation.Simulation` comes to be: a new run (:func:`start`:
the pack, the fluid at t = 0, the first records and checkpoint), a run continued from its
last checkpoint (:func:`resume`, after every check of the run directory's identity:
:mod:`granular_rt.identity`), and a run whose end moves (:func:`extend`). Each takes the
class it builds (``cls``), as ``Simulation.start`` and ``Simulation.resume`` pass it.
"""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import TYPE_CHECKING

from . import __version__
from .atomic import write_text
from .checkpoint import read_checkpoint, restore_components
from .config import Config, ConfigError, config_to_dict, config_yaml, load_config
from .dem import DEMError
from .errors import RunError
from .fluid import FluidError
from .identity import RunIdentity
from .io import FileError, read_attrs
from .model import coupling_from_config, dem_from_config, derive
from .packing import prepare_pack
from .preflight import check_writable
from .progress import settling_progress
from .rundir import RUN_LOG as log
from .rundir import RunDirectory, RunLock, check_new_run, log_to_run_dir

if TYPE_CHECKING:
    from .simulation import Simulation

__all__ = ["start", "resume", "extend", "prepare", "begin", "record_files"]


def start(cls, cfg: Config, run_dir: Path, progress: bool = False) -> Simulation:
    """Prepare the pack and the run directory, which must be new or empty
    (:func:`rundir.check_new_run`: the same run there, complete, raises
    :class:`rundir.AlreadyComplete`); the directory is locked for the run's life.
    ``progress``: a bar for the settling of the pack on a terminal."""
    run_dir = Path(run_dir)
    derived = derive(cfg)  # (and its checks: time step, steps, memory), before any output
    check_new_run(cfg, run_dir)
    check_writable(run_dir)
    state = prepare(cfg, progress, derived)  # (nothing written yet: a config that cannot run is a
    run_dir.mkdir(parents=True, exist_ok=True)  # bad config, and leaves no directory)
    lock = RunLock(run_dir).acquire()
    check_new_run(cfg, run_dir)  # again, now that nobody else can write there
    log_to_run_dir(run_dir)
    identity = RunIdentity.new(cfg, state[1].n_grains)
    log.info("granular-rt %s: new run %s in %s", __version__, identity.run_id, run_dir)
    write_text(RunDirectory(run_dir).config, identity.header() + config_yaml(cfg))
    return begin(cls, cfg, run_dir, lock, identity, state)


def prepare(cfg: Config, progress: bool = False, derived=None):
    """The pack and the fluid at t = 0, in memory: (dem, pack info, coupling, seconds).
    What fails here is the configuration's fault (a ConfigError). ``derived``: the config's
    record (:func:`granular_rt.model.derive`, made here if None)."""
    t0 = time.perf_counter()
    derived = derived or derive(cfg)
    try:
        with settling_progress(enabled=progress) as settling:
            dem, info = prepare_pack(cfg, derived, progress=settling)
        coupling = coupling_from_config(cfg, dem, derived)
    except (DEMError, FluidError) as exc:
        raise ConfigError(f"the configuration cannot run: at t = 0, {exc}") from None
    return dem, info, coupling, time.perf_counter() - t0


def begin(
    cls, cfg: Config, run_dir: Path, lock: RunLock, identity: RunIdentity, state=None
) -> Simulation:
    """Write the run's first records and checkpoint (t = 0) from ``state``
    (:func:`prepare`'s, made here if None); the run directory holds its config.yaml
    already, and ``lock``."""
    dem, info, coupling, seconds = state or prepare(cfg)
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
        info.derived.normal_stiffness,
        info.derived.time_step,
        info.settle_steps,
        seconds,
    )
    sim = cls(cfg, run_dir, dem, coupling, identity, info.derived)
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
    sim.field_writer.create(cfg, g, sim.run_attrs())
    if sim.grain_writer is not None:
        sim.grain_writer.create(cfg, dem, sim.run_attrs())
    sim.write_records()
    sim.checkpoint()
    return sim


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
        return extend(cls, files.path, cfg, float(t_end), lock)
    try:
        arrays, meta = read_checkpoint(files.checkpoint)
    except FileNotFoundError:
        identity.check_config(cfg, files.config)
        derive(cfg)  # (every check of a new run's)
        if files.fields.exists():
            raise FileError(f"{files.checkpoint}: no checkpoint to resume from") from None
        # stopped before its first checkpoint (while its pack was built): nothing was
        # computed that a new start from the stored config would not give again
        log_to_run_dir(files.path)
        log.info(
            "no checkpoint: the run stopped before its first one; starting it again "
            "from its config.yaml"
        )
        return begin(cls, cfg, files.path, lock, identity)
    identity.check_checkpoint(meta, len(arrays.get("dem/pos", ())), files.checkpoint)
    identity.check_config(cfg, files.config, meta["run"].get("config"))
    if not _moving_end:
        identity.check_end(cfg, meta, files.config)
    for writer in record_files(cfg, files):
        if writer.exists():
            identity.check_records(read_attrs(writer), writer)
    derived = derive(cfg)  # (every check of a new run's)
    log_to_run_dir(files.path)
    dem = dem_from_config(cfg, arrays["dem/pos"], arrays["dem/diameter"], derived)
    coupling = coupling_from_config(cfg, dem, derived)  # (it sets the DEM's external force)
    sim = cls(cfg, files.path, dem, coupling, identity, derived)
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


def record_files(cfg: Config, files: RunDirectory) -> list[Path]:
    """The record files a resume reads: the checkpoint's copies, and the complete files."""
    paths = [files.fields_ckpt, files.fields]
    if cfg.output.grains_interval is not None:
        paths += [files.grains_ckpt, files.grains]
    return paths


def extend(cls, run_dir: Path, cfg: Config, t_end: float, lock: RunLock) -> Simulation:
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
    derived = derive(new)  # (its step count, as simulate checks it)
    if files.fields.exists():
        # the final records live on in fields.nc.ckpt (a hard link of fields.nc, or its
        # copy): continue them in fields.nc.part, marked incomplete again
        for writer in sim.writers:
            writer.reopen()
    files.fields.unlink(missing_ok=True)  # (a run that looks complete at its old end
    files.grains.unlink(missing_ok=True)  # never says it is at the new one)
    # the state is the same; only the end (and the config that records it) moved
    sim.cfg, sim.derived = new, derived
    sim.end_step = derived.steps
    for writer in sim.writers:
        writer.schedule.end_step = sim.end_step
    write_text(files.config, sim.identity.header() + config_yaml(new))
    sim.checkpoint_or_stop()  # (config.yaml and the checkpoint name the same end again)
    log.info(
        "end of the run moved from t = %.6g s to %.6g s (at t = %.6g s now)",
        cfg.run.t_end,
        t_end,
        now,
    )
    return sim
