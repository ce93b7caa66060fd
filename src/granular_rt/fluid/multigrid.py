"""Geometric multigrid-preconditioned conjugate gradients for the 5-point pressure matrices.

The matrices of both solvers have the form ``A p = diag(d) p + L_t p`` on the cell-centred
grid: a non-negative diagonal term d (storage, imposed faces, or a pin) plus the weighted
Laplacian of face coefficients t. The preconditioner is one symmetric V-cycle:

- levels by 2 x 2 aggregation of cells (an odd row or column stays alone), down to <= 64
  cells, where the system is solved exactly (dense inverse);
- coarse face coefficients = half the sum of the fine faces they cover (the Galerkin sum
  halved: with piecewise-constant transfer the Galerkin coarse Laplacian is twice too
  strong, and halving it is the classical cure), coarse diagonal terms = their sum;
- restriction = sum over the aggregate, prolongation = injection (its transpose);
- red-black Gauss-Seidel: red then black before the coarse correction, black then red after,
  so that the V-cycle is symmetric and CG may use it.

Everything runs in numba (one compiled call per solve, no Python per iteration). For
pure-Neumann problems (closed incompressible cells) one cell is pinned, which fixes the free
constant without changing the solution's gradient; the caller removes the mean.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .grid import PressureGrid
from .linear import SolveFailed

__all__ = ["GeometricMultigrid"]

COARSEST = 64
# coarse face coefficient = COARSE_FACE_SCALE x the sum of the fine faces it covers
# (measured on the benchmark matrix, 256^2: 0.4 -> 20 CG iterations, 0.5 -> 12, 0.6 -> 18,
# 1.0, the plain Galerkin sum -> 55)
COARSE_FACE_SCALE = 0.5


@njit(cache=True)
def _residual(nx, ny, per, o, d, te, tn, x, b, r):
    for j in range(ny):
        for i in range(nx):
            c = o + j * nx + i
            s = b[c] - d[c] * x[c]
            if i + 1 < nx:
                t = te[c]
                s -= t * (x[c] - x[c + 1])
            elif per:
                t = te[c]
                s -= t * (x[c] - x[c + 1 - nx])
            if i > 0:
                t = te[c - 1]
                s -= t * (x[c] - x[c - 1])
            elif per:
                t = te[c + nx - 1]
                s -= t * (x[c] - x[c + nx - 1])
            if j + 1 < ny:
                s -= tn[c] * (x[c] - x[c + nx])
            if j > 0:
                s -= tn[c - nx] * (x[c] - x[c - nx])
            r[c] = s


@njit(cache=True)
def _apply(nx, ny, per, d, te, tn, x, out):
    """out = A x on level 0."""
    for j in range(ny):
        for i in range(nx):
            c = j * nx + i
            s = d[c] * x[c]
            if i + 1 < nx:
                s += te[c] * (x[c] - x[c + 1])
            elif per:
                s += te[c] * (x[c] - x[c + 1 - nx])
            if i > 0:
                s += te[c - 1] * (x[c] - x[c - 1])
            elif per:
                s += te[c + nx - 1] * (x[c] - x[c + nx - 1])
            if j + 1 < ny:
                s += tn[c] * (x[c] - x[c + nx])
            if j > 0:
                s += tn[c - nx] * (x[c] - x[c - nx])
            out[c] = s


@njit(cache=True)
def _gs_colour(nx, ny, per, o, dinv, te, tn, x, b, colour):
    """One Gauss-Seidel pass over the cells with (i + j) % 2 == colour (``dinv``: the
    inverse of the full diagonal)."""
    for j in range(ny):
        i0 = (colour + j) % 2
        row = o + j * nx
        for i in range(i0, nx, 2):
            c = row + i
            s = b[c]
            if i + 1 < nx:
                s += te[c] * x[c + 1]
            elif per:
                s += te[c] * x[c + 1 - nx]
            if i > 0:
                s += te[c - 1] * x[c - 1]
            elif per:
                s += te[c + nx - 1] * x[c + nx - 1]
            if j + 1 < ny:
                s += tn[c] * x[c + nx]
            if j > 0:
                s += tn[c - nx] * x[c - nx]
            x[c] = s * dinv[c]


@njit(cache=True)
def _inverse_diagonal(nx, ny, per, o, d, te, tn, dinv):
    wrap = per and nx > 1
    for j in range(ny):
        for i in range(nx):
            c = o + j * nx + i
            diag = d[c]
            if i + 1 < nx or wrap:
                diag += te[c]
            if i > 0:
                diag += te[c - 1]
            elif wrap:
                diag += te[c + nx - 1]
            if j + 1 < ny:
                diag += tn[c]
            if j > 0:
                diag += tn[c - nx]
            dinv[c] = 1.0 / diag if diag > 0.0 else 0.0


@njit(cache=True)
def _coarsen(nx, ny, per, o, d, te, tn, ncx, ncy, oc):
    """Coarse diagonal terms (sums) and faces (half the sum of the covered fine faces)."""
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
            # east face of fine cell c: a coarse face if it leaves the aggregate
            if i + 1 < nx:
                if (i + 1) // 2 != I:
                    te[C] += COARSE_FACE_SCALE * te[c]
            elif per:
                te[C] += COARSE_FACE_SCALE * te[c]
            if j + 1 < ny and (j + 1) // 2 != J:
                tn[C] += COARSE_FACE_SCALE * tn[c]


@njit(cache=True)
def _restrict(nx, ny, o, r, ncx, oc, b):
    for j in range(ny):
        for i in range(nx):
            b[oc + (j // 2) * ncx + i // 2] += r[o + j * nx + i]


@njit(cache=True)
def _prolong_add(nx, ny, o, x, ncx, oc):
    for j in range(ny):
        for i in range(nx):
            x[o + j * nx + i] += x[oc + (j // 2) * ncx + i // 2]


@njit(cache=True)
def _dense(nx, ny, per, o, d, te, tn):
    """The level's matrix as a dense array (the coarsest level only)."""
    m = nx * ny
    A = np.zeros((m, m))
    for j in range(ny):
        for i in range(nx):
            a = j * nx + i
            A[a, a] += d[o + a]
            if i + 1 < nx or (per and nx > 1):
                e = j * nx + (i + 1) % nx
                t = te[o + a]
                A[a, a] += t
                A[e, e] += t
                A[a, e] -= t
                A[e, a] -= t
            if j + 1 < ny:
                nb = a + nx
                t = tn[o + a]
                A[a, a] += t
                A[nb, nb] += t
                A[a, nb] -= t
                A[nb, a] -= t
    return A


@njit(cache=True)
def _v_cycle(lnx, lny, loff, per, d, dinv, te, tn, x, b, r, coarse_inv, sweeps):
    """x = M^-1 b on level 0 (x is overwritten; b, r are workspaces of all levels)."""
    nl = lnx.size
    for l in range(nl):
        o = loff[l]
        for c in range(o, o + lnx[l] * lny[l]):
            x[c] = 0.0
            if l > 0:
                b[c] = 0.0
    for l in range(nl - 1):
        nx, ny, o = lnx[l], lny[l], loff[l]
        wrap = per and nx > 1  # a single periodic column only faces itself
        for _ in range(sweeps):
            _gs_colour(nx, ny, wrap, o, dinv, te, tn, x, b, 0)
            _gs_colour(nx, ny, wrap, o, dinv, te, tn, x, b, 1)
        _residual(nx, ny, wrap, o, d, te, tn, x, b, r)
        _restrict(nx, ny, o, r, lnx[l + 1], loff[l + 1], b)
    # exact solve on the coarsest level
    o = loff[nl - 1]
    n = lnx[nl - 1] * lny[nl - 1]
    for a in range(n):
        s = 0.0
        for k in range(n):
            s += coarse_inv[a, k] * b[o + k]
        x[o + a] = s
    for l in range(nl - 2, -1, -1):
        nx, ny, o = lnx[l], lny[l], loff[l]
        wrap = per and nx > 1
        _prolong_add(nx, ny, o, x, lnx[l + 1], loff[l + 1])
        for _ in range(sweeps):
            _gs_colour(nx, ny, wrap, o, dinv, te, tn, x, b, 1)
            _gs_colour(nx, ny, wrap, o, dinv, te, tn, x, b, 0)


@njit(cache=True)
def _pcg(lnx, lny, loff, per, d, dinv, te, tn, rhs, x, rtol, maxiter, coarse_inv, sweeps,
         mx, mb, mr, r, z, p, q):
    """Preconditioned CG on level 0; returns (iterations, relative residual)."""
    nx, ny = lnx[0], lny[0]
    n = nx * ny
    _residual(nx, ny, per, 0, d, te, tn, x, rhs, r)
    norm_b = 0.0
    for c in range(n):
        norm_b += rhs[c] * rhs[c]
    norm_b = math.sqrt(norm_b)
    if norm_b == 0.0:
        for c in range(n):
            x[c] = 0.0
        return 0, 0.0
    rr = 0.0
    for c in range(n):
        rr += r[c] * r[c]
    if math.sqrt(rr) <= rtol * norm_b:
        return 0, math.sqrt(rr) / norm_b
    for c in range(n):
        mb[c] = r[c]
    _v_cycle(lnx, lny, loff, per, d, dinv, te, tn, mx, mb, mr, coarse_inv, sweeps)
    rz = 0.0
    for c in range(n):
        z[c] = mx[c]
        p[c] = z[c]
        rz += r[c] * z[c]
    it = 0
    while it < maxiter:
        it += 1
        _apply(nx, ny, per, d, te, tn, p, q)
        pq = 0.0
        for c in range(n):
            pq += p[c] * q[c]
        if pq <= 0.0:
            break
        alpha = rz / pq
        rr = 0.0
        for c in range(n):
            x[c] += alpha * p[c]
            r[c] -= alpha * q[c]
            rr += r[c] * r[c]
        if math.sqrt(rr) <= rtol * norm_b:
            break
        for c in range(n):
            mb[c] = r[c]
        _v_cycle(lnx, lny, loff, per, d, dinv, te, tn, mx, mb, mr, coarse_inv, sweeps)
        rz_new = 0.0
        for c in range(n):
            rz_new += r[c] * mx[c]
        beta = rz_new / rz
        rz = rz_new
        for c in range(n):
            p[c] = mx[c] + beta * p[c]
    # the true residual (not the recurrence's)
    _residual(nx, ny, per, 0, d, te, tn, x, rhs, r)
    rr = 0.0
    for c in range(n):
        rr += r[c] * r[c]
    return it, math.sqrt(rr) / norm_b


class GeometricMultigrid:
    """Solve ``(diag(d) + L_t) x = b`` to ``||b - A x|| <= rtol ||b||`` on a PressureGrid.

    ``solve(d, t, b, x0)`` takes the diagonal term per cell and the face coefficients in the
    grid's face order. With ``pin=True`` (a singular, pure-Neumann system) cell 0 is pinned
    and the returned solution has zero mean.
    """

    def __init__(self, grid: PressureGrid, rtol: float = 1e-8, maxiter: int = 500,
                 sweeps: int = 1):
        self.grid = grid
        self.rtol = float(rtol)
        self.maxiter = int(maxiter)
        self.sweeps = int(sweeps)
        nx, ny = grid.nx, grid.ny
        dims = [(nx, ny)]
        while dims[-1][0] * dims[-1][1] > COARSEST and max(dims[-1]) > 1:
            a, b = dims[-1]
            dims.append(((a + 1) // 2, (b + 1) // 2))
        self.lnx = np.array([a for a, _ in dims], dtype=np.int64)
        self.lny = np.array([b for _, b in dims], dtype=np.int64)
        sizes = self.lnx * self.lny
        self.loff = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
        total = int(sizes.sum())
        self._d = np.zeros(total)
        self._dinv = np.zeros(total)
        self._te = np.zeros(total)
        self._tn = np.zeros(total)
        self._work = [np.zeros(total) for _ in range(3)]
        n = grid.n_cells
        self._vec = [np.zeros(n) for _ in range(3)]
        nfx = ny * nx if grid.periodic_x else ny * (nx - 1)
        self._nfx = nfx
        self.iterations = 0
        self.residual = 0.0

    def _load(self, d, t):
        g = self.grid
        nx, ny = g.nx, g.ny
        n = g.n_cells
        self._d[:n] = d
        te = self._te[:n].reshape(ny, nx)
        tn = self._tn[:n].reshape(ny, nx)
        te[:] = 0.0
        tn[:] = 0.0
        tx = t[: self._nfx]
        if g.periodic_x:
            te[:] = tx.reshape(ny, nx)
        else:
            te[:, : nx - 1] = tx.reshape(ny, nx - 1)
        tn[: ny - 1] = t[self._nfx:].reshape(ny - 1, nx)
        per = g.periodic_x
        for lv in range(self.lnx.size - 1):
            _coarsen(self.lnx[lv], self.lny[lv], per, self.loff[lv], self._d, self._te,
                     self._tn, self.lnx[lv + 1], self.lny[lv + 1], self.loff[lv + 1])
        for lv in range(self.lnx.size):
            _inverse_diagonal(self.lnx[lv], self.lny[lv], per,
                              self.loff[lv], self._d, self._te, self._tn, self._dinv)
        # dense inverse on the coarsest level
        lc = self.lnx.size - 1
        cx, cy, o = int(self.lnx[lc]), int(self.lny[lc]), int(self.loff[lc])
        dense = _dense(cx, cy, per, o, self._d, self._te, self._tn)
        try:
            self._coarse_inv = np.linalg.inv(dense)
        except np.linalg.LinAlgError:  # singular without a pin: the pseudo-inverse
            self._coarse_inv = np.linalg.pinv(dense)

    def solve(self, d, t, b, x0=None, pin: bool = False):
        """Return (x, iterations, relative residual)."""
        d = np.array(d, dtype=np.float64)
        if pin:
            d[0] += float(t.mean()) if t.size else 1.0
            b = b - b.mean()
        self._load(d, t)
        x = np.zeros(self.grid.n_cells) if x0 is None else np.array(x0, dtype=np.float64)
        r, z, p = self._vec
        q = np.zeros(self.grid.n_cells)
        mx, mb, mr = self._work
        it, rel = _pcg(self.lnx, self.lny, self.loff, self.grid.periodic_x, self._d, self._dinv,
                       self._te,
                       self._tn, np.ascontiguousarray(b, dtype=np.float64), x, self.rtol,
                       self.maxiter, self._coarse_inv, self.sweeps, mx, mb, mr, r, z, p, q)
        self.iterations, self.residual = it, rel
        if not rel <= self.rtol * 1.0001:
            res = np.abs(r)
            cell = int(np.argmax(res)) if np.all(np.isfinite(res)) else -1
            raise SolveFailed(f"no convergence after {it} iterations: relative residual "
                              f"{rel:.3g} > {self.rtol:.3g} (largest in cell {cell})", rel, cell)
        if pin:
            x -= x.mean()
        return x, it, rel
