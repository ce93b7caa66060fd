"""The error a failed pressure solve raises."""

__all__ = ["FluidError"]


class FluidError(RuntimeError):
    """A pressure solve failed (no convergence, non-finite or negative absolute pressure);
    the message names the step, the residual and the cell."""
