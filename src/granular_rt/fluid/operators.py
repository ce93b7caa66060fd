"""Finite-volume operators on the pressure grid: face coefficients, divergence and gradients
(numba kernels), and the weighted Laplacian as a fixed-pattern sparse matrix.

With a face coefficient t_f [m2/(Pa s) or m2/s] between cells lo and hi, the flux from lo to
hi is ``t_f (P_lo - P_hi)`` per unit depth and the operator ``(L P)_c = sum_f t_f (P_c - P_nb)``
is the net outflow of cell c. L is symmetric positive semidefinite and its columns sum to zero,
so every scheme built on it conserves the total exactly.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numba import njit

from .grid import PressureGrid

__all__ = [
    "DirichletFaces",
    "FaceMatrix",
    "face_transmissibility",
    "face_normal_velocity",
    "divergence",
    "darcy_faces",
    "gradient_at",
    "cell_gradient",
]


@dataclass(frozen=True)
class DirichletFaces:
    """Test-only boundary faces held at a fixed pressure (the cell's outer face on a wall).

    cells : cell index per face; pressure : imposed value [Pa]; factor : face length over the
    centre-to-face distance (dimensionless, 2 L / h).
    """

    cells: np.ndarray
    pressure: np.ndarray
    factor: np.ndarray

    @classmethod
    def on_walls(cls, grid: PressureGrid, **walls: float) -> DirichletFaces:
        """Faces along whole walls: ``bottom=P1, top=P2, left=..., right=...`` [Pa]."""
        idx = np.arange(grid.n_cells).reshape(grid.ny, grid.nx)
        sides = {
            "bottom": (idx[0, :], grid.dx / grid.dy),
            "top": (idx[-1, :], grid.dx / grid.dy),
            "left": (idx[:, 0], grid.dy / grid.dx),
            "right": (idx[:, -1], grid.dy / grid.dx),
        }
        cells, pressure, factor = [], [], []
        for name, value in walls.items():
            if name not in sides:
                raise ValueError(f"Dirichlet wall {name!r}: must be one of {list(sides)}")
            if grid.periodic_x and name in ("left", "right"):
                raise ValueError("a periodic grid has no left/right walls")
            c, ratio = sides[name]
            cells.append(c)
            pressure.append(np.full(c.size, float(value)))
            factor.append(np.full(c.size, 2.0 * ratio))
        return cls(
            np.concatenate(cells).astype(np.int64), np.concatenate(pressure), np.concatenate(factor)
        )


@njit(inline="always", cache=True)
def _transmissibility(a, b, length, h):
    """Harmonic mean of two cell coefficients times face length / distance."""
    s = a + b
    return (2.0 * a * b / s if s > 0.0 else 0.0) * length / h


@njit(inline="always", cache=True)
def _normal_velocity(vel, lo, hi, axis):
    """The mean of the two cells' velocity component normal to their face."""
    return 0.5 * (vel[lo, axis] + vel[hi, axis])


@njit(cache=True)
def face_transmissibility(coef, face_lo, face_hi, face_h, face_len, out):
    """t_f = harmonic mean of the cell coefficients times face length / distance."""
    for f in range(face_lo.size):
        out[f] = _transmissibility(coef[face_lo[f]], coef[face_hi[f]], face_len[f], face_h[f])


@njit(cache=True)
def face_normal_velocity(vel, face_lo, face_hi, face_axis, out):
    """Normal component of a cell velocity field on faces: the mean of the two cells."""
    for f in range(face_lo.size):
        out[f] = _normal_velocity(vel, face_lo[f], face_hi[f], face_axis[f])


@njit(cache=True)
def divergence(face_flux_values, face_lo, face_hi, out):
    """out_c = sum of the outward face fluxes of cell c (flux > 0 from lo to hi)."""
    out[:] = 0.0
    for f in range(face_lo.size):
        q = face_flux_values[f]
        out[face_lo[f]] += q
        out[face_hi[f]] -= q


@njit(cache=True)
def darcy_faces(coef, vel, face_lo, face_hi, face_axis, face_h, face_len, t, u_face, div):
    """One pass over the faces: the transmissibilities t (:func:`face_transmissibility`),
    the normal grain velocities u_face (:func:`face_normal_velocity`) and the divergence div
    of the grain volume flux u_face L_f (:func:`divergence`)."""
    div[:] = 0.0
    for f in range(face_lo.size):
        lo = face_lo[f]
        hi = face_hi[f]
        t[f] = _transmissibility(coef[lo], coef[hi], face_len[f], face_h[f])
        u = _normal_velocity(vel, lo, hi, face_axis[f])
        u_face[f] = u
        q = u * face_len[f]
        div[lo] += q
        div[hi] -= q


@njit(inline="always", cache=True)
def gradient_at(p, i, j, nx, ny, dx, dy, periodic_x):
    """Cell-centred gradient of cell (i, j) [Pa/m]: the mean of the face gradients on either
    side along each axis; a wall (no face) counts as zero gradient (zero normal flux)."""
    c = j * nx + i
    gx = 0.0
    gy = 0.0
    if i > 0:
        gx += 0.5 * (p[c] - p[c - 1]) / dx
    elif periodic_x:
        gx += 0.5 * (p[c] - p[c + nx - 1]) / dx
    if i + 1 < nx:
        gx += 0.5 * (p[c + 1] - p[c]) / dx
    elif periodic_x:
        gx += 0.5 * (p[c + 1 - nx] - p[c]) / dx
    if j > 0:
        gy += 0.5 * (p[c] - p[c - nx]) / dy
    if j + 1 < ny:
        gy += 0.5 * (p[c + nx] - p[c]) / dy
    return gx, gy


@njit(cache=True)
def cell_gradient(p, nx, ny, dx, dy, periodic_x, out):
    """The cell-centred gradient (:func:`gradient_at`) of every cell into out (n_cells, 2)."""
    for j in range(ny):
        for i in range(nx):
            gx, gy = gradient_at(p, i, j, nx, ny, dx, dy, periodic_x)
            out[j * nx + i, 0] = gx
            out[j * nx + i, 1] = gy


@njit(cache=True)
def _fill(data, pos_diag, pos_lohi, pos_hilo, diag, t, face_lo, face_hi):
    for c in range(diag.size):
        data[pos_diag[c]] = diag[c]
    for f in range(t.size):
        data[pos_diag[face_lo[f]]] += t[f]
        data[pos_diag[face_hi[f]]] += t[f]
        data[pos_lohi[f]] = -t[f]
        data[pos_hilo[f]] = -t[f]


class FaceMatrix:
    """The sparse matrix ``diag(extra) + L_t`` on a fixed 5-point pattern (CSR, sorted)."""

    def __init__(self, grid: PressureGrid):
        n = grid.n_cells
        lo, hi = grid.face_lo, grid.face_hi
        rows = np.concatenate([np.arange(n), lo, hi])
        cols = np.concatenate([np.arange(n), hi, lo])
        pattern = sp.csr_matrix((np.ones(rows.size), (rows, cols)), shape=(n, n))
        pattern.sum_duplicates()
        pattern.sort_indices()
        self.indptr = pattern.indptr.astype(np.int32)
        self.indices = pattern.indices.astype(np.int32)
        keys = np.repeat(np.arange(n, dtype=np.int64), np.diff(pattern.indptr)) * n + self.indices
        self.pos_diag = np.searchsorted(keys, np.arange(n, dtype=np.int64) * (n + 1))
        self.pos_lohi = np.searchsorted(keys, lo * n + hi)
        self.pos_hilo = np.searchsorted(keys, hi * n + lo)
        self.grid = grid
        self.shape = (n, n)

    def assemble(self, diag: np.ndarray, t: np.ndarray) -> sp.csr_matrix:
        g = self.grid
        data = np.empty(self.indices.size)
        _fill(data, self.pos_diag, self.pos_lohi, self.pos_hilo, diag, t, g.face_lo, g.face_hi)
        return sp.csr_matrix((data, self.indices, self.indptr), shape=self.shape)
