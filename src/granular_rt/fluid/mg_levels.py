"""The levels of the pressure multigrid (:mod:`.multigrid`): residual and matrix product,
red-black Gauss-Seidel sweeps, 2 x 2 aggregation of the coefficients, restriction and
prolongation, the dense coarsest solve, and loading every level's coefficients. Numba
kernels on the flat, padded level arrays :class:`.multigrid.GeometricMultigrid` owns."""

from __future__ import annotations

import numpy as np
from numba import njit, prange

__all__ = [
    "residual",
    "apply",
    "gs_sweep",
    "gs_colours",
    "restrict",
    "prolong_add",
    "dense",
    "load_levels",
    "COARSE_FACE_SCALE",
]

_U1 = np.uint64(1)
_U2 = np.uint64(2)
# coarse face coefficient = COARSE_FACE_SCALE x the sum of the fine faces it covers
# (measured on the benchmark matrix, 256^2: 0.4 -> 20 CG iterations, 0.5 -> 12, 0.6 -> 18,
# 1.0, the plain Galerkin sum -> 55)
COARSE_FACE_SCALE = 0.5


@njit(inline="always", cache=True)
def edge_sum(nx, per, c, i, te, tn, x):
    """sum over the neighbours nb of t_f x_nb for a first or last cell of a row (the rows
    above and below are reached through zero coefficients outside the level)."""
    s = tn[c] * x[c + nx] + tn[c - nx] * x[c - nx]
    if i + 1 < nx:
        s += te[c] * x[c + 1]
    elif per:
        s += te[c] * x[c + 1 - nx]
    if i > 0:
        s += te[c - 1] * x[c - 1]
    elif per:
        s += te[c + nx - 1] * x[c + nx - 1]
    return s


@njit(inline="always", cache=True)
def residual_run(lo, hi, unx, dfull, te, tn, x, b, r):
    """The branch-free interior of a row; unsigned indices (no negative-index wraparound
    test, which would keep the loop from vectorising)."""
    for c in range(lo, hi):
        r[c] = (
            b[c]
            - dfull[c] * x[c]
            + te[c] * x[c + _U1]
            + te[c - _U1] * x[c - _U1]
            + tn[c] * x[c + unx]
            + tn[c - unx] * x[c - unx]
        )


@njit(inline="always", cache=True)
def apply_run(lo, hi, unx, dfull, te, tn, x, out):
    for c in range(lo, hi):
        out[c] = (
            dfull[c] * x[c]
            - te[c] * x[c + _U1]
            - te[c - _U1] * x[c - _U1]
            - tn[c] * x[c + unx]
            - tn[c - unx] * x[c - unx]
        )


@njit(cache=True)
def residual(nx, ny, per, o, dfull, te, tn, x, b, r):
    """r = b - A x on one level (``dfull``: the full diagonal)."""
    for j in range(ny):
        row = o + j * nx
        for i in (0, nx - 1):
            c = row + i
            r[c] = b[c] - dfull[c] * x[c] + edge_sum(nx, per, c, i, te, tn, x)
            if nx == 1:
                break
        residual_run(
            np.uint64(row + 1), np.uint64(row + nx - 1), np.uint64(nx), dfull, te, tn, x, b, r
        )


@njit(cache=True)
def apply(nx, ny, per, o, dfull, te, tn, x, out):
    """out = A x on one level."""
    for j in range(ny):
        row = o + j * nx
        for i in (0, nx - 1):
            c = row + i
            out[c] = dfull[c] * x[c] - edge_sum(nx, per, c, i, te, tn, x)
            if nx == 1:
                break
        apply_run(np.uint64(row + 1), np.uint64(row + nx - 1), np.uint64(nx), dfull, te, tn, x, out)


@njit(inline="always", cache=True)
def gs_run(first, count, down, unx, dinv, te, tn, x, b):
    """Gauss-Seidel updates of ``count`` interior cells first, first +- 2, ... (unsigned
    indices: no negative-index test in the loop)."""
    for k in range(np.uint64(count)):
        c = first - _U2 * k if down else first + _U2 * k
        x[c] = (
            b[c]
            + te[c] * x[c + _U1]
            + te[c - _U1] * x[c - _U1]
            + tn[c] * x[c + unx]
            + tn[c - unx] * x[c - unx]
        ) * dinv[c]


@njit(inline="always", cache=True)
def gs_row(nx, per, row, dinv, te, tn, x, b, first, reverse):
    """Gauss-Seidel updates of every other cell of a row, from column ``first``."""
    last = nx - 1
    if reverse:
        start = first + 2 * ((last - first) // 2)
        if start == last and last > 0:
            c = row + last
            x[c] = (b[c] + edge_sum(nx, per, c, last, te, tn, x)) * dinv[c]
            start -= 2
        stop = 0 if first == 0 else -1
        count = (start - stop + 1) // 2 if start > stop else 0
        if count > 0:
            gs_run(np.uint64(row + start), count, True, np.uint64(nx), dinv, te, tn, x, b)
        if first == 0:
            c = row
            x[c] = (b[c] + edge_sum(nx, per, c, 0, te, tn, x)) * dinv[c]
    else:
        i = first
        if first == 0:
            c = row
            x[c] = (b[c] + edge_sum(nx, per, c, 0, te, tn, x)) * dinv[c]
            i = 2
        count = (last - i + 1) // 2 if i < last else 0
        if count > 0:
            gs_run(np.uint64(row + i), count, False, np.uint64(nx), dinv, te, tn, x, b)
        i += 2 * count
        if i == last and last > 0:
            c = row + last
            x[c] = (b[c] + edge_sum(nx, per, c, last, te, tn, x)) * dinv[c]


@njit(cache=True)
def gs_sweep(nx, ny, per, o, dinv, te, tn, x, b, reverse):
    """A red-black Gauss-Seidel sweep in one pass over memory: red of row j, then black of
    row j - 1 (whose neighbours are all updated by then); the same result as all red then all
    black. ``reverse`` runs the exact reverse order, so that a forward pre-sweep and a
    reverse post-sweep make a symmetric V-cycle."""
    if not reverse:
        for j in range(ny + 1):
            if j < ny:
                gs_row(nx, per, o + j * nx, dinv, te, tn, x, b, j % 2, False)
            if j > 0:
                gs_row(nx, per, o + (j - 1) * nx, dinv, te, tn, x, b, j % 2, False)
    else:
        for j in range(ny, -1, -1):
            if j > 0:
                gs_row(nx, per, o + (j - 1) * nx, dinv, te, tn, x, b, j % 2, True)
            if j < ny:
                gs_row(nx, per, o + j * nx, dinv, te, tn, x, b, j % 2, True)


@njit(parallel=True, cache=True)
def gs_colours(nx, ny, per, o, dinv, te, tn, x, b, reverse):
    """The sweep of :func:`gs_sweep` one colour at a time, the rows of a colour shared
    among the threads: red then black (black then red if ``reverse``). A colour's rows do
    not read each other (vertical neighbours have the other colour; each row keeps its own
    order), so every cell is updated from the same values as in the one-pass sweep: the same
    bits, whatever the thread count."""
    for phase in range(2):
        colour = 1 - phase if reverse else phase  # 0: red, the row's cells (i + j) even
        for j in prange(ny):
            gs_row(nx, per, o + j * nx, dinv, te, tn, x, b, (j + colour) % 2, reverse)


@njit(cache=True)
def full_diagonal(nx, ny, per, o, d, te, tn, dfull, dinv):
    for j in range(ny):
        for i in range(nx):
            c = o + j * nx + i
            diag = d[c] + tn[c] + tn[c - nx]
            if i + 1 < nx or per:
                diag += te[c]
            if i > 0:
                diag += te[c - 1]
            elif per:
                diag += te[c + nx - 1]
            dfull[c] = diag
            dinv[c] = 1.0 / diag if diag > 0.0 else 0.0


@njit(cache=True)
def coarsen(nx, ny, per, o, d, te, tn, ncx, ncy, oc):
    """Coarse diagonal terms (sums) and faces (COARSE_FACE_SCALE x the covered fine faces)."""
    for c in range(oc, oc + ncx * ncy):
        d[c] = 0.0
        te[c] = 0.0
        tn[c] = 0.0
    for j in range(ny):
        J = j // 2
        for i in range(nx):
            I = i // 2
            c = o + j * nx + i
            C = oc + J * ncx + I
            d[C] += d[c]
            # the east face of fine cell c is a coarse face if it leaves the aggregate
            if i + 1 < nx:
                if (i + 1) // 2 != I:
                    te[C] += COARSE_FACE_SCALE * te[c]
            elif per:
                te[C] += COARSE_FACE_SCALE * te[c]
            if j + 1 < ny and (j + 1) // 2 != J:
                tn[C] += COARSE_FACE_SCALE * tn[c]


@njit(cache=True)
def restrict(nx, ny, o, r, ncx, oc, b):
    for j in range(ny):
        for i in range(nx):
            b[oc + (j // 2) * ncx + i // 2] += r[o + j * nx + i]


@njit(cache=True)
def prolong_add(nx, ny, o, x, ncx, oc):
    for j in range(ny):
        for i in range(nx):
            x[o + j * nx + i] += x[oc + (j // 2) * ncx + i // 2]


@njit(cache=True)
def dense(nx, ny, per, o, dfull, te, tn):
    """The level's matrix as a dense array (the coarsest level only)."""
    m = nx * ny
    A = np.zeros((m, m))
    for j in range(ny):
        for i in range(nx):
            a = j * nx + i
            A[a, a] = dfull[o + a]
            if i + 1 < nx or (per and nx > 1):
                e = j * nx + (i + 1) % nx
                A[a, e] -= te[o + a]
                A[e, a] -= te[o + a]
            if j + 1 < ny:
                A[a, a + nx] -= tn[o + a]
                A[a + nx, a] -= tn[o + a]
    return A


@njit(cache=True)
def load_levels(lnx, lny, loff, per, d, t, pin_add, dlev, te, tn, dfull, dinv):
    """Copy the diagonal term d (plus ``pin_add`` in cell 0) and the face coefficients t
    (the grid's face order: x faces row by row, then y faces) into level 0, build the
    coarser levels and every level's full diagonal and its inverse."""
    nx, ny, o = lnx[0], lny[0], loff[0]
    nfx = ny * nx if per else ny * (nx - 1)
    for j in range(ny):
        for i in range(nx):
            c = j * nx + i
            dlev[o + c] = d[c]
            if per:
                te[o + c] = t[c]
            else:
                te[o + c] = t[j * (nx - 1) + i] if i + 1 < nx else 0.0
            tn[o + c] = t[nfx + c] if j + 1 < ny else 0.0
    dlev[o] += pin_add
    for lv in range(lnx.size - 1):
        coarsen(
            lnx[lv], lny[lv], per, loff[lv], dlev, te, tn, lnx[lv + 1], lny[lv + 1], loff[lv + 1]
        )
    for lv in range(lnx.size):
        full_diagonal(lnx[lv], lny[lv], per and lnx[lv] > 1, loff[lv], dlev, te, tn, dfull, dinv)
