"""Two-way coupling of the DEM grains and the Darcy-scale pore fluid (DESIGN section 3).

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
from dataclasses import dataclass

import numpy as np
from numba import njit

from .config import PREDICTORS, Config, Fluid, Numerics
from .dem import DEM
from .fluid import (
    CompressibleSolver,
    FluidError,
    IncompressibleSolver,
    PressureGrid,
    permeability,
    porosity_from_area_fraction,
)
from .fluid.closures import porosity_and_conductivity, rule_codes
from .fluid.deposition import GrainDeposit, cic_stencil
from .fluid.linear import SolveFailed
from .fluid.operators import cell_gradient, gradient_at

__all__ = ["FluidModel", "FluidCoupling", "seepage_force"]

_NO_RATE = np.zeros((0, 2))  # seepage_force without the trend

# default bounds of the seepage-force change between solves [buoyant weight], by predictor
# and fluid, measured against a solve at every step (benchmarks/coupling_interval.py, six
# seeds; docs/fluid.md). Holding the force: in a 0.9 mPa s liquid 0.01 slows a creeping
# pack by 8 +- 2 %, 0.003 by 0.7 +- 1.8 %; in air 0.01 costs 0.8 +- 0.2 %. Following its
# trend, the bound applies to the departure from the trend: see docs/fluid.md.
DEFAULT_FORCE_CHANGE = {("hold", "gas"): 0.01, ("hold", "liquid"): 0.003,
                        ("trend", "gas"): 0.03, ("trend", "liquid"): 0.003}

_FLUID, _NUMERICS = Fluid(), Numerics()  # the config's defaults


@njit(cache=True, error_model="numpy")
def seepage_force(pos, vel, diameter, inv_mass, nx, ny, dx, dy, periodic_x,
                  force_per_volume, drag_per_volume, rate_per_volume, out, out_drag, out_rate):
    """Seepage force and its linearised self-drag per grain (and the force's trend);
    returns the fastest drag relaxation rate max_i beta_i / m_i [1/s] (``inv_mass``: 1/m_i).

    out_i = -V_i sum_c w_ic g_c + beta_i v_i and out_drag_i = beta_i = V_i sum_c w_ic b_c,
    with g_c = grad(P)_c / (1 - Phi_c) [Pa/m] ((n_cells, 2)) and b_c = mu Phi_c / (kappa_c
    (1 - Phi_c)) [Pa s/m2]: the DEM then applies out_i - beta_i v_i, which equals the seepage
    force at the solve and follows the grain's own velocity changes until the next one.
    With ``rate_per_volume`` (n_cells, 2) [Pa/m/s] not empty, also out_rate_i = -V_i sum_c
    w_ic r_c [N/s], the trend of the pressure part at the grain."""
    with_rate = rate_per_volume.shape[0] > 0
    fastest = 0.0
    for i in range(pos.shape[0]):
        d = diameter[i]
        v = math.pi * d * d * d / 6.0
        c00, c10, c01, c11, w00, w10, w01, w11 = cic_stencil(
            pos[i, 0], pos[i, 1], nx, ny, dx, dy, periodic_x)
        gx = (w00 * force_per_volume[c00, 0] + w10 * force_per_volume[c10, 0]
              + w01 * force_per_volume[c01, 0] + w11 * force_per_volume[c11, 0])
        gy = (w00 * force_per_volume[c00, 1] + w10 * force_per_volume[c10, 1]
              + w01 * force_per_volume[c01, 1] + w11 * force_per_volume[c11, 1])
        beta = v * (w00 * drag_per_volume[c00] + w10 * drag_per_volume[c10]
                    + w01 * drag_per_volume[c01] + w11 * drag_per_volume[c11])
        out[i, 0] = -v * gx + beta * vel[i, 0]
        out[i, 1] = -v * gy + beta * vel[i, 1]
        out_drag[i] = beta
        fastest = max(fastest, beta * inv_mass[i])
        if with_rate:
            out_rate[i, 0] = -v * (w00 * rate_per_volume[c00, 0]
                                   + w10 * rate_per_volume[c10, 0]
                                   + w01 * rate_per_volume[c01, 0]
                                   + w11 * rate_per_volume[c11, 0])
            out_rate[i, 1] = -v * (w00 * rate_per_volume[c00, 1]
                                   + w10 * rate_per_volume[c10, 1]
                                   + w01 * rate_per_volume[c01, 1]
                                   + w11 * rate_per_volume[c11, 1])
    return fastest


@njit(cache=True)
def _max_speed2(vel):
    m = 0.0
    for i in range(vel.shape[0]):
        m = max(m, vel[i, 0] * vel[i, 0] + vel[i, 1] * vel[i, 1])
    return m


@njit(cache=True)
def _force_densities(pressure, nx, ny, dx, dy, periodic_x, porosity, conductivity,
                     held_is_porosity, new, drag, previous, rate, dt_fluid, grain_volume,
                     measure, trend):
    """One pass over the cells after a solve: the seepage force density g = grad P / (1 -
    Phi) (``new``; grad P cell-centred, :func:`~granular_rt.fluid.operators.gradient_at`)
    and the self-drag density (held / K) / (1 - Phi) (``drag``; held: Phi for a gas, 1 for a
    liquid); with ``measure`` the RMS over occupied cells of g minus what the predictor
    expected (``previous``, plus ``rate`` dt_fluid with ``trend``); with ``trend`` the new
    rate (g - previous) / dt_fluid. ``previous`` becomes g. Returns the RMS."""
    s = 0.0
    n = 0
    for j in range(ny):
        for i in range(nx):
            c = j * nx + i
            solid = 1.0 - porosity[c]
            grad_x, grad_y = gradient_at(pressure, i, j, nx, ny, dx, dy, periodic_x)
            gx = grad_x / solid
            gy = grad_y / solid
            new[c, 0] = gx
            new[c, 1] = gy
            held = porosity[c] if held_is_porosity else 1.0
            drag[c] = (held / conductivity[c]) / solid
            px = previous[c, 0]
            py = previous[c, 1]
            if measure and grain_volume[c] > 0.0:
                ex = px + rate[c, 0] * dt_fluid if trend else px
                ey = py + rate[c, 1] * dt_fluid if trend else py
                a = gx - ex
                b = gy - ey
                s += a * a + b * b
                n += 1
            if trend:
                rate[c, 0] = (gx - px) / dt_fluid
                rate[c, 1] = (gy - py) / dt_fluid
            previous[c, 0] = gx
            previous[c, 1] = gy
    return math.sqrt(s / n) if n else 0.0


@dataclass(frozen=True)
class FluidModel:
    """The fluid and its Darcy-scale closures.

    viscosity [Pa s]; compressible: ideal gas (absolute pressure) or incompressible liquid;
    grain_diameter: the d in the permeability [m]; mapping / closure: names from
    :data:`granular_rt.fluid.MAPPINGS` / :data:`~granular_rt.fluid.CLOSURES`; phi_max: porosity
    cap [1]; p_initial: initial absolute pressure of a gas [Pa]; density: rho_f [kg/m3] (the
    gas mass diagnostic). The defaults are the config's (:class:`granular_rt.config.Fluid`).
    """

    viscosity: float
    compressible: bool
    grain_diameter: float
    mapping: str = _FLUID.porosity_mapping
    closure: str = _FLUID.permeability_closure
    phi_max: float = _FLUID.porosity_max
    p_initial: float = _FLUID.pressure_initial
    density: float = _FLUID.density

    @classmethod
    def from_config(cls, cfg: Config) -> FluidModel:
        f = cfg.fluid
        return cls(viscosity=f.viscosity, compressible=f.compressible,
                   grain_diameter=cfg.grains.diameter, mapping=f.porosity_mapping,
                   closure=f.permeability_closure, phi_max=f.porosity_max,
                   p_initial=f.pressure_initial, density=f.density)

    def porosity(self, area_fraction):
        return porosity_from_area_fraction(area_fraction, self.mapping, self.phi_max)

    def porosity_and_conductivity(self, area_fraction):
        """Phi and kappa / mu [m2/(Pa s)] per cell in one compiled pass (what
        :meth:`porosity` and :meth:`permeability` / viscosity give)."""
        s2 = np.ascontiguousarray(area_fraction, dtype=np.float64)
        phi = np.empty_like(s2)
        conductivity = np.empty_like(s2)
        mapping, closure = rule_codes(self.mapping, self.closure)
        porosity_and_conductivity(s2, mapping, self.phi_max, self.grain_diameter, closure,
                                  self.viscosity, phi, conductivity)
        return phi, conductivity

    def permeability(self, porosity):
        return permeability(porosity, self.grain_diameter, self.closure)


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
    max_interval : automatic interval: upper bound [steps]. rtol : linear-solver tolerance.
    predictor : between solves, "hold" the seepage force (plus the linearised self-drag)
    or follow its "trend", the per-grain rate of change over the last interval; with the
    trend the force-change bound measures the departure from the predicted force.
    """

    def __init__(self, dem: DEM, model: FluidModel, grid: PressureGrid, *,
                 interval: int | None = None, max_travel: float = _NUMERICS.coupling_max_travel,
                 max_force_change: float | None = None, max_interval: int = 200,
                 rtol: float = _NUMERICS.pressure_tolerance,
                 predictor: str = _NUMERICS.coupling_predictor):
        box = dem.box
        if not (math.isclose(grid.width, box.width, rel_tol=1e-12)
                and math.isclose(grid.height, box.height, rel_tol=1e-12)
                and grid.periodic_x == box.periodic_x):
            raise ValueError(f"pressure grid {grid.width} x {grid.height} m (periodic "
                             f"{grid.periodic_x}) does not cover the DEM box {box.width} x "
                             f"{box.height} m (periodic {box.periodic_x})")
        if predictor not in PREDICTORS:
            raise ValueError(f"coupling predictor {predictor!r}: must be one of "
                             f"{list(PREDICTORS)}")
        self.predictor = predictor
        if interval is not None and interval < 1:
            raise ValueError(f"coupling interval {interval}: must be >= 1 DEM step")
        self.dem = dem
        self.model = model
        self.grid = grid
        self.fixed_interval = interval
        self.max_travel = float(max_travel)
        if max_force_change is None:  # measured defaults (docs/fluid.md)
            fluid = "gas" if model.compressible else "liquid"
            max_force_change = DEFAULT_FORCE_CHANGE[predictor, fluid]
        self.max_force_change = float(max_force_change)
        volume = math.pi * dem.diameter**3 / 6.0
        # buoyant weight per grain volume [N/m3]: the scale of the seepage force per volume
        self._weight_density = (float(np.sum(dem.buoyant_mass)) / float(np.sum(volume))
                                * float(np.hypot(*dem.gravity))) if dem.n_grains else 1.0
        # the seepage force density g at the last solve and its rate over the last interval
        # (n_cells, 2) [N/m3], [N/m3/s]: the force-change bound and the trend predictor
        self._previous_force_density = None
        self._force_density_rate = None
        self.force_change = 0.0
        self.max_interval = int(max_interval)
        self.deposit = GrainDeposit(grid)
        self._update_deposit()
        self.porosity, self._conductivity_now = model.porosity_and_conductivity(
            self.deposit.area_fraction)
        self.velocity = self.deposit.velocity.copy()
        if model.compressible:
            self.solver = CompressibleSolver(grid, self.porosity, model.p_initial, rtol=rtol)
        else:
            self.solver = IncompressibleSolver(grid, rtol=rtol)
            self.solver.solve(self._conductivity_now, self.velocity)
        self._gradient = np.zeros((grid.n_cells, 2))
        self._force_per_volume = np.zeros((grid.n_cells, 2))
        self._drag_per_volume = np.zeros(grid.n_cells)
        self.n_solves = 0
        self._last_dt_fluid = 0.0  # time between the last two solves [s] (0: none yet)
        self.interval = interval if interval is not None else 1
        self._last_interval = 1
        self._steps_since_solve = 0
        self.interval_reason = "fixed" if interval is not None else "start"
        self.solver_time = 0.0
        self._apply_seepage_force()
        self._choose_interval()

    @classmethod
    def from_config(cls, cfg: Config, dem: DEM) -> FluidCoupling:
        """The coupling a config asks for, on the DEM's box."""
        n = cfg.numerics
        grid = PressureGrid.for_box(dem.box.width, dem.box.height,
                                    n.pressure_cell * cfg.grains.diameter, dem.box.periodic_x)
        return cls(dem, FluidModel.from_config(cfg), grid, interval=n.coupling_interval,
                   max_travel=n.coupling_max_travel,
                   max_force_change=n.coupling_max_force_change, rtol=n.pressure_tolerance,
                   predictor=n.coupling_predictor)

    # -- grid <-> grains ---------------------------------------------------------------
    def _update_deposit(self) -> None:
        d = self.dem
        self.deposit.update(d.pos, d.vel, d.diameter)

    def _conductivity(self, porosity):
        return self.model.permeability(porosity) / self.model.viscosity

    @property
    def pressure(self) -> np.ndarray:
        """Pressure per cell, shaped (ny, nx) [Pa] (absolute for a gas, minus hydrostatic
        for a liquid)."""
        return self.solver.pressure.reshape(self.grid.ny, self.grid.nx)

    def pressure_gradient(self) -> np.ndarray:
        """Cell-centred pressure gradient (n_cells, 2) [Pa/m]."""
        g = self.grid
        cell_gradient(self.solver.pressure, g.nx, g.ny, g.dx, g.dy, g.periodic_x,
                      self._gradient)
        return self._gradient

    def _apply_seepage_force(self, dt_fluid: float = 0.0) -> None:
        """Seepage force and self-drag per grain from the last solve; with the trend
        predictor also their rate of change since the solve before (dt_fluid [s] ago)."""
        g = self.grid
        d = self.dem
        new = self._force_per_volume
        previous = self._previous_force_density
        first = previous is None
        if first:
            previous = self._previous_force_density = np.zeros_like(new)
            self._force_density_rate = np.zeros_like(new)
        after_a_solve = not first and dt_fluid > 0.0
        trend = after_a_solve and self.predictor == "trend"
        measure = after_a_solve and self.fixed_interval is None
        # held between solves (the drag): the gas velocity (a gas's pressure answers a change
        # of the grains' motion by diffusion, slower than a step beyond the cell scale) or
        # the liquid's total volume flux (incompressible: the constraint answers at once).
        # The force-change bound measures the change since the last solve (with the trend
        # predictor: the departure from the trend it predicted); the trend is the pressure
        # part's, -V_i sum_c w_ic (g_c - g_c,before) / dt_fluid at each grain (not the
        # self-drag's: that follows the grain's own velocity already)
        change = _force_densities(self.solver.pressure, g.nx, g.ny, g.dx, g.dy, g.periodic_x,
                                  self.porosity, self._conductivity_now,
                                  self.model.compressible, new, self._drag_per_volume,
                                  previous, self._force_density_rate, float(dt_fluid),
                                  self.deposit.grain_volume, measure, trend)
        if measure:
            self.force_change = change / self._weight_density
        if trend:
            rate = self._force_density_rate
        else:
            rate = _NO_RATE
            d.external_force_rate[:] = 0.0
        relaxation_rate = seepage_force(  # [1/s]
            d.pos, d.vel, d.diameter, d.inv_mass, g.nx, g.ny, g.dx, g.dy, g.periodic_x, new,
            self._drag_per_volume, rate, d.external_force, d.external_drag,
            d.external_force_rate)
        d.external_time = d.time
        d.has_external_force = True
        if relaxation_rate * d.dt > 0.5:
            raise FluidError(f"fluid drag at DEM step {d.step_count} (t = {d.time:.6g} s): "
                             f"relaxation time {1 / relaxation_rate:.3g} s is shorter than 2 "
                             f"DEM steps (dt = {d.dt:.3g} s); lower numerics.dt")

    def fluid_velocity(self) -> np.ndarray:
        """Interstitial fluid velocity per cell from Darcy, v = u - kappa grad P / (mu Phi)
        (n_cells, 2) [m/s]."""
        k = self._conductivity_now
        return self.velocity - (k / self.porosity)[:, None] * self.pressure_gradient()

    def fluid_mass(self) -> float:
        """Gas mass per unit depth rho_0 sum(Phi P A) / P_0 [kg/m] (compressible only)."""
        if not self.model.compressible:
            return math.nan
        return self.model.density * self.solver.mass() / self.model.p_initial

    # -- time stepping ---------------------------------------------------------------------
    def _choose_interval(self) -> None:
        """The next interval: the largest that keeps (a) the fastest grain's travel below
        max_travel d and (b) the change of the seepage force density between solves below
        max_force_change of the grains' buoyant weight density, adapting the last interval
        by the last change (at most doubling it); bounded by max_interval."""
        if self.fixed_interval is not None:
            self.interval = self.fixed_interval
            return
        d = self.dem
        dt = d.dt
        speed = math.sqrt(float(_max_speed2(d.vel)))
        by_travel = (self.max_travel * d.d_ref / (speed * dt)) if speed > 0 else math.inf
        if self.n_solves == 0:  # no change measured yet
            by_force = math.inf
        else:  # self.force_change, measured by _apply_seepage_force
            ratio = self.max_force_change / self.force_change if self.force_change > 0 \
                else 2.0
            by_force = self._last_interval * min(2.0, ratio)
        n = min(by_travel, by_force, float(self.max_interval))
        self.interval = max(1, int(n))
        self.interval_reason = ("grain travel" if n == by_travel else
                                "force change" if n == by_force else "maximum")

    def solve(self, dt_fluid: float) -> None:
        """Deposit the grains and bring the pressure to the DEM's time (dt_fluid [s] since
        the last solve), then update the seepage forces."""
        t0 = time.perf_counter()
        self._update_deposit()
        phi_new, conductivity_new = self.model.porosity_and_conductivity(
            self.deposit.area_fraction)
        vel_new = self.deposit.velocity
        try:
            if self.model.compressible:
                phi_half = 0.5 * (self.porosity + phi_new)
                self.solver.step(dt_fluid, phi_new, self._conductivity(phi_half),
                                 0.5 * (self.velocity + vel_new))
            else:
                # warm start along the last two solutions' trend, scaled to this interval
                trend = (min(dt_fluid / self._last_dt_fluid, 2.0)
                         if self._last_dt_fluid > 0.0 else 0.0)
                self.solver.solve(conductivity_new, vel_new, extrapolate=trend)
        except (SolveFailed, FluidError) as exc:
            raise FluidError(f"fluid solve at DEM step {self.dem.step_count} (t = "
                             f"{self.dem.time:.6g} s): {exc}") from None
        self.porosity = phi_new
        self._conductivity_now = conductivity_new
        self.velocity[:] = vel_new
        self._last_dt_fluid = float(dt_fluid)
        self.n_solves += 1
        self._apply_seepage_force(float(dt_fluid))
        self._choose_interval()
        self.solver_time += time.perf_counter() - t0

    def advance(self, n_steps: int) -> None:
        """Advance the coupled system by n_steps DEM steps, solving the fluid every
        ``interval`` steps. The solve schedule does not depend on how the caller splits
        the steps (advance(a); advance(b) solves where advance(a + b) would), so that
        output and checkpoints do not change the run."""
        left = int(n_steps)
        while left > 0:
            n = min(self.interval - self._steps_since_solve, left)
            self.dem.step(n)
            self._steps_since_solve += n
            left -= n
            if self._steps_since_solve >= self.interval:
                self._last_interval = self._steps_since_solve
                self._steps_since_solve = 0
                self.solve(self._last_interval * self.dem.dt)

    def advance_to(self, t: float) -> None:
        """Advance until the DEM time reaches t [s] (to within one DEM step)."""
        n = int(round((t - self.dem.time) / self.dem.dt))
        if n > 0:
            self.advance(n)
