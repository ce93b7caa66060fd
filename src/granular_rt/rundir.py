"""A run directory: its files, and its guard (one writer at a time, nothing trusted before
it is checked).

- :class:`RunDirectory`: where each of a run's files lives (``docs/runs.md``).
- :class:`RunLock`: an OS file lock (``fcntl.flock`` on ``run.lock``) held by a simulate or a
  resume for its whole life; a second writer stops at once, naming the holder's pid. The lock
  goes with the process (also on kill -9), so a stale ``run.lock`` file never blocks.
- :func:`check_new_run`: what a ``grt simulate`` into an existing directory may do. The same
  run (its stored config equals the request), complete: nothing to do; the same run, not
  finished: continue it with ``grt resume``; anything else (another config, a config that
  does not load, files that are not a run's) is refused and nothing is touched.
"""

from __future__ import annotations

import errno
import fcntl
import logging
import os
import stat
from dataclasses import dataclass
from pathlib import Path

from .config import Config, ConfigError, config_to_dict, load_config
from .errors import AlreadyComplete, FileError, RunBusy
from .identity import RunIdentity

__all__ = [
    "RunDirectory",
    "RunLock",
    "RunBusy",
    "AlreadyComplete",
    "check_new_run",
    "LOCK_NAME",
    "RUN_LOG",
    "FILE_ONLY",
    "log_to_run_dir",
    "RunLogHandler",
]

LOCK_NAME = "run.lock"
#: the log of runs: run.log in the run directory (:func:`log_to_run_dir`), and the console
RUN_LOG = logging.getLogger("granular_rt.run")
#: a record for run.log only (the caller reports it on the console in one line of its own)
FILE_ONLY = {"file_only": True}


def _open_own(path: Path, flags: int) -> int:
    """A file descriptor of ``path`` opened without following a symlink there (FileError
    naming it if ``path`` is one, or anything but a regular file)."""
    try:
        fd = os.open(path, flags | os.O_CREAT | os.O_NOFOLLOW | os.O_CLOEXEC, 0o644)
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise FileError(
                f"{path}: a symbolic link; a run directory's own files are never links (remove it)"
            ) from None
        raise
    if not stat.S_ISREG(os.fstat(fd).st_mode):
        os.close(fd)
        raise FileError(f"{path}: not a regular file (remove it)")
    return fd


class RunLogHandler(logging.StreamHandler):
    """The handler of a run's run.log (its stream closed with it)."""

    def close(self) -> None:
        try:
            self.flush()
            self.stream.close()
        finally:
            super().close()


def log_to_run_dir(run_dir: Path) -> None:
    """Send the run log to ``run_dir``'s run.log (instead of any earlier run's), appended
    to, never through a symlink."""
    path = RunDirectory(run_dir).log
    stream = os.fdopen(_open_own(path, os.O_WRONLY | os.O_APPEND), "a", encoding="utf-8")
    handler = RunLogHandler(stream)
    handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(message)s"))
    for h in list(RUN_LOG.handlers):
        if isinstance(h, RunLogHandler):
            RUN_LOG.removeHandler(h)
            h.close()
    RUN_LOG.addHandler(handler)
    RUN_LOG.setLevel(logging.INFO)


@dataclass(frozen=True)
class RunDirectory:
    """The files of a run directory: ``config.yaml`` (the effective configuration, written
    first), ``run.log``, ``fields.nc.part`` while running and ``fields.nc`` once complete
    (``grains.nc.part`` / ``grains.nc`` likewise if grains are recorded), ``checkpoint.npz``
    and the records up to it (``fields.nc.ckpt``, ``grains.nc.ckpt``), ``run.lock``, and
    ``stopped.txt`` once a guard or a failed solve has stopped the run (its message)."""

    path: Path

    def __post_init__(self):
        object.__setattr__(self, "path", Path(self.path))

    config = property(lambda self: self.path / "config.yaml")
    log = property(lambda self: self.path / "run.log")
    lock = property(lambda self: self.path / LOCK_NAME)
    fields_part = property(lambda self: self.path / "fields.nc.part")
    fields = property(lambda self: self.path / "fields.nc")
    fields_ckpt = property(lambda self: self.path / "fields.nc.ckpt")
    grains_part = property(lambda self: self.path / "grains.nc.part")
    grains = property(lambda self: self.path / "grains.nc")
    grains_ckpt = property(lambda self: self.path / "grains.nc.ckpt")
    checkpoint = property(lambda self: self.path / "checkpoint.npz")
    stopped = property(lambda self: self.path / "stopped.txt")


class RunLock:
    """The exclusive lock of a run directory (module docstring)."""

    def __init__(self, run_dir: Path):
        self.path = Path(run_dir) / LOCK_NAME
        self._fd: int | None = None

    def acquire(self) -> RunLock:
        fd = _open_own(self.path, os.O_RDWR)  # (not truncated: the holder's pid stays)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            holder = os.pread(fd, 32, 0).decode(errors="replace").strip() or "unknown"
            os.close(fd)
            if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise RunBusy(
                    f"{self.path.parent}: in use by another grt process (pid "
                    f"{holder}); wait for it to end, or stop it first"
                ) from None
            raise
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        self._fd = fd
        return self

    def release(self) -> None:
        if self._fd is not None:
            os.close(self._fd)  # (closing releases the lock)
            self._fd = None

    def __del__(self):
        self.release()


def _differences(a: dict, b: dict) -> list[str]:
    keys = []
    for section in sorted(set(a) | set(b)):
        sa, sb = a.get(section, {}), b.get(section, {})
        keys += [f"{section}.{k}" for k in sorted(set(sa) | set(sb)) if sa.get(k) != sb.get(k)]
    return keys


def check_new_run(cfg: Config, run_dir: Path) -> None:
    """Refuse a new run in ``run_dir`` unless the directory is absent or empty (module
    docstring); raises :class:`AlreadyComplete` when the same run is there, finished."""
    run_dir = Path(run_dir)
    if not str(run_dir).strip():
        raise ConfigError("run directory '': an empty path (give one)")
    if run_dir.exists() and not run_dir.is_dir():
        raise ConfigError(f"run directory {run_dir}: exists and is not a directory")
    if not run_dir.exists():
        return
    entries = sorted(p.name for p in run_dir.iterdir() if p.name != LOCK_NAME)
    if not entries:
        return
    stored_path = run_dir / "config.yaml"
    if not stored_path.exists():
        shown = ", ".join(entries[:4]) + (", ..." if len(entries) > 4 else "")
        raise ConfigError(
            f"run directory {run_dir}: not empty and not a run directory (it holds "
            f"{shown}); choose an empty or new directory"
        )
    RunLock(run_dir).acquire().release()  # a run directory in use is busy, whatever it holds
    try:
        stored = load_config(stored_path)
    except ConfigError as exc:
        raise ConfigError(
            f"run directory {run_dir}: holds a run whose config.yaml does not load "
            f"({exc}); choose another directory"
        ) from None
    RunIdentity.of_config_file(stored_path)  # (a run from before identities: adopt it)
    differ = _differences(config_to_dict(stored), config_to_dict(cfg))
    if differ:
        shown = ", ".join(differ[:5]) + (", ..." if len(differ) > 5 else "")
        raise ConfigError(
            f"run directory {run_dir}: holds another run (its config differs "
            f"in {shown}); choose another directory"
        )
    fields = run_dir / "fields.nc"
    if fields.exists():
        from .io import is_complete

        if is_complete(fields):
            raise AlreadyComplete(fields)
        raise ConfigError(
            f"run directory {run_dir}: holds this run, but its fields.nc is not "
            f"a complete run's file; continue it with 'grt resume {run_dir}'"
        )
    raise ConfigError(
        f"run directory {run_dir}: holds this run, not finished; continue it with "
        f"'grt resume {run_dir}'"
    )
