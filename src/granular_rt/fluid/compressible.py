"""Compressible pore gas (ideal, isothermal): Crank-Nicolson finite volumes (DESIGN section 3).

The fluid mass per unit depth is proportional to sum_c Phi_c P_c A_c (P absolute [Pa]). Its
conservation law

    d(Phi P)/dt + div(Phi P u) = div(P (kappa/mu) grad P)

(whose non-conservative form is the paper's equation) is discretised on the cell-centred grid
from t_n to t_{n+1} = t_n + dt as

    A (Phi1 P1 - Phi0 P0) / dt + div_h(Phi P* u) + (L_T P1 + L_T P0) / 2 = 0

with the weighted Laplacian L_T of face coefficients T_f = K_f Pbar_f L_f / h (K = kappa/mu at
the half step, harmonic mean on faces; Pbar_f the face mean of the extrapolated half-step
pressure P* = (3 P_n - P_{n-1}) / 2), and the grain flux Phi P* u at the half step. The
coefficient is extrapolated rather than iterated: the scheme stays second order in time, the
system is linear, symmetric and positive definite (solved by AMG-preconditioned CG for the
increment P1 - P0), and because div_h and L_T both telescope, the total sum(Phi P A) of a
closed cell changes only by the linear solver's residual, which is then removed exactly by a
uniform correction of the increment (so mass is conserved to rounding, not to the tolerance).
"""

from __future__ import annotations

import numpy as np

from .errors import FluidError
from .grid import PressureGrid
from .linear import make_linear_solver
from .operators import (
    DirichletFaces,
    apply_laplacian,
    divergence,
    face_normal_velocity,
    face_transmissibility,
)

__all__ = ["CompressibleSolver", "ATMOSPHERE"]

#: default initial absolute pressure [Pa]
ATMOSPHERE = 101325.0


class CompressibleSolver:
    """Absolute gas pressure advanced in time.

    Parameters
    ----------
    grid : the pressure grid. porosity : initial Phi per cell. p_initial : uniform initial
    absolute pressure [Pa]. rtol : relative residual of each linear solve.
    dirichlet : optional :class:`DirichletFaces` (tests only; mass is then not conserved).
    """

    compressible = True

    def __init__(self, grid: PressureGrid, porosity: np.ndarray, p_initial: float = ATMOSPHERE,
                 rtol: float = 1e-8, dirichlet: DirichletFaces | None = None,
                 method: str = "multigrid"):
        self.grid = grid
        self.dirichlet = dirichlet
        self.linear = make_linear_solver(grid, method, rtol)
        self.pressure = np.full(grid.n_cells, float(p_initial))
        self._previous: np.ndarray | None = None
        self.porosity = np.array(porosity, dtype=np.float64)
        nf = grid.face_lo.size
        self._k_face = np.zeros(nf)
        self._u_face = np.zeros(nf)
        self._phi_half = np.zeros(grid.n_cells)
        self._tmp = np.zeros(grid.n_cells)
        # unit-coefficient Laplacian for the solid-flux correction (fixed matrix)
        self._unit_t = grid.face_len / grid.face_h
        # a looser tolerance suffices: what is left of the mismatch is 1e-6 of it
        self._unit_solver = make_linear_solver(grid, method, max(rtol, 1e-6))
        self._psi = np.zeros(grid.n_cells)

    def mass(self, porosity: np.ndarray | None = None) -> float:
        """sum(Phi P A) [Pa m2 per unit depth]; times rho_0 / P_0 it is the gas mass [kg/m]."""
        phi = self.porosity if porosity is None else porosity
        return float(np.dot(phi, self.pressure) * self.grid.cell_area)

    def _solid_flux(self, dt, phi0, phi1):
        """Solid volume flux through faces [m2/s per unit depth] whose discrete divergence is
        exactly the deposited porosity change (up to its cell mean, which the nonlinear
        2D -> 3D mapping does not conserve): (1 - Phi) U at the half step plus the smallest
        correction -grad(psi) that closes the books. Without it the scheme would not reduce
        to the incompressible one when the gas barely compresses (dP/P0 ~ 1e-4 in the
        runs): a mismatch between the grains' deposited and advected volume, multiplied by
        P0, is a spurious gas source of the order of the grains' own flux."""
        g = self.grid
        solid = (1.0 - 0.5 * (self._phi_half[g.face_lo] + self._phi_half[g.face_hi])) \
            * self._u_face * g.face_len
        divergence(solid, g.face_lo, g.face_hi, self._tmp)
        defect = (phi1 - phi0) * (g.cell_area / dt) - self._tmp
        psi, _, _ = self._unit_solver.solve(np.zeros(g.n_cells), self._unit_t, defect,
                                            x0=self._psi, pin=True)
        self._psi = psi
        return solid + self._unit_t * (psi[g.face_lo] - psi[g.face_hi])

    def step(self, dt: float, porosity_new: np.ndarray, conductivity_half: np.ndarray,
             velocity_half: np.ndarray) -> np.ndarray:
        """Advance by dt [s] to the porosity ``porosity_new``, with kappa/mu per cell at the
        half step [m2/(Pa s)] and the grain velocity field at the half step (n_cells, 2)
        [m/s]. Returns (and keeps) the new absolute pressure per cell [Pa]."""
        g = self.grid
        area = g.cell_area
        p0 = self.pressure
        p_star = p0 if self._previous is None else 1.5 * p0 - 0.5 * self._previous
        phi0 = self.porosity
        phi1 = np.asarray(porosity_new, dtype=np.float64)
        np.multiply(0.5, phi0 + phi1, out=self._phi_half)
        # T_f = K_f Pbar_f L_f / h
        face_transmissibility(conductivity_half, g.face_lo, g.face_hi, g.face_h, g.face_len,
                              self._k_face)
        t = self._k_face * (0.5 * (p_star[g.face_lo] + p_star[g.face_hi]))
        # gas volume carried with the grains, G = U - S through faces (lo -> hi, Phi u in the
        # continuum), with the solid flux S made consistent with the deposited porosity change
        face_normal_velocity(velocity_half, g.face_lo, g.face_hi, g.face_axis, self._u_face)
        gas_face = self._u_face * g.face_len - self._solid_flux(dt, phi0, phi1)
        adv_face = gas_face * (0.5 * (p_star[g.face_lo] + p_star[g.face_hi]))
        adv = np.zeros(g.n_cells)
        divergence(adv_face, g.face_lo, g.face_hi, adv)
        apply_laplacian(t, g.face_lo, g.face_hi, p0, self._tmp)
        storage = phi1 * (area / dt)
        rhs = (phi0 - phi1) * p0 * (area / dt) - adv - self._tmp
        diag = storage.copy()
        if self.dirichlet is not None:
            d = self.dirichlet
            tb = conductivity_half[d.cells] * d.factor * 0.5 * (p_star[d.cells] + d.pressure)
            np.add.at(diag, d.cells, 0.5 * tb)
            np.add.at(rhs, d.cells, -tb * (p0[d.cells] - d.pressure))
        half_t = 0.5 * t
        delta, _, _ = self.linear.solve(diag, half_t, rhs, x0=None if self._previous is None
                                        else p0 - self._previous)
        if self.dirichlet is None:
            # put the solver's residual total back: sum(A delta) = sum(storage * delta)
            # because the Laplacian's columns sum to zero
            delta += (rhs.sum() - (storage * delta).sum()) / storage.sum()
        p1 = p0 + delta
        bad = ~(p1 > 0.0)  # also catches NaN
        if bad.any():
            c = int(np.flatnonzero(bad)[0])
            i, j = c % g.nx, c // g.nx
            raise FluidError(f"absolute pressure {p1[c]:.6g} Pa in cell {c} (i={i}, j={j}): "
                             "must be finite and > 0 (time step too long for the gas "
                             "compression, or a blow-up)")
        self._previous = p0
        self.pressure = p1
        self.porosity = phi1.copy()
        return self.pressure
