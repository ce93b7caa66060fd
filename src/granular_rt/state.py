"""Capture and restore the complete numerical state of engine objects (checkpoints).

Every numpy array and every plain scalar attribute of an object is captured; other
attributes (the box, the contact law, grids, solvers' workspaces) are rebuilt from the
configuration when a run is resumed and must not carry state. Restoring overwrites the
attributes of a freshly built object, so that the resumed run continues bit for bit.
"""

from __future__ import annotations

import numpy as np

__all__ = ["capture", "restore"]

_SCALARS = (bool, int, float, str, type(None), np.bool_, np.integer, np.floating)


def _plain(value):
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return float(value)
    return value


def capture(obj, prefix: str, arrays: dict, scalars: dict) -> None:
    """Add obj's arrays (as ``prefix/name``) and scalars (under ``prefix``) to the dicts."""
    own = {}
    for name, value in vars(obj).items():
        if isinstance(value, np.ndarray):
            arrays[f"{prefix}/{name}"] = value
        elif isinstance(value, _SCALARS):
            own[name] = _plain(value)
    scalars[prefix] = own


def restore(obj, prefix: str, arrays, scalars: dict) -> None:
    """Set obj's attributes from what :func:`capture` stored under ``prefix``."""
    head = prefix + "/"
    for key in arrays:
        if key.startswith(head):
            setattr(obj, key[len(head):], np.array(arrays[key]))
    for name, value in scalars[prefix].items():
        setattr(obj, name, value)
