"""Algebraic-multigrid-preconditioned conjugate gradients with a reused hierarchy.

The pressure matrices change a little between solves (the grains move), so the smoothed-
aggregation hierarchy (pyamg) of an earlier matrix stays an excellent preconditioner for the
new one: it is rebuilt only when the iteration count has grown well beyond the count right
after the last build. Conjugate gradients on the current matrix keep every solve exact to its
tolerance whichever hierarchy preconditions it.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import LinearOperator

from ..errors import SolveFailed

__all__ = ["AMGCG", "PyAMGSolver", "SolveFailed", "make_linear_solver", "METHODS"]


class AMGCG:
    """Solve SPD (or consistent singular SPD) systems to ``||b - A x|| <= rtol ||b||``."""

    def __init__(self, rtol: float = 1e-8, maxiter: int = 300, singular: bool = False):
        self.rtol = float(rtol)
        self.maxiter = int(maxiter)
        self.singular = singular
        self._ml = None
        self._iters_at_build = 0
        self.iterations = 0
        self.residual = 0.0
        self.n_builds = 0
        self.n_solves = 0

    def _build(self, A: sp.csr_matrix) -> None:
        import pyamg  # only this alternative solver needs it

        B = np.ones((A.shape[0], 1))
        self._ml = pyamg.smoothed_aggregation_solver(A, B=B, max_coarse=64, symmetry="symmetric")
        self.n_builds += 1
        self._iters_at_build = None

    def _cg(self, A, b, x0):
        import pyamg

        residuals: list[float] = []
        M = self._ml.aspreconditioner(cycle="V")
        if self.singular:
            # keep the preconditioned residual out of the null space (constants)
            v_cycle = M

            def project(r):
                z = v_cycle @ r
                return z - z.mean()

            M = LinearOperator(A.shape, matvec=project, dtype=np.float64)
        x, info = pyamg.krylov.cg(
            A, b, x0=x0, tol=self.rtol, maxiter=self.maxiter, M=M, residuals=residuals
        )
        norm_b = np.linalg.norm(b)
        rel = float(np.linalg.norm(b - A @ x) / norm_b)
        return x, len(residuals) - 1, rel

    def solve(self, A: sp.csr_matrix, b: np.ndarray, x0: np.ndarray | None = None):
        """Return x; raises :class:`SolveFailed` if even a fresh hierarchy does not converge."""
        self.n_solves += 1
        if self.singular:
            b = b - b.mean()
        if not np.all(np.isfinite(b)):
            bad = int(np.flatnonzero(~np.isfinite(b))[0])
            raise SolveFailed(f"non-finite right-hand side in cell {bad}", np.nan, bad)
        if not np.any(b):
            self.iterations, self.residual = 0, 0.0
            return np.zeros_like(b)
        x0 = np.zeros_like(b) if x0 is None else x0
        fresh = self._ml is None
        if fresh:
            self._build(A)
        x, it, rel = self._cg(A, b, x0)
        if not rel <= self.rtol * 1.0001 and not fresh:
            self._build(A)
            fresh = True
            x, it, rel = self._cg(A, b, x0)
        if not rel <= self.rtol * 1.0001:
            r = np.abs(b - A @ x)
            cell = int(np.argmax(r)) if np.all(np.isfinite(r)) else -1
            raise SolveFailed(
                f"no convergence after {it} iterations: relative residual "
                f"{rel:.3g} > {self.rtol:.3g} (largest in cell {cell})",
                rel,
                cell,
            )
        if self._iters_at_build is None:
            self._iters_at_build = it
        elif it > 2 * self._iters_at_build + 4:
            self._ml = None  # rebuild on the next solve
        self.iterations, self.residual = it, rel
        if self.singular:
            x = x - x.mean()
        return x


class PyAMGSolver:
    """The grid-operator interface of :class:`~granular_rt.fluid.multigrid.GeometricMultigrid`
    on top of :class:`AMGCG` (assembles the sparse matrix each solve)."""

    def __init__(self, grid, rtol: float = 1e-8):
        from .operators import FaceMatrix

        self.grid = grid
        self.rtol = float(rtol)
        self._matrix = FaceMatrix(grid)
        self._amg = {False: AMGCG(rtol=rtol), True: AMGCG(rtol=rtol, singular=True)}
        self.iterations = 0
        self.residual = 0.0

    def solve(self, d, t, b, x0=None, pin: bool = False, same_matrix: bool = False):
        A = self._matrix.assemble(np.asarray(d, dtype=np.float64), t)
        amg = self._amg[pin]
        x = amg.solve(A, b, x0)
        self.iterations, self.residual = amg.iterations, amg.residual
        return x, amg.iterations, amg.residual


METHODS = ("multigrid", "pyamg")


def make_linear_solver(grid, method: str = "multigrid", rtol: float = 1e-8):
    """A solver of ``(diag(d) + L_t) x = b`` on ``grid``: ``multigrid`` (geometric, numba;
    the default, measured faster) or ``pyamg`` (smoothed aggregation)."""
    if method == "multigrid":
        from .multigrid import GeometricMultigrid

        return GeometricMultigrid(grid, rtol=rtol)
    if method == "pyamg":
        return PyAMGSolver(grid, rtol=rtol)
    raise ValueError(f"linear solver {method!r}: must be one of {list(METHODS)}")
