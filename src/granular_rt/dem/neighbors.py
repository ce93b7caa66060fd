"""Neighbour search: cell list -> half Verlet list (pairs j > i) in CSR form, O(N).

A pair (i, j) enters the list when |x_j - x_i| < r_i + r_j + skin. The list stays valid
while no grain has moved more than skin / 2 since it was built. The tangential spring of
each listed pair lives beside the list (``hist``) and is carried over to the new list at
every rebuild, so contact history survives rebuilds.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .geometry import min_image

__all__ = [
    "CellGrid",
    "bin_grains",
    "build_neighbour_list",
    "transfer_history",
    "locality_order",
    "balanced_chunks",
    "crossing_entries",
    "add_spills",
]


class CellGrid:
    """Square cells of side >= the largest pair cutoff covering the box."""

    def __init__(self, box_w: float, box_h: float, cutoff: float, periodic: bool):
        self.ncx = max(1, int(box_w // cutoff))
        self.ncy = max(1, int(box_h // cutoff))
        if periodic and self.ncx < 3:
            raise ValueError(f"periodic box of width {box_w:g} m holds {self.ncx} neighbour "
                             f"cells of {cutoff:g} m: at least 3 are needed (make it wider)")
        self.cw = box_w / self.ncx
        self.ch = box_h / self.ncy


@njit(cache=True)
def bin_grains(pos, ncx, ncy, cw, ch, cell_start, cell_grains):
    """Counting sort of grains into cells; grains keep their index order inside a cell."""
    n = pos.shape[0]
    ncell = ncx * ncy
    cell_of = np.empty(n, dtype=np.int64)
    for c in range(ncell + 1):
        cell_start[c] = 0
    for i in range(n):
        cx = min(max(int(pos[i, 0] / cw), 0), ncx - 1)
        cy = min(max(int(pos[i, 1] / ch), 0), ncy - 1)
        c = cy * ncx + cx
        cell_of[i] = c
        cell_start[c + 1] += 1
    for c in range(ncell):
        cell_start[c + 1] += cell_start[c]
    fill = cell_start[:-1].copy()
    for i in range(n):
        c = cell_of[i]
        cell_grains[fill[c]] = i
        fill[c] += 1


@njit(inline="always", cache=True)
def _cell_of(x, y, ncx, ncy, cw, ch):
    cx = min(max(int(x / cw), 0), ncx - 1)
    cy = min(max(int(y / ch), 0), ncy - 1)
    return cx, cy


@njit(parallel=True, cache=True)
def _scan_neighbours(pos, radius, skin, box_w, periodic, ncx, ncy, cw, ch, cell_start,
                     cell_grains, fill, counts, nbr_start, nbr_j):
    """Visit, for every grain i, the grains j > i within r_i + r_j + skin in the 3 x 3
    cells around it: count them into ``counts[i]`` or, with ``fill``, store them in
    ``nbr_j[nbr_start[i]:]`` (both passes visit in the same order)."""
    n = pos.shape[0]
    half_w = 0.5 * box_w if periodic else np.inf
    for i in prange(n):
        xi = pos[i, 0]
        yi = pos[i, 1]
        cx, cy = _cell_of(xi, yi, ncx, ncy, cw, ch)
        k = nbr_start[i] if fill else 0
        for oy in range(-1, 2):
            ky = cy + oy
            if ky < 0 or ky >= ncy:
                continue
            for ox in range(-1, 2):
                kx = cx + ox
                if periodic:
                    kx = kx % ncx
                elif kx < 0 or kx >= ncx:
                    continue
                c = ky * ncx + kx
                for s in range(cell_start[c], cell_start[c + 1]):
                    j = cell_grains[s]
                    if j <= i:
                        continue
                    dx = min_image(pos[j, 0] - xi, box_w, half_w)
                    dy = pos[j, 1] - yi
                    rc = radius[i] + radius[j] + skin
                    if dx * dx + dy * dy < rc * rc:
                        if fill:
                            nbr_j[k] = j
                        k += 1
        if not fill:
            counts[i] = k


def build_neighbour_list(pos, radius, skin, box_w, periodic, grid, cell_start, cell_grains):
    """The half Verlet list in CSR form: (nbr_start (N+1,), nbr_j (M,) int32, counts)."""
    n = pos.shape[0]
    args = (pos, radius, skin, box_w, periodic, grid.ncx, grid.ncy, grid.cw, grid.ch,
            cell_start, cell_grains)
    counts = np.zeros(n, dtype=np.int64)
    nbr_start = np.zeros(n + 1, dtype=np.int64)
    _scan_neighbours(*args, False, counts, nbr_start, np.zeros(0, dtype=np.int32))
    np.cumsum(counts, out=nbr_start[1:])
    nbr_j = np.empty(nbr_start[-1], dtype=np.int32)
    _scan_neighbours(*args, True, counts, nbr_start, nbr_j)
    return nbr_start, nbr_j, counts


@njit(parallel=True, cache=True)
def transfer_history(old_start, old_j, old_hist, nbr_start, nbr_j, hist, old_index):
    """Copy each pair's contact history (rows of ``hist``) from the old list to the new one
    (zeros for pairs that are new to the list). ``old_index[i]`` is the old number of the
    grain now numbered i (grains are renumbered when re-sorted for locality)."""
    n = nbr_start.size - 1
    n_col = hist.shape[1]
    for i in prange(n):
        oi = old_index[i]
        for k in range(nbr_start[i], nbr_start[i + 1]):
            oj = old_index[nbr_j[k]]
            owner = min(oi, oj)
            partner = max(oi, oj)
            for col in range(n_col):
                hist[k, col] = 0.0
            for q in range(old_start[owner], old_start[owner + 1]):
                if old_j[q] == partner:
                    for col in range(n_col):
                        hist[k, col] = old_hist[q, col]
                    break


@njit(cache=True)
def locality_order(pos, ncx, ncy, cw, ch):
    """Grain order row by row of neighbour cells, by x inside a row (stable)."""
    n = pos.shape[0]
    key = np.empty(n)
    for i in range(n):
        cy = min(max(int(pos[i, 1] / ch), 0), ncy - 1)
        key[i] = cy * (ncx * cw) + min(max(pos[i, 0], 0.0), ncx * cw)
    return np.argsort(key, kind="mergesort")


def balanced_chunks(nbr_start: np.ndarray, n_chunks: int) -> np.ndarray:
    """Split grains 0..N-1 into contiguous chunks of about equal work (grains + pairs)."""
    n = nbr_start.size - 1
    work = np.arange(n + 1, dtype=np.float64) + 2.0 * nbr_start
    targets = work[-1] * np.arange(n_chunks + 1) / n_chunks
    lo = np.searchsorted(work, targets).astype(np.int64)
    lo[0], lo[-1] = 0, n
    return np.maximum.accumulate(lo)


def crossing_entries(owner: np.ndarray, nbr_j: np.ndarray, chunk_lo: np.ndarray) -> np.ndarray:
    """List entries k (in list order) whose partner j lies beyond the chunk of their owner
    ``owner[k]``."""
    chunk_hi = chunk_lo[np.searchsorted(chunk_lo, owner, side="right")]
    return np.nonzero(nbr_j >= chunk_hi)[0]


@njit(cache=True)
def add_spills(cross_k, nbr_j, spill, force, torque):
    """Add the stored reactions of chunk-crossing pairs, in list order (deterministic)."""
    for q in range(cross_k.size):
        k = cross_k[q]
        j = nbr_j[k]
        force[j, 0] += spill[k, 0]
        force[j, 1] += spill[k, 1]
        torque[j] += spill[k, 2]
        spill[k, 0] = 0.0
        spill[k, 1] = 0.0
        spill[k, 2] = 0.0
