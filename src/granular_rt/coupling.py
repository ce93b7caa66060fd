"""Two-way coupling of the DEM grains and the Darcy-scale pore fluid (docs/design.md, section 3).

Every n_f DEM steps the grains are deposited on the pressure grid (:mod:`granular_rt.fluid.
deposition`), the pressure is advanced (compressible gas) or solved (incompressible liquid),
and each grain receives the seepage force

    F_i = -V_i sum_c w_ic grad(P)_c / (1 - Phi_c)        [N]

with the bilinear weights w_ic it was deposited with, so the force the grains of a cell
receive is exactly -(their volume / (1 - Phi_c)) grad(P)_c. Between solves the force follows
the grain's own velocity through its linearised drag, F_i(t) = F_i - beta_i (v_i(t) - v_i)
with beta_i = V_i sum_c w_ic mu Phi_c / (kappa_c (1 - Phi_c)) (the fluid velocity held at
the solve's): the drag is then integrated by the DEM step like a dashpot, and the interval is
not bound by the drag relaxation time rho_g kappa (1 - Phi) / (mu Phi) (~25 us for glass in
a 0.9 mPa s liquid, against DEM steps of ~1 us) as a force held constant would be.
The default n_f keeps the fastest grain's travel between solves below ``max_travel`` d.
"""

from __future__ import annotations

import math
import time

import numpy as np

from .config import FORCE_MEASURES, Numerics
from .coupling_control import ForcePredictor, IntervalController, coupling_bounds
from .dem import DEM
from .fluid import CompressibleSolver, FluidError, IncompressibleSolver, PressureGrid
from .fluid.deposition import GrainDeposit
from .fluid.linear import SolveFailed
from .fluid.model import FluidModel
from .fluid.operators import cell_gradient
from .fluid.solver import CellState, PressureSolver
from .seepage import force_densities, seepage_force

__all__ = ["FluidModel", "FluidCoupling", "seepage_force"]

_NUMERICS = Numerics()  # the config's defaults


class FluidCoupling:
    """A DEM coupled to a pore fluid on a pressure grid.

    Parameters
    ----------
    dem : the grains. model : :class:`FluidModel`. grid : the pressure grid (its box must be
    the DEM's). interval : DEM steps per fluid solve (None: automatic, see the module doc).
    max_travel : automatic interval: largest grain travel between solves [d].
    max_force_change : automatic interval: largest RMS change of the seepage force density
    between solves (with the trend predictor: departure from the trend) [buoyant weight
    density] (None: by predictor and fluid, :data:`DEFAULT_FORCE_CHANGE`).
    max_interval : automatic interval: upper bound [steps]. rtol : the pressure solves'
    relative residual (None: max_force_change x :data:`TOLERANCE_PER_FORCE_CHANGE`).
    predictor : between solves, "hold" the seepage force (plus the linearised self-drag)
    or follow its "trend", the per-grain rate of change over the last interval; with the
    trend the force-change bound measures the departure from the predicted force.
    force_measure : the force change as an RMS over the "grains" (cells weighted by their
    grain volume) or over the occupied "cells" alike.
    solver : a :class:`~granular_rt.fluid.PressureSolver` of another fluid (default: the
    gas or the liquid solver, by ``model.compressible``).
    """

    #: what a checkpoint holds (granular_rt.state): the last solve's fields, its drag density
    #: and the counters (the controller's and the predictor's state are their own; the force
    #: density is the predictor's ``previous``, held there)
    CHECKPOINT_STATE = (
        "porosity",
        "_conductivity_now",
        "velocity",
        "_gradient",
        "_drag_per_volume",
        "_weight_density",
        "n_solves",
        "solver_time",
    )

    def __init__(
        self,
        dem: DEM,
        model: FluidModel,
        grid: PressureGrid,
        *,
        interval: int | None = None,
        max_travel: float = _NUMERICS.coupling_max_travel,
        max_force_change: float | None = None,
        max_interval: int = 200,
        rtol: float | None = _NUMERICS.pressure_tolerance,
        predictor: str = _NUMERICS.coupling_predictor,
        force_measure: str = _NUMERICS.coupling_force_measure,
        solver: PressureSolver | None = None,
    ):
        box = dem.box
        if not (
            math.isclose(grid.width, box.width, rel_tol=1e-12)
            and math.isclose(grid.height, box.height, rel_tol=1e-12)
            and grid.periodic_x == box.periodic_x
        ):
            raise ValueError(
                f"pressure grid {grid.width} x {grid.height} m (periodic "
                f"{grid.periodic_x}) does not cover the DEM box {box.width} x "
                f"{box.height} m (periodic {box.periodic_x})"
            )
        if force_measure not in FORCE_MEASURES:
            raise ValueError(
                f"force measure {force_measure!r}: must be one of {list(FORCE_MEASURES)}"
            )
        self.force_measure = force_measure
        self.predictor = ForcePredictor(predictor, grid.n_cells)
        max_force_change, rtol = coupling_bounds(  # (the measured defaults where None)
            predictor, model.compressible, max_force_change, rtol
        )
        self.rtol = rtol
        self.controller = IntervalController(interval, max_travel, max_force_change, max_interval)
        self.dem = dem
        self.model = model
        self.grid = grid
        volume = math.pi * dem.diameter**3 / 6.0
        # buoyant weight per grain volume [N/m3]: the scale of the seepage force per volume
        self._weight_density = (
            (
                float(np.sum(dem.buoyant_mass))
                / float(np.sum(volume))
                * float(np.hypot(*dem.gravity))
            )
            if dem.n_grains
            else 1.0
        )
        self.deposit = GrainDeposit(grid)
        self._update_deposit()
        self.porosity, self._conductivity_now = model.porosity_and_conductivity(
            self.deposit.area_fraction
        )
        self.velocity = self.deposit.velocity.copy()
        if solver is not None:  # another fluid (fluid/solver.py)
            self.solver = solver
        elif model.compressible:
            self.solver = CompressibleSolver(
                grid, self.porosity, model.p_initial, rtol=rtol, plate_drag=model.plate_drag
            )
        else:
            self.solver = IncompressibleSolver(grid, rtol=rtol, plate_drag=model.plate_drag)
        self.solver.start(self._conductivity_now, self.velocity)
        self._gradient = np.zeros((grid.n_cells, 2))
        self.n_solves = 0
        self.solver_time = 0.0
        self._apply_seepage_force()
        self.controller.choose(dem, self.n_solves)

    # -- grid <-> grains ---------------------------------------------------------------
    def _update_deposit(self) -> None:
        d = self.dem
        self.deposit.update(d.pos, d.vel, d.diameter, d.chunk_lo)

    def _conductivity(self, porosity):
        return self.model.conductivity(porosity)

    @property
    def pressure(self) -> np.ndarray:
        """Pressure per cell, shaped (ny, nx) [Pa] (absolute for a gas, minus hydrostatic
        for a liquid)."""
        return self.solver.pressure.reshape(self.grid.ny, self.grid.nx)

    def pressure_gradient(self) -> np.ndarray:
        """Cell-centred pressure gradient (n_cells, 2) [Pa/m]."""
        g = self.grid
        cell_gradient(self.solver.pressure, g.nx, g.ny, g.dx, g.dy, g.periodic_x, self._gradient)
        return self._gradient

    # the last solve's force and self-drag densities: views of what the grains gather
    # (ForcePredictor.fields), set through these when a checkpoint is restored
    @property
    def _force_per_volume(self) -> np.ndarray:
        return self.predictor.fields[:, 0:2]

    @_force_per_volume.setter
    def _force_per_volume(self, value) -> None:
        self.predictor.fields[:, 0:2] = value

    @property
    def _drag_per_volume(self) -> np.ndarray:
        return self.predictor.fields[:, 2]

    @_drag_per_volume.setter
    def _drag_per_volume(self, value) -> None:
        self.predictor.fields[:, 2] = value

    def _apply_seepage_force(self, dt_fluid: float = 0.0) -> None:
        """Seepage force and self-drag per grain from the last solve; with the trend
        predictor also their rate of change since the solve before (dt_fluid [s] ago)."""
        g = self.grid
        d = self.dem
        predictor = self.predictor
        first = not predictor.started
        predictor.started = True
        after_a_solve = not first and dt_fluid > 0.0
        trend = after_a_solve and predictor.mode == "trend"
        measure = after_a_solve and self.controller.adaptive
        # held between solves (the drag): the gas velocity (a gas's pressure answers a change
        # of the grains' motion by diffusion, slower than a step beyond the cell scale) or
        # the liquid's total volume flux (incompressible: the constraint answers at once).
        # The force-change bound measures the change since the last solve (with the trend
        # predictor: the departure from the trend it predicted); the trend is the pressure
        # part's, -V_i sum_c w_ic (g_c - g_c,before) / dt_fluid at each grain (not the
        # self-drag's: that follows the grain's own velocity already)
        change = force_densities(
            self.solver.pressure,
            g.nx,
            g.ny,
            g.dx,
            g.dy,
            g.periodic_x,
            self.porosity,
            self._conductivity_now,
            self.velocity,
            self.model.plate_drag,
            self.model.compressible,
            predictor.fields,
            float(dt_fluid),
            self.deposit.grain_volume,
            measure,
            trend,
            self.force_measure == "grains",
        )
        if measure:
            self.controller.measured(change / self._weight_density)

        def fill(force, drag, force_rate):
            return seepage_force(
                d.pos,
                d.vel,
                d.diameter,
                d.inv_mass,
                g.nx,
                g.ny,
                g.dx,
                g.dy,
                g.periodic_x,
                predictor.fields,
                trend,
                force,
                drag,
                force_rate,
                d.chunk_lo,
            )

        relaxation_rate = d.set_external_force(fill)  # [1/s]
        if relaxation_rate * d.dt > 0.5:
            raise FluidError(
                f"fluid drag at DEM step {d.step_count} (t = {d.time:.6g} s): "
                f"relaxation time {1 / relaxation_rate:.3g} s is shorter than 2 "
                f"DEM steps (dt = {d.dt:.3g} s); lower numerics.dt"
            )

    def fluid_velocity(self) -> np.ndarray:
        """Interstitial fluid velocity per cell from Darcy, v = u - kappa grad P / (mu Phi)
        (n_cells, 2) [m/s]; between Hele-Shaw plates v = u - K (grad P + c_p u) / Phi, with
        K the gap's kappa_e / mu and c_p = 12 mu / b^2."""
        k = self._conductivity_now
        drive = self.pressure_gradient()
        if self.model.plate_drag > 0.0:
            drive = drive + self.model.plate_drag * self.velocity
        return self.velocity - (k / self.porosity)[:, None] * drive

    def fluid_mass(self) -> float:
        """Gas mass per unit depth rho_0 sum(Phi P A) / P_0 [kg/m] (compressible only)."""
        if not self.model.compressible:
            return math.nan
        return self.model.density * self.solver.mass() / self.model.p_initial

    # -- time stepping ---------------------------------------------------------------------
    # -- what the rest of the package reads ---------------------------------------------
    def describe(self) -> str:
        """The coupling in words (the files' ``coupling`` attribute and run.log)."""
        c = self.controller
        how = (
            f"fixed interval of {c.fixed} DEM steps"
            if c.fixed
            else f"adaptive: grain travel <= {c.max_travel:g} d, seepage-force change <= "
            f"{c.max_force_change:g} of the buoyant weight between solves (RMS over the "
            f"{self.force_measure})"
        )
        return (
            how
            + (
                "; the seepage force follows its trend between solves"
                if self.predictor.mode == "trend"
                else "; the seepage force is held between solves"
            )
            + f"; pressure solved to a relative residual of {self.rtol:.2g}"
            + (
                f"; the plates {self.model.gap * 1e3:.3g} mm apart hold the pore fluid back"
                if self.model.plate_drag > 0.0
                else ""
            )
        )

    @property
    def interval(self) -> int:
        """DEM steps from the last solve to the next."""
        return self.controller.interval

    @property
    def interval_reason(self) -> str:
        return self.controller.reason

    def solve(self, dt_fluid: float) -> None:
        """Deposit the grains and bring the pressure to the DEM's time (dt_fluid [s] since
        the last solve), then update the seepage forces."""
        t0 = time.perf_counter()
        self._update_deposit()
        phi_new, conductivity_new = self.model.porosity_and_conductivity(self.deposit.area_fraction)
        vel_new = self.deposit.velocity
        old = CellState(self.porosity, self._conductivity_now, self.velocity)
        new = CellState(phi_new, conductivity_new, vel_new)
        try:
            self.solver.advance(dt_fluid, old, new, self._conductivity)
        except (SolveFailed, FluidError) as exc:
            raise FluidError(
                f"fluid solve at DEM step {self.dem.step_count} (t = {self.dem.time:.6g} s): {exc}"
            ) from None
        self.porosity = phi_new
        self._conductivity_now = conductivity_new
        self.velocity[:] = vel_new
        self.n_solves += 1
        self._apply_seepage_force(float(dt_fluid))
        self.controller.choose(self.dem, self.n_solves)
        self.solver_time += time.perf_counter() - t0

    def advance(self, n_steps: int) -> None:
        """Advance the coupled system by n_steps DEM steps, solving the fluid every
        ``interval`` steps. The solve schedule does not depend on how the caller splits
        the steps (advance(a); advance(b) solves where advance(a + b) would), so that
        output and checkpoints do not change the run."""
        left = int(n_steps)
        control = self.controller
        while left > 0:
            n = control.steps_to_solve(left)
            self.dem.step(n)
            left -= n
            if control.stepped(n):
                self.solve(control.last_interval * self.dem.dt)

    def advance_to(self, t: float) -> None:
        """Advance until the DEM time reaches t [s] (to within one DEM step)."""
        n = int(round((t - self.dem.time) / self.dem.dt))
        if n > 0:
            self.advance(n)
