"""Periodic-box helpers shared by the kernels, and the flat views they index.

Positions are kept wrapped into [0, W) and no grain moves by W in a step, so the minimum
image and the wrap are one compare each. They are written as compares on purpose: LLVM
if-converts a ``if periodic:`` branch, and the textbook ``dx - W rint(dx / W)`` then costs
a division for every pair even in a box with walls (it was ~40 % of the force loop).
Callers pass ``half_w = W/2`` (or ``inf`` without periodicity) and ``wrap_lo, wrap_hi =
0, W`` (or ``-inf, inf``).
"""

from __future__ import annotations

from numba import njit

__all__ = ["min_image", "wrap", "flat", "flat_motion"]


@njit(inline="always", cache=True)
def min_image(dx, box_w, half_w):
    """Shortest periodic separation of a separation |dx| < 1.5 W [m]."""
    if dx > half_w:
        return dx - box_w
    if dx < -half_w:
        return dx + box_w
    return dx


@njit(inline="always", cache=True)
def wrap(x, box_w, wrap_lo, wrap_hi):
    """Position wrapped into [0, W) for -W <= x < 2W [m]."""
    if x >= wrap_hi:
        return x - box_w
    if x < wrap_lo:
        return x + box_w
    return x


@njit(inline="always", cache=True)
def flat(a):
    """A C-contiguous array as its 1D view (the kernels index flat arrays with unsigned
    indices: no wrap-around code)."""
    return a.reshape(a.size)


@njit(inline="always", cache=True)
def flat_motion(g):
    """The grains' positions, half-step and predicted velocities and forces of the bundle
    ``g`` as flat views (x, v, vp, f): grain i's x and y are at 2 i and 2 i + 1."""
    return flat(g.pos), flat(g.vel), flat(g.vel_pred), flat(g.force)
