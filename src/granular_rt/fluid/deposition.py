"""Cloud-in-cell deposition of grains on the pressure grid (numba kernels).

Each grain spreads onto the four cell centres around it with bilinear weights (they sum to
one). Next to a wall the weight of the missing cell beyond it goes to the wall cell (the
mirror image of that cell is the wall cell itself), so nothing is lost; with periodic x the
stencil wraps. The seepage force is interpolated back with the very same weights
(:mod:`granular_rt.coupling`), which makes the momentum exchange between grid and grains
exact cell by cell.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .grid import PressureGrid

__all__ = [
    "cic_stencil",
    "deposit_grains",
    "deposit_chunks",
    "GrainDeposit",
    "deposit",
    "interpolate",
]


@njit(inline="always", cache=True, error_model="numpy")
def _axis_stencil(x, h, n, periodic):
    """Lower and upper cell index along one axis and the weight of the upper one.

    Written with compares, not ``%`` or a second division: an ``if periodic:`` branch is
    if-converted by LLVM, so an integer modulo there costs every grain, periodic or not
    (the lesson of dem/geometry.py). x lies in [0, n h] (periodic: [0, n h))."""
    f = x * (1.0 / h) - 0.5
    i0 = int(math.floor(f))
    t = f - i0
    if periodic:
        i1 = i0 + 1
        if i0 < 0:
            i0 = n - 1
        if i1 >= n:
            i1 = 0
        return i0, i1, t
    if i0 < 0:
        return 0, 0, 0.0
    if i0 >= n - 1:
        return n - 1, n - 1, 0.0
    return i0, i0 + 1, t


@njit(inline="always", cache=True, error_model="numpy")
def cic_stencil(x, y, nx, ny, dx, dy, periodic_x):
    """The four (cell, weight) pairs of a point: cells c00, c10, c01, c11 and weights."""
    i0, i1, tx = _axis_stencil(x, dx, nx, periodic_x)
    j0, j1, ty = _axis_stencil(y, dy, ny, False)
    return (
        j0 * nx + i0,
        j0 * nx + i1,
        j1 * nx + i0,
        j1 * nx + i1,
        (1.0 - tx) * (1.0 - ty),
        tx * (1.0 - ty),
        (1.0 - tx) * ty,
        tx * ty,
    )


@njit(cache=True)
def _finish(sums, cell_area, grain_area, grain_volume, area_fraction, velocity):
    """Split the per-cell sums (area, volume, momentum x, y) into the deposit's fields."""
    for c in range(grain_area.size):
        a = sums[c, 0]
        v = sums[c, 1]
        grain_area[c] = a
        grain_volume[c] = v
        area_fraction[c] = a / cell_area
        if v > 0.0:
            velocity[c, 0] = sums[c, 2] / v
            velocity[c, 1] = sums[c, 3] / v
        else:
            velocity[c, 0] = 0.0
            velocity[c, 1] = 0.0


@njit(inline="always", cache=True)
def _add(sums, c, w, a, v, vx, vy):
    sums[c, 0] += w * a
    sums[c, 1] += w * v
    sums[c, 2] += w * vx
    sums[c, 3] += w * vy


@njit(cache=True, error_model="numpy")
def deposit_grains(pos, vel, diameter, nx, ny, dx, dy, periodic_x, sums, lo=0, hi=-1):
    """Accumulate per cell (rows of ``sums``, (n_cells, 4), zeroed here) the disk area [m2],
    the sphere volume [m3] and the volume-weighted velocity sum_i w V_i v_i [m4/s] of the
    grains lo..hi-1 (hi < 0: to the last). One row per cell: a grain's four cells touch
    four cache lines, not sixteen."""
    sums[:] = 0.0
    for g in range(lo, pos.shape[0] if hi < 0 else hi):
        d = diameter[g]
        a = 0.25 * math.pi * d * d
        v = a * d * (2.0 / 3.0)  # pi d^3 / 6
        c00, c10, c01, c11, w00, w10, w01, w11 = cic_stencil(
            pos[g, 0], pos[g, 1], nx, ny, dx, dy, periodic_x
        )
        vx = v * vel[g, 0]
        vy = v * vel[g, 1]
        _add(sums, c00, w00, a, v, vx, vy)
        _add(sums, c10, w10, a, v, vx, vy)
        _add(sums, c01, w01, a, v, vx, vy)
        _add(sums, c11, w11, a, v, vx, vy)


#: the most memory the per-chunk sums of a threaded deposit may take [bytes] (a larger grid
#: or more threads deposit serially)
PARTS_BYTES = 64 * 2**20


@njit(parallel=True, cache=True)
def deposit_chunks(pos, vel, diameter, nx, ny, dx, dy, periodic_x, chunk_lo, parts, sums):
    """:func:`deposit_grains` of each chunk of grains (``chunk_lo``, one per thread) into its
    own ``parts[c]`` in parallel, then their sum per cell in chunk order into ``sums``: the
    same for a given chunking run to run; another chunking changes only the order of the
    additions (rounding)."""
    n_chunks = chunk_lo.size - 1
    for c in prange(n_chunks):
        deposit_grains(
            pos, vel, diameter, nx, ny, dx, dy, periodic_x, parts[c], chunk_lo[c], chunk_lo[c + 1]
        )
    n_cells = sums.shape[0]
    for b in prange(n_chunks):  # the cells in as many blocks
        for cell in range(b * n_cells // n_chunks, (b + 1) * n_cells // n_chunks):
            for k in range(4):
                total = parts[0, cell, k]
                for c in range(1, n_chunks):
                    total += parts[c, cell, k]
                sums[cell, k] = total


class GrainDeposit:
    """The grains as seen by the grid: 2D solid fraction, grain volume per cell and the
    volume-weighted grain velocity field (zero in cells without grains).

    Attributes (flat arrays over cells): ``area_fraction`` s2 [1], ``grain_volume`` [m3],
    ``velocity`` (n_cells, 2) [m/s].
    """

    #: what a checkpoint holds (granular_rt.state): the last deposit
    CHECKPOINT_STATE = ("grain_area", "grain_volume", "area_fraction", "velocity")

    def __init__(self, grid: PressureGrid):
        self.grid = grid
        n = grid.n_cells
        self.grain_area = np.zeros(n)
        self.grain_volume = np.zeros(n)
        self._sums = np.zeros((n, 4))
        self._parts = None  # per chunk of grains (a threaded deposit)
        self.area_fraction = np.zeros(n)
        self.velocity = np.zeros((n, 2))

    def update(self, pos, vel, diameter, chunk_lo=None) -> GrainDeposit:
        """Deposit the grains; ``chunk_lo``: their bounds per thread (the DEM's chunks),
        deposited in parallel where there are several."""
        g = self.grid
        chunks = 0 if chunk_lo is None else chunk_lo.size - 1
        if chunks <= 1 or chunks * g.n_cells * 32 > PARTS_BYTES:
            deposit_grains(pos, vel, diameter, g.nx, g.ny, g.dx, g.dy, g.periodic_x, self._sums)
        else:
            if self._parts is None or self._parts.shape[0] != chunks:
                self._parts = np.empty((chunks, g.n_cells, 4))
            deposit_chunks(
                pos,
                vel,
                diameter,
                g.nx,
                g.ny,
                g.dx,
                g.dy,
                g.periodic_x,
                chunk_lo,
                self._parts,
                self._sums,
            )
        _finish(
            self._sums,
            g.cell_area,
            self.grain_area,
            self.grain_volume,
            self.area_fraction,
            self.velocity,
        )
        return self


def deposit(grid: PressureGrid, pos, vel, diameter) -> GrainDeposit:
    """Deposit grains (positions [m], velocities [m/s], diameters [m]) on ``grid``."""
    return GrainDeposit(grid).update(
        np.ascontiguousarray(pos, dtype=np.float64),
        np.ascontiguousarray(vel, dtype=np.float64),
        np.ascontiguousarray(diameter, dtype=np.float64),
    )


@njit(cache=True)
def _interpolate(pos, nx, ny, dx, dy, periodic_x, field, out):
    for i in range(pos.shape[0]):
        c00, c10, c01, c11, w00, w10, w01, w11 = cic_stencil(
            pos[i, 0], pos[i, 1], nx, ny, dx, dy, periodic_x
        )
        for k in range(field.shape[1]):
            out[i, k] = (
                w00 * field[c00, k]
                + w10 * field[c10, k]
                + w01 * field[c01, k]
                + w11 * field[c11, k]
            )


def interpolate(grid: PressureGrid, field, pos) -> np.ndarray:
    """A cell field (n_cells,) or (n_cells, k) at points ``pos`` [m] with the deposition's
    bilinear weights."""
    f = np.asarray(field, dtype=np.float64)
    flat = f.reshape(grid.n_cells, -1)
    pos = np.ascontiguousarray(pos, dtype=np.float64).reshape(-1, 2)
    out = np.empty((pos.shape[0], flat.shape[1]))
    _interpolate(
        pos, grid.nx, grid.ny, grid.dx, grid.dy, grid.periodic_x, np.ascontiguousarray(flat), out
    )
    return out.reshape((pos.shape[0],) + f.shape[1:])
