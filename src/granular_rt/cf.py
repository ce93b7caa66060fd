"""What every NetCDF file of the package says about its time coordinate (CF-1.8).

Model time is seconds since the release of the pack: a duration with no calendar date, so
its units are "s" and not CF's "seconds since <date>" (the one finding of the CF checker
that stays, docs/runs.md: a made-up epoch would turn every reader's times into dates)."""

from __future__ import annotations

import numpy as np

__all__ = ["TIME_ATTRS", "time_coord"]

TIME_ATTRS = {"units": "s", "standard_name": "time"}


def time_coord(values, long_name: str = "time since the release of the pack"):
    """The ``time`` coordinate of an xarray dataset: (dims, values, attrs)."""
    return ("time", np.asarray(values, dtype=np.float64), {**TIME_ATTRS, "long_name": long_name})
