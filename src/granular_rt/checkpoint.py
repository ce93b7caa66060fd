"""A run's checkpoint: the declared state of its components (:mod:`granular_rt.state`), the
run's counters, and copies of its record files up to that moment.

``checkpoint.npz`` holds an array per declared array (``dem/pos``, ``solver/pressure``, ...)
and ``meta``, a JSON string: ``format``, the package ``version``, each component's declared
scalars, the record counts and the wall time so far. Format 2 holds the declared state only;
format 1, written before the components declared theirs, held every attribute, the
coupling's controller and predictor among the coupling's; it is read through
:data:`RENAMED`, its other entries left out.
"""

from __future__ import annotations

import json
import shutil
import zipfile
from contextlib import ExitStack
from pathlib import Path

import numpy as np

from . import __version__
from .atomic import atomic_path
from .errors import FileError
from .state import capture, restore

__all__ = ["FORMAT", "write_checkpoint", "read_checkpoint", "restore_components"]

FORMAT = "granular-rt checkpoint 2"
FORMAT_1 = "granular-rt checkpoint 1"
#: (component, name) of today's checkpoints -> (component, name) where earlier ones kept it
#: (every format 1, and the liquid's last solve interval also in early format-2 ones)
RENAMED = {
    ("solver", "_last_dt"): ("coupling", "_last_dt_fluid"),
    ("predictor", "previous"): ("coupling", "_previous_force_density"),
    ("predictor", "rate"): ("coupling", "_force_density_rate"),
    ("interval", "interval"): ("coupling", "interval"),
    ("interval", "last_interval"): ("coupling", "_last_interval"),
    ("interval", "steps_since_solve"): ("coupling", "_steps_since_solve"),
    ("interval", "reason"): ("coupling", "interval_reason"),
    ("interval", "force_change"): ("coupling", "force_change"),
}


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
        if meta["format"] not in (FORMAT_1, FORMAT):
            raise ValueError(meta["format"])
    except (KeyError, ValueError, TypeError):
        raise FileError(f"{path}: not a granular-rt checkpoint") from None
    _rename_old_entries(arrays, meta["scalars"])
    return arrays, meta


def _rename_old_entries(arrays: dict, scalars: dict) -> None:
    """Entries of earlier checkpoints under today's names (in place; :data:`RENAMED`)."""
    for (part, name), (old_part, old_name) in RENAMED.items():
        if f"{part}/{name}" in arrays or name in scalars.get(part, {}):
            continue
        old_key = f"{old_part}/{old_name}"
        if old_key in arrays:
            arrays[f"{part}/{name}"] = arrays.pop(old_key)
        elif old_name in scalars.get(old_part, {}):
            scalars.setdefault(part, {})[name] = scalars[old_part].pop(old_name)


def restore_components(components: dict, arrays: dict, meta: dict, path: Path) -> None:
    """Set each component's declared state from a checkpoint read by :func:`read_checkpoint`."""
    for name, obj in components.items():
        restore(obj, name, arrays, meta["scalars"], path)
