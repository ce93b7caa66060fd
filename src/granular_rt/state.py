"""Capture and restore the evolving state of the engine's objects (checkpoints).

Each object declares what its state is: a class attribute ``CHECKPOINT_STATE``, the names of
its attributes that evolve during a run and that a rebuild from the configuration would not
give back (numpy arrays, plain scalars, or None). Nothing else is saved: workspaces,
constants and what follows from the configuration are rebuilt when a run is resumed, so a
buffer added to an object later does not become part of the checkpoint format by accident.
Restoring overwrites the declared attributes of a freshly built object, so that the resumed
run continues bit for bit. A name in ``CHECKPOINT_STATE_ADDED`` was declared later: a
checkpoint written before it is restored without it (the attribute keeps its built value).
"""

from __future__ import annotations

import numpy as np

from .errors import FileError

__all__ = ["capture", "restore", "declared_state"]

_SCALARS = (bool, int, float, str, type(None), np.bool_, np.integer, np.floating)


def _plain(value):
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return float(value)
    return value


def declared_state(obj) -> tuple[str, ...]:
    """The names ``obj``'s class declares as its state."""
    names = getattr(type(obj), "CHECKPOINT_STATE", None)
    if names is None:
        raise TypeError(f"{type(obj).__name__} declares no CHECKPOINT_STATE")
    return names


def capture(obj, prefix: str, arrays: dict, scalars: dict) -> None:
    """Add obj's declared arrays (as ``prefix/name``) and scalars (under ``prefix``)."""
    own = {}
    for name in declared_state(obj):
        value = getattr(obj, name)
        if isinstance(value, np.ndarray):
            arrays[f"{prefix}/{name}"] = value
        elif isinstance(value, _SCALARS):
            own[name] = _plain(value)
        else:
            raise TypeError(
                f"{type(obj).__name__}.{name}: a {type(value).__name__} cannot be "
                f"checkpointed (arrays and plain scalars only)"
            )
    scalars[prefix] = own


def restore(obj, prefix: str, arrays, scalars: dict, path="checkpoint") -> None:
    """Set obj's declared attributes from what :func:`capture` stored under ``prefix``
    (entries a checkpoint holds beyond them, as older formats do, are left out)."""
    own = scalars.get(prefix, {})
    added = getattr(type(obj), "CHECKPOINT_STATE_ADDED", ())
    for name in declared_state(obj):
        key = f"{prefix}/{name}"
        if key in arrays:
            setattr(obj, name, np.array(arrays[key]))
        elif name in own:
            setattr(obj, name, own[name])
        elif name in added:
            continue  # declared after the checkpoint was written: as built
        else:
            raise FileError(f"{path}: holds no {key} (a checkpoint of another version)")
