"""Geometric multigrid-preconditioned conjugate gradients for the 5-point pressure matrices.

The matrices of both solvers have the form ``A p = diag(d) p + L_t p`` on the cell-centred
grid: a non-negative diagonal term d (storage, imposed faces, or a pin) plus the weighted
Laplacian of face coefficients t. The preconditioner is one symmetric V-cycle:

- levels by 2 x 2 aggregation of cells (an odd row or column stays alone), down to <= 16
  cells, where the system is solved exactly (dense inverse);
- coarse face coefficients = half the sum of the fine faces they cover (the Galerkin sum
  halved: with piecewise-constant transfer the Galerkin coarse Laplacian is twice too
  strong, and halving it is the classical cure), coarse diagonal terms = their sum;
- restriction = sum over the aggregate, prolongation = injection (its transpose);
- red-black Gauss-Seidel, two sweeps: red then black before the coarse correction, black
  then red after, so that the V-cycle is symmetric and CG may use it. Two sweeps rather than
  one halve the CG iterations at the coupling's tolerances (4.1 -> 2.0 per liquid solve in
  the 400 d benchmark cell, 10 % less time per solve; equal time at 1e-8).

Everything runs in numba (one compiled call per solve, no Python per iteration). With
several numba threads the smoother of the levels of at least ``THREADED_CELLS`` cells runs
one colour at a time with the rows shared among the threads (:func:`.mg_levels.gs_colours`:
the same bits as the one-pass sweep); the rest is serial. All levels
live in flat arrays with zero-coefficient padding on either end, so that the interior of
every row is a branch-free loop the compiler vectorises; only the first and last cell of a
row (the periodic wrap) take the general path. For
pure-Neumann problems (closed incompressible cells) one cell is pinned, which fixes the free
constant without changing the solution's gradient; the caller removes the mean.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import njit

from .grid import PressureGrid
from .linear import SolveFailed
from .mg_levels import apply as _apply
from .mg_levels import dense as _dense
from .mg_levels import gs_colours as _gs_colours
from .mg_levels import gs_sweep as _gs_sweep
from .mg_levels import load_levels as _load_levels
from .mg_levels import prolong_add as _prolong_add
from .mg_levels import residual as _residual
from .mg_levels import restrict as _restrict

__all__ = ["GeometricMultigrid"]

COARSEST = 16
#: levels with at least this many cells smooth on every thread (measured in
#: benchmarks/fluid_solvers.py --threads: below it a thread launch per half-sweep costs
#: more than the second thread gives)
THREADED_CELLS = 16384
_NO_START = np.zeros(0)  # solve without a warm start


@njit(cache=True)
def _start(b, b_mean, x0, x0_shift, lo, rhs, x):
    """Level-0 right-hand side b - b_mean and start x0 - x0_shift (x0 empty: zero)."""
    for c in range(b.size):
        rhs[lo + c] = b[c] - b_mean
    if x0.size == 0:
        for c in range(b.size):
            x[lo + c] = 0.0
    else:
        for c in range(b.size):
            x[lo + c] = x0[c] - x0_shift


@njit(cache=True)
def _v_cycle(
    lnx, lny, loff, per, dfull, dinv, te, tn, x, b, r, coarse_inv, sweeps, threaded_levels
):
    """x = M^-1 b on level 0 (x, and b, r below level 0, are overwritten); the first
    ``threaded_levels`` levels smooth on every thread."""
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
            if l < threaded_levels:
                _gs_colours(nx, ny, wrap, o, dinv, te, tn, x, b, False)
            else:
                _gs_sweep(nx, ny, wrap, o, dinv, te, tn, x, b, False)
        _residual(nx, ny, wrap, o, dfull, te, tn, x, b, r)
        _restrict(nx, ny, o, r, lnx[l + 1], loff[l + 1], b)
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
            if l < threaded_levels:
                _gs_colours(nx, ny, wrap, o, dinv, te, tn, x, b, True)
            else:
                _gs_sweep(nx, ny, wrap, o, dinv, te, tn, x, b, True)


@njit(cache=True)
def _pcg(
    lnx,
    lny,
    loff,
    per,
    dfull,
    dinv,
    te,
    tn,
    rhs,
    x,
    rtol,
    maxiter,
    coarse_inv,
    sweeps,
    threaded_levels,
    mx,
    mr,
    r,
    p,
    q,
):
    """Preconditioned CG on level 0 (all vectors padded like the levels); returns
    (iterations, relative residual of the true residual b - A x). When the recurrence's
    residual has converged but the true one has not (rounding, near the precision limit),
    CG restarts from the current x, at most three times."""
    nx, ny, o = lnx[0], lny[0], loff[0]
    lo = np.uint64(o)
    hi = np.uint64(o + nx * ny)
    norm_b = 0.0
    for c in range(lo, hi):
        norm_b += rhs[c] * rhs[c]
    norm_b = math.sqrt(norm_b)
    if norm_b == 0.0:
        for c in range(lo, hi):
            x[c] = 0.0
        return 0, 0.0
    it = 0
    rel = 0.0
    for restart in range(4):
        _residual(nx, ny, per, o, dfull, te, tn, x, rhs, r)
        rr = 0.0
        for c in range(lo, hi):
            rr += r[c] * r[c]
        rel = math.sqrt(rr) / norm_b
        if rel <= rtol or it >= maxiter or restart == 3:
            break
        # r itself is the V-cycle's level-0 right-hand side (read only there; the levels
        # below it are the V-cycle's scratch, which CG never reads)
        _v_cycle(
            lnx,
            lny,
            loff,
            per,
            dfull,
            dinv,
            te,
            tn,
            mx,
            r,
            mr,
            coarse_inv,
            sweeps,
            threaded_levels,
        )
        rz = 0.0
        for c in range(lo, hi):
            p[c] = mx[c]
            rz += r[c] * mx[c]
        while it < maxiter:
            it += 1
            _apply(nx, ny, per, o, dfull, te, tn, p, q)
            pq = 0.0
            for c in range(lo, hi):
                pq += p[c] * q[c]
            if pq <= 0.0:
                break
            alpha = rz / pq
            rr = 0.0
            for c in range(lo, hi):
                x[c] += alpha * p[c]
                r[c] -= alpha * q[c]
                rr += r[c] * r[c]
            if math.sqrt(rr) <= rtol * norm_b:
                break
            _v_cycle(
                lnx,
                lny,
                loff,
                per,
                dfull,
                dinv,
                te,
                tn,
                mx,
                r,
                mr,
                coarse_inv,
                sweeps,
                threaded_levels,
            )
            rz_new = 0.0
            for c in range(lo, hi):
                rz_new += r[c] * mx[c]
            beta = rz_new / rz
            rz = rz_new
            for c in range(lo, hi):
                p[c] = mx[c] + beta * p[c]
    return it, rel


class GeometricMultigrid:
    """Solve ``(diag(d) + L_t) x = b`` to ``||b - A x|| <= rtol ||b||`` on a PressureGrid.

    ``solve(d, t, b, x0)`` takes the diagonal term per cell and the face coefficients in the
    grid's face order. With ``pin=True`` (a singular, pure-Neumann system) cell 0 is pinned
    and the returned solution has zero mean.
    """

    def __init__(self, grid: PressureGrid, rtol: float = 1e-8, maxiter: int = 500, sweeps: int = 2):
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
        pad = nx + 2  # zero coefficients beyond either end of the levels
        self.loff = (pad + np.concatenate([[0], np.cumsum(sizes)[:-1]])).astype(np.int64)
        total = int(sizes.sum()) + 2 * pad
        self._lo, self._hi = pad, pad + grid.n_cells
        self._d, self._dfull, self._dinv, self._te, self._tn = (np.zeros(total) for _ in range(5))
        self._work = [np.zeros(total) for _ in range(7)]
        self.iterations = 0
        self.residual = 0.0
        self._loaded = False

    def _load(self, d, t, pin_add=0.0):
        _load_levels(
            self.lnx,
            self.lny,
            self.loff,
            self.grid.periodic_x,
            np.ascontiguousarray(d, dtype=np.float64),
            np.ascontiguousarray(t, dtype=np.float64),
            float(pin_add),
            self._d,
            self._te,
            self._tn,
            self._dfull,
            self._dinv,
        )
        lc = self.lnx.size - 1
        cx, cy, o = int(self.lnx[lc]), int(self.lny[lc]), int(self.loff[lc])
        dense = _dense(cx, cy, self.grid.periodic_x, o, self._dfull, self._te, self._tn)
        try:
            self._coarse_inv = np.linalg.inv(dense)
        except np.linalg.LinAlgError:  # singular without a pin: the pseudo-inverse
            self._coarse_inv = np.linalg.pinv(dense)

    def threaded_levels(self) -> int:
        """How many levels smooth on every thread: those of >= THREADED_CELLS cells when
        numba has more than one thread, none otherwise."""
        if numba.get_num_threads() == 1:
            return 0
        return int(np.sum(self.lnx * self.lny >= THREADED_CELLS))

    def solve(self, d, t, b, x0=None, pin: bool = False, same_matrix: bool = False):
        """Return (x, iterations, relative residual). ``same_matrix``: d and t are those of
        the previous call (the levels are not rebuilt)."""
        b = np.ascontiguousarray(b, dtype=np.float64)
        if not (same_matrix and self._loaded):
            # a pin in cell 0 fixes the free constant of a pure-Neumann system
            self._load(d, t, (float(t.mean()) if t.size else 1.0) if pin else 0.0)
            self._loaded = True
        lo, hi = self._lo, self._hi
        rhs, x, mx, mr, r, p, q = self._work
        # the pinned system's solution has x[0] = 0 (its rows sum to t_mean x[0] = sum b = 0):
        # a warm start in the zero-mean gauge would put a residual of t_mean x0[0] in cell 0,
        # often larger than b itself, so the start is shifted by x0[0]
        start = _NO_START if x0 is None else np.ascontiguousarray(x0, dtype=np.float64)
        _start(
            b,
            float(b.mean()) if pin else 0.0,
            start,
            float(start[0]) if (pin and start.size) else 0.0,
            lo,
            rhs,
            x,
        )
        it, rel = _pcg(
            self.lnx,
            self.lny,
            self.loff,
            self.grid.periodic_x,
            self._dfull,
            self._dinv,
            self._te,
            self._tn,
            rhs,
            x,
            self.rtol,
            self.maxiter,
            self._coarse_inv,
            self.sweeps,
            self.threaded_levels(),
            mx,
            mr,
            r,
            p,
            q,
        )
        self.iterations, self.residual = it, rel
        if not rel <= self.rtol * 1.0001:
            res = np.abs(r[lo:hi])
            cell = int(np.argmax(res)) if np.all(np.isfinite(res)) else -1
            raise SolveFailed(
                f"no convergence after {it} iterations: relative residual "
                f"{rel:.3g} > {self.rtol:.3g} (largest in cell {cell})",
                rel,
                cell,
            )
        out = x[lo:hi].copy()
        if pin:
            out -= out.mean()
        return out, it, rel
