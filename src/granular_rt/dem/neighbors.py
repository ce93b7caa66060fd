"""Neighbour search: cell list -> half Verlet list (pairs j > i) in CSR form, O(N).

A pair (i, j) enters the list when |x_j - x_i| < r_i + r_j + skin. The list stays valid
while no grain has moved more than skin / 2 since it was built. The tangential spring of
each listed pair lives beside the list (``hist``) and is carried over to the new list at
every rebuild, so contact history survives rebuilds.
"""

from __future__ import annotations

import math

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
    "contacts_per_grain",
    "crossing_entries",
    "add_spills",
    "list_companions",
    "clear_far_wall_history",
]


class CellGrid:
    """Square cells of side >= the largest pair cutoff covering the box."""

    def __init__(self, box_w: float, box_h: float, cutoff: float, periodic: bool):
        self.ncx = max(1, int(box_w // cutoff))
        self.ncy = max(1, int(box_h // cutoff))
        if periodic and self.ncx < 3:
            raise ValueError(
                f"periodic box of width {box_w:g} m holds {self.ncx} neighbour "
                f"cells of {cutoff:g} m: at least 3 are needed (make it wider)"
            )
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


@njit(inline="always", cache=True)
def _row_segments(cx, ncx, periodic):
    """The cells cx-1..cx+1 of a row as two runs of consecutive cells (lo_a, hi_a, lo_b,
    hi_b), in the order -1, 0, +1 (the second run is empty unless the row wraps)."""
    if periodic and cx == 0:
        return ncx - 1, ncx - 1, 0, 1
    if periodic and cx == ncx - 1:
        return ncx - 2, ncx - 1, 0, 0
    return max(cx - 1, 0), min(cx + 1, ncx - 1), 1, 0


@njit(parallel=True, cache=True)
def _scan_neighbours(
    pos,
    radius,
    skin,
    box_w,
    periodic,
    ncx,
    ncy,
    cw,
    ch,
    cell_start,
    cell_grains,
    out,
    out_start,
    counts,
):
    """Visit, for every grain i, the grains j > i within r_i + r_j + skin in the 3 x 3
    cells around it and count them into ``counts[i]``. With ``out_start`` of size N + 1
    they are stored in ``out[out_start[i]:]`` (the CSR fill); with ``out_start`` empty,
    ``out`` is an (N, capacity + 1) table, filled up to its capacity (the one-pass build:
    a count above the capacity means the table is incomplete).

    Grains are binned cell by cell, so the three cells of a row are one run of
    ``cell_grains`` (two where a periodic row wraps). The table is filled without a
    branch: every candidate is written at the row's next free slot, which only a partner
    keeps (the last column takes the writes past the capacity)."""
    n = pos.shape[0]
    half_w = 0.5 * box_w if periodic else np.inf
    csr = out_start.size > 0
    flat = out.reshape(out.size)
    width = out.shape[1] if out.ndim == 2 else 0  # the table's width (unused for the CSR)
    cap = width - 1
    for i in prange(n):
        xi = pos[i, 0]
        yi = pos[i, 1]
        ri = radius[i]
        cx, cy = _cell_of(xi, yi, ncx, ncy, cw, ch)
        lo_a, hi_a, lo_b, hi_b = _row_segments(cx, ncx, periodic)
        base = out_start[i] if csr else i * width
        k = 0
        for ky in range(max(cy - 1, 0), min(cy + 2, ncy)):
            row = ky * ncx
            for seg in range(2):
                lo = lo_a if seg == 0 else lo_b
                hi = hi_a if seg == 0 else hi_b
                for s in range(cell_start[row + lo], cell_start[row + hi + 1]):
                    j = cell_grains[s]
                    if j <= i:
                        continue
                    dx = min_image(pos[j, 0] - xi, box_w, half_w)
                    dy = pos[j, 1] - yi
                    rc = ri + radius[j] + skin
                    partner = dx * dx + dy * dy < rc * rc
                    if csr:
                        if partner:
                            flat[base + k] = j
                    else:
                        flat[base + min(k, cap)] = j
                    k += 1 if partner else 0
        counts[i] = k


@njit(parallel=True, cache=True)
def _compact(table, counts, nbr_start, nbr_j):
    """Copy the rows of the one-pass table into the CSR list."""
    for i in prange(counts.size):
        start = nbr_start[i]
        for q in range(counts[i]):
            nbr_j[start + q] = table[i, q]


# partners j > i a grain may have in the one-pass table; a dense 2D pack lists ~3 with the
# default skin, so an overflow (which falls back to a second scan) is rare
_TABLE_CAPACITY = 12


def build_neighbour_list(pos, radius, skin, box_w, periodic, grid, cell_start, cell_grains):
    """The half Verlet list in CSR form: (nbr_start (N+1,), nbr_j (M,) int32, counts).

    One scan fills a fixed-width table of partners and the list is compacted from it; only
    if a grain has more partners than the table holds is the scan repeated into the list.
    """
    n = pos.shape[0]
    args = (
        pos,
        radius,
        skin,
        box_w,
        periodic,
        grid.ncx,
        grid.ncy,
        grid.cw,
        grid.ch,
        cell_start,
        cell_grains,
    )
    counts = np.zeros(n, dtype=np.int64)
    nbr_start = np.zeros(n + 1, dtype=np.int64)
    table = np.empty((n, _TABLE_CAPACITY + 1), dtype=np.int32)
    no_start = np.zeros(0, dtype=np.int64)
    _scan_neighbours(*args, table, no_start, counts)
    np.cumsum(counts, out=nbr_start[1:])
    nbr_j = np.empty(nbr_start[-1], dtype=np.int32)
    if n and counts.max() > _TABLE_CAPACITY:
        _scan_neighbours(*args, nbr_j, nbr_start, counts)
    else:
        _compact(table, counts, nbr_start, nbr_j)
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


@njit(cache=True)
def contacts_per_grain(pos, radius, nbr_start, nbr_j, box_w, periodic):
    """Number of listed partners j > i that overlap grain i (a load-balance weight)."""
    n = radius.size
    half_w = 0.5 * box_w if periodic else np.inf
    count = np.zeros(n)
    for i in range(n):
        for k in range(nbr_start[i], nbr_start[i + 1]):
            j = nbr_j[k]
            dx = min_image(pos[j, 0] - pos[i, 0], box_w, half_w)
            dy = pos[j, 1] - pos[i, 1]
            rs = radius[i] + radius[j]
            if dx * dx + dy * dy < rs * rs:
                count[i] += 1.0
    return count


def balanced_chunks(
    nbr_start: np.ndarray, n_chunks: int, contacts: np.ndarray | None = None
) -> np.ndarray:
    """Split grains 0..N-1 into contiguous chunks of about equal work.

    The work model follows the measured costs of a step (docs/notes/dem-performance.md):
    ~8 ns per grain (integration), ~2 ns per listed pair (the in-reach sweep) and ~15 ns per pair in
    contact (the contact law), i.e. weights 4 : 1 : 7. ``contacts`` [per grain] counts
    the pairs in contact at the build (:func:`contacts_per_grain`); they change slowly
    between builds, and a pack pressed against a wall holds most of them at one end.
    """
    per_grain = 4.0 + np.diff(nbr_start).astype(np.float64)
    if contacts is not None:
        per_grain += 7.0 * contacts
    work = np.concatenate(([0.0], np.cumsum(per_grain)))
    targets = work[-1] * np.arange(n_chunks + 1) / n_chunks
    lo = np.searchsorted(work, targets).astype(np.int64)
    lo[0], lo[-1] = 0, len(per_grain)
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


@njit(cache=True)
def list_companions(
    nbr_start,
    nbr_j,
    inv_mass,
    damp,
    dt,
    pos_build,
    radius,
    skin,
    box_w,
    box_h,
    periodic,
    owner,
    pair_damp,
    wall_mask,
    wall_room,
):
    """Fill the arrays that follow from a list and its build positions, in one pass:

    - ``owner[k]``: the grain i of entry k (int32);
    - ``pair_damp[k] = (gamma_n [kg/s], 1 / (1 + dt gamma_n / (2 m_eff)) [1])`` with
      gamma_n = damp sqrt(m_eff): fixed for a pair, so computed once per build instead of
      a square root and a division per step;
    - ``wall_mask[i]``: bit w set where grain i was within a skin of wall w (0 bottom,
      1 top, 2 left, 3 right; no side walls if periodic) at the build: only those grains
      can touch that wall before the next build (no grain moves more than skin / 2);
    - ``wall_room[w]``: the smallest distance to wall w of the grains not flagged near it,
      less a skin [m] (inf if none): a common drift that goes no farther towards the wall
      keeps them half a skin from it (:func:`granular_rt.dem.integrate.drift_keeps_walls`).
    """
    n = radius.size
    for i in range(n):
        for k in range(nbr_start[i], nbr_start[i + 1]):
            owner[k] = i
            ime = inv_mass[i] + inv_mass[nbr_j[k]]
            g = damp / math.sqrt(ime)
            pair_damp[k, 0] = g
            pair_damp[k, 1] = 1.0 / (1.0 + 0.5 * dt * g * ime)
    gap = np.full(4, np.inf)
    for i in range(n):
        x = pos_build[i, 0]
        y = pos_build[i, 1]
        r = radius[i]
        m = 0
        if y - r < skin:
            m |= 1
        else:
            gap[0] = min(gap[0], y - r)
        if y + r > box_h - skin:
            m |= 2
        else:
            gap[1] = min(gap[1], box_h - y - r)
        if not periodic:
            if x - r < skin:
                m |= 4
            else:
                gap[2] = min(gap[2], x - r)
            if x + r > box_w - skin:
                m |= 8
            else:
                gap[3] = min(gap[3], box_w - x - r)
        wall_mask[i] = m
    for w in range(4):
        wall_room[w] = gap[w] - skin


@njit(cache=True)
def clear_far_wall_history(wall_mask, wall_hist):
    """Zero the wall springs of the walls a grain is not near (``wall_mask`` bit unset):
    a grain the wall kernel skips must meet that wall afresh when it comes near again."""
    for i in range(wall_mask.size):
        for w in range(4):
            if not (wall_mask[i] >> w) & 1:
                wall_hist[i, w, 0] = 0.0
                wall_hist[i, w, 1] = 0.0
