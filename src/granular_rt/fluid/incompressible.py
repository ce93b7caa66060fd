"""Incompressible pore fluid: div(kappa/mu grad P) = div u (docs/design.md, section 3).

P is the pressure minus hydrostatic [Pa]. Finite volumes on the cell-centred grid: the total
volume flux (1 - Phi) u + Phi v = u - (kappa/mu) grad P through a face is

    Q_f = (U_f - K_f (P_hi - P_lo) / h) L_f        (lo -> hi, per unit depth [m2/s])

with U_f the mean normal grain velocity of the two cells and K_f the harmonic mean of
kappa/mu. Between the plates of a Hele-Shaw cell the plates hold back part of the fluid the
grains carry: the total flux is u + w with w = -K (grad P + c_p u) (c_p = 12 mu / b^2, K the
gap's kappa_e / mu), so U_f is the face mean of (1 - c_p K) u. Every cell's net outflow is
zero. Closed walls carry no flux (pure Neumann: the right-hand side sums to zero by
construction and the mean of P is fixed at zero); test-only Dirichlet faces impose a pressure
on a wall instead.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..errors import FluidError
from .grid import PressureGrid
from .linear import make_linear_solver
from .operators import DirichletFaces, darcy_faces, divergence
from .solver import CellState, PressureSolver

__all__ = ["IncompressibleSolver"]


@njit(cache=True)
def _extrapolate(p, p_before, factor):
    """p + factor (p - p_before): the warm start along the last two solutions' trend."""
    out = np.empty_like(p)
    for c in range(p.size):
        out[c] = p[c] + factor * (p[c] - p_before[c])
    return out


@njit(cache=True)
def _carried_velocity(velocity, conductivity, plate_drag):
    """(1 - c_p K_c) u_c: the grain velocity whose volume flux the pore fluid carries along
    between a Hele-Shaw cell's plates [m/s]."""
    out = np.empty_like(velocity)
    for c in range(velocity.shape[0]):
        share = 1.0 - plate_drag * conductivity[c]
        out[c, 0] = share * velocity[c, 0]
        out[c, 1] = share * velocity[c, 1]
    return out


@njit(cache=True)
def _first_non_finite(x):
    """Index of the first non-finite entry (-1: none)."""
    for c in range(x.size):
        if not math.isfinite(x[c]):
            return c
    return -1


class IncompressibleSolver(PressureSolver):
    """Pressure from the grains' velocity field, warm-started from the previous solution.

    Parameters
    ----------
    grid : the pressure grid. rtol : relative residual of the linear solve.
    dirichlet : optional :class:`DirichletFaces` (tests: imposed pressures on walls).
    plate_drag : 12 mu / b^2 of a Hele-Shaw cell's plates [Pa s/m2] (0: none).
    """

    compressible = False
    #: what a checkpoint holds (granular_rt.state): the pressure, the solve before it (the
    #: warm start's trend) and the last solve's coefficients, flux divergence and source
    CHECKPOINT_STATE = (
        "pressure",
        "_previous_pressure",
        "_conductivity",
        "_source",
        "_t",
        "_u_face",
        "_div",
        "_last_dt",
    )

    def __init__(
        self,
        grid: PressureGrid,
        rtol: float = 1e-8,
        dirichlet: DirichletFaces | None = None,
        method: str = "multigrid",
        plate_drag: float = 0.0,
    ):
        self.grid = grid
        self.dirichlet = dirichlet
        self.plate_drag = float(plate_drag)
        self.linear = make_linear_solver(grid, method, rtol)
        self.pressure = np.zeros(grid.n_cells)
        self._previous_pressure = None  # the solve before the last: the warm start's trend
        self._t = np.zeros(grid.face_lo.size)
        self._u_face = np.zeros(grid.face_lo.size)
        self._div = np.zeros(grid.n_cells)
        self._b = np.zeros(grid.n_cells)
        self._no_diagonal = np.zeros(grid.n_cells)
        self._source = None  # the volume source of the last solve per cell [m2/s] (None: 0)
        self._conductivity = None  # kappa / mu of the last solve per cell [m2/(Pa s)]
        self._last_dt = 0.0  # time between the last two solves [s] (0: none yet)

    def advance(self, dt: float, old: CellState, new: CellState, conductivity_of) -> None:
        """The pressure of the grains' state ``new``, ``dt`` [s] after the last solve, warm
        started along the last two solutions' trend scaled to this interval (at most twice
        the last step)."""
        trend = min(dt / self._last_dt, 2.0) if self._last_dt > 0.0 else 0.0
        self.solve(new.conductivity, new.velocity, extrapolate=trend)
        self._last_dt = float(dt)

    def start(self, conductivity, velocity) -> None:
        """The pressure of the grains' first state (a liquid has no pressure of its own)."""
        self.solve(conductivity, velocity)

    def solve(
        self,
        conductivity: np.ndarray,
        velocity: np.ndarray,
        source: np.ndarray | None = None,
        extrapolate: float = 0.0,
    ) -> np.ndarray:
        """Solve for P [Pa] given kappa/mu per cell [m2/(Pa s)] and the grain velocity field
        (n_cells, 2) [m/s]; returns (and keeps) the pressure per cell.

        ``source`` (tests): a volume source per cell [1/s], div(total flux) = source, i.e.
        div(kappa/mu grad P) = div u - source. ``extrapolate``: the warm start is
        P + extrapolate (P - P_before), the last two solutions' trend (the ratio of the
        time since the last solve to the time between the last two; 0: P itself).
        """
        g = self.grid
        if self.plate_drag > 0.0:  # the part of the grains' flux the plates let through
            velocity = _carried_velocity(velocity, conductivity, self.plate_drag)
        darcy_faces(
            conductivity,
            velocity,
            g.face_lo,
            g.face_hi,
            g.face_axis,
            g.face_h,
            g.face_len,
            self._t,
            self._u_face,
            self._div,
        )
        b = np.negative(self._div, out=self._b)
        if source is not None:
            b = b + np.asarray(source, dtype=np.float64) * g.cell_area
            self._source = b + self._div
        else:
            self._source = None  # zero
        diag = self._no_diagonal
        if self.dirichlet is not None:
            diag = np.zeros(g.n_cells)
            tb = conductivity[self.dirichlet.cells] * self.dirichlet.factor
            np.add.at(diag, self.dirichlet.cells, tb)
            np.add.at(b, self.dirichlet.cells, tb * self.dirichlet.pressure)
        x0 = self.pressure
        if extrapolate > 0.0 and self._previous_pressure is not None:
            x0 = _extrapolate(self.pressure, self._previous_pressure, float(extrapolate))
        p, _, _ = self.linear.solve(diag, self._t, b, x0=x0, pin=self.dirichlet is None)
        bad = _first_non_finite(p)
        if bad >= 0:
            raise FluidError(f"non-finite pressure in cell {bad} (i={bad % g.nx}, j={bad // g.nx})")
        self._previous_pressure = self.pressure
        self.pressure = p
        self._conductivity = conductivity
        return self.pressure

    def face_flux(self) -> np.ndarray:
        """Total volume flux Q_f through every face of the last solve [m2/s per unit depth]."""
        g = self.grid
        p = self.pressure
        return self._u_face * g.face_len - self._t * (p[g.face_hi] - p[g.face_lo])

    def boundary_outflow(self) -> np.ndarray:
        """Outflow through each Dirichlet face of the last solve [m2/s per unit depth]."""
        d = self.dirichlet
        if d is None:
            return np.zeros(0)
        tb = self._conductivity[d.cells] * d.factor
        return tb * (self.pressure[d.cells] - d.pressure)

    def flux_divergence(self) -> np.ndarray:
        """Net outflow of every cell minus its source [m2/s per unit depth]: zero to the
        solver tolerance."""
        g = self.grid
        out = np.zeros(g.n_cells)
        divergence(self.face_flux(), g.face_lo, g.face_hi, out)
        if self.dirichlet is not None:
            np.add.at(out, self.dirichlet.cells, self.boundary_outflow())
        return out if self._source is None else out - self._source

    def residual_scale(self) -> float:
        """The norm the relative residual refers to (of the right-hand side)."""
        return float(np.linalg.norm(self._div))
