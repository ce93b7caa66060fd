"""A run's checkpoint: the declared state of its components (:mod:`granular_rt.state`), the
run's counters, and copies of its record files up to that moment.

``checkpoint.npz`` holds an array per declared array (``dem/pos``, ``solver/pressure``, ...)
and ``meta``, a JSON string: ``format``, the package ``version``, the run's identity
(``run``: :meth:`granular_rt.identity.RunIdentity.meta`), each component's declared scalars,
the record counts and the wall time so far. Earlier formats (1 and 2, without the run's
identity) are refused: nothing in them shows whose run they are.
"""

from __future__ import annotations

import json
import shutil
import time
import zipfile
from contextlib import ExitStack
from pathlib import Path

import numpy as np

from . import __version__
from .atomic import atomic_path
from .errors import FileError
from .state import capture, restore

__all__ = ["FORMAT", "Checkpointer", "write_checkpoint", "read_checkpoint", "restore_components"]

FORMAT = "granular-rt checkpoint 3"


class Checkpointer:
    """A run's checkpoints on their own schedule: due every ``interval`` seconds of wall
    time (the run asks at the end of each segment), and written at the end and on a stop
    whatever the clock says; each with the records up to it."""

    def __init__(self, path: Path, interval: float):
        self.path, self.interval = Path(path), float(interval)
        self.last_seconds = 0.0  # how long the last write took [s]
        self.restart()

    def restart(self) -> None:
        """Count the interval from now (a process's start)."""
        self._last = time.perf_counter()

    def due(self) -> bool:
        return time.perf_counter() - self._last >= self.interval

    def write(self, components: dict, meta: dict, copies: list[tuple[Path, Path]]) -> None:
        """:func:`write_checkpoint`, and the interval counted from its end."""
        t0 = time.perf_counter()
        write_checkpoint(self.path, components, meta, copies)
        self._last = time.perf_counter()
        self.last_seconds = self._last - t0


def write_checkpoint(
    path: Path, components: dict, meta: dict, copies: list[tuple[Path, Path]]
) -> None:
    """Write ``components``' state (name -> object) and ``meta`` to ``path``, and each
    (source, copy) of ``copies``. The copies are renamed into place before the checkpoint
    that counts their records, and a failed write leaves the last good checkpoint and its
    copies alone."""
    arrays, scalars = {}, {}
    for name, obj in components.items():
        capture(obj, name, arrays, scalars)
    meta = {"format": FORMAT, "version": __version__, "scalars": scalars, **meta}
    with ExitStack() as stack:
        tmp = stack.enter_context(atomic_path(path))
        for src, dst in copies:
            shutil.copyfile(src, stack.enter_context(atomic_path(dst)))
        np.savez(tmp, meta=np.array(json.dumps(meta)), **arrays)


def read_checkpoint(path: Path) -> tuple[dict, dict]:
    """(arrays, meta) of a checkpoint; FileNotFoundError if there is none, FileError if it
    is not a readable granular-rt checkpoint."""
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except FileNotFoundError:
        raise
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
        raise FileError(f"{path}: not a readable checkpoint ({exc})") from None
    try:
        meta = json.loads(str(arrays.pop("meta")))
        fmt = meta["format"]
    except (KeyError, ValueError, TypeError):
        raise FileError(f"{path}: not a granular-rt checkpoint") from None
    if fmt != FORMAT:
        raise FileError(
            f"{path}: a '{fmt}', written before checkpoints carried their run's identity "
            f"(this code reads '{FORMAT}'); 'grt adopt {path.parent}' checks that its run's "
            "files agree and gives them one"
        )
    return arrays, meta


def restore_components(components: dict, arrays: dict, meta: dict, path: Path) -> None:
    """Set each component's declared state from a checkpoint read by :func:`read_checkpoint`."""
    for name, obj in components.items():
        restore(obj, name, arrays, meta["scalars"], path)
