"""The errors granular-rt raises, in one hierarchy.

``GrtError`` is the base of all. Bad input (``InputError``: a config, a file, an analysis's
data, a sweep) is what the CLI reports as one line with exit code 2; a run that stopped
(``RunError``: a guard of the DEM or a failed pressure solve) exits 1. Each message names the
key, file, step or cell and says what is allowed; none names a command-line flag, so the same
messages serve the library, the CLI and the workflow.
"""

__all__ = [
    "GrtError",
    "InputError",
    "ConfigError",
    "SweepError",
    "FileError",
    "AnalysisError",
    "RunBusy",
    "RunError",
    "DEMError",
    "FluidError",
    "SolveFailed",
    "AlreadyComplete",
]


class GrtError(Exception):
    """Any error of granular-rt."""


class InputError(GrtError, ValueError):
    """Input granular-rt cannot use; the message says which and why."""


class ConfigError(InputError):
    """A configuration key has a bad name, type or value; the message says which and why."""


class SweepError(ConfigError):
    """A workflow sweep config names runs, groups or files that do not fit together."""


class FileError(InputError):
    """A file given to grt is missing, truncated or not what it should be."""


class AnalysisError(InputError):
    """Input an analysis cannot use; the message says which file or variable and why."""


class RunBusy(ConfigError):
    """Another grt process holds the run directory."""


class RunError(GrtError, RuntimeError):
    """A run stopped: a guard fired or a solve failed (the message says which)."""


class DEMError(RunError):
    """A guard of the DEM stopped the run; the message names the step, the grain and the
    value."""


class FluidError(RunError):
    """A pressure solve failed (no convergence, non-finite or negative absolute pressure);
    the message names the step, the residual and the cell."""


class SolveFailed(GrtError, RuntimeError):
    """A linear iteration did not reach its tolerance: ``residual`` (relative) and the worst
    cell (the fluid models turn it into a :class:`FluidError` naming the step)."""

    def __init__(self, message, residual, cell):
        super().__init__(message)
        self.residual = residual
        self.cell = cell


class AlreadyComplete(GrtError):
    """The requested run is in the directory already, complete (nothing to do; not a
    failure)."""

    def __init__(self, fields):
        super().__init__(str(fields))
        self.fields = fields
