"""The model a config describes: the parameters it derives, computed once into a frozen
:class:`Derived` record (the contacts' stiffness and time step, the grids, the coupling's
bounds), the checks that need them (:func:`check`), and the DEM, fluid and coupling built
from both (docs/design.md, section 3; docs/dem.md has the stiffness's derivation).

The record is what every run file carries in its attributes (:meth:`Derived.attrs`) and
``grt config`` prints (:meth:`Derived.describe`). The config's own cross-field checks, those
that need nothing derived, run when it is loaded (:func:`granular_rt.config.load_config`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .config import Config
from .coupling import FluidCoupling
from .coupling_control import coupling_bounds
from .dem import (
    DEM,
    Box,
    ContactLaw,
    PlateFriction,
    contact_time,
    sphere_mass,
    stiffness_for_impact,
    stiffness_for_overlap,
)
from .errors import ConfigError
from .fluid import PressureGrid
from .fluid.closures import GAP_FLOW_PHI_MAX
from .fluid.model import FluidModel
from .preflight import available_memory

__all__ = [
    "Derived",
    "derive",
    "check",
    "dem_from_config",
    "plates_from_config",
    "fluid_from_config",
    "coupling_from_config",
    "BYTES_PER_GRAIN",
    "BYTES_PER_CELL",
]

#: a conservative peak memory per grain and per grid cell [bytes] (the DEM holds ~410 bytes a
#: grain and peaks at 0.58 GB for 10^6 grains; packing and fluid add less than as much again)
BYTES_PER_GRAIN = 2000
BYTES_PER_CELL = 400


@dataclass(frozen=True)
class Derived:
    """What a config derives [SI]. ``stiffness_weight``, ``stiffness_impact`` and
    ``impact_speed`` are the criteria k_n is the stiffer of (None where
    ``contact.normal_stiffness`` gives k_n)."""

    law: ContactLaw  # k_n [N/m] and the damping and friction of the contacts
    stiffness_weight: float | None  # [N/m] the pack's column weight at contact.overlap_target
    stiffness_impact: float | None  # [N/m] the largest grain at impact_speed, impact_overlap
    impact_speed: float | None  # [m/s]
    contact_time: float  # t_c [s] of the lightest pair (grain-grain or grain-wall)
    time_step_limit: float  # t_c / numerics.steps_per_contact [s]
    time_step: float  # dt [s]
    steps: int  # DEM steps to run.t_end
    pressure_grid: PressureGrid
    analysis_grid: PressureGrid
    force_change_bound: float  # the coupling's seepage-force change bound [buoyant weight]
    pressure_tolerance: float  # each pressure solve's relative residual [1]

    @property
    def normal_stiffness(self) -> float:
        """k_n [N/m]."""
        return self.law.k_n

    def attrs(self) -> dict:
        """The record as run-file attributes (numbers in SI; ``docs/runs.md``)."""
        out = {
            "normal_stiffness": self.law.k_n,
            "contact_time": self.contact_time,
            "dem_time_step_limit": self.time_step_limit,
            "dem_time_step": self.time_step,
            "grid_pressure": _grid_text(self.pressure_grid),
            "grid_analysis": _grid_text(self.analysis_grid),
            "coupling_force_change_bound": self.force_change_bound,
            "pressure_tolerance": self.pressure_tolerance,
        }
        if self.stiffness_weight is not None:
            out |= {
                "normal_stiffness_weight": self.stiffness_weight,
                "normal_stiffness_impact": self.stiffness_impact,
                "impact_speed": self.impact_speed,
            }
        return out

    def describe(self) -> str:
        """The record in words, one quantity a line (``grt config``)."""
        k = self.law.k_n
        lines = ["derived:"]
        if self.stiffness_weight is None:
            lines.append(f"  normal stiffness k_n: {k:.4g} N/m (contact.normal_stiffness)")
        else:
            which = "impact" if self.stiffness_impact >= self.stiffness_weight else "weight"
            lines += [
                f"  normal stiffness k_n: {k:.4g} N/m (the {which} criterion)",
                f"    weight criterion: {self.stiffness_weight:.4g} N/m",
                f"    impact criterion: {self.stiffness_impact:.4g} N/m at "
                f"{self.impact_speed:.3g} m/s",
            ]
        lines += [
            f"  contact time t_c: {self.contact_time:.4g} s (the lightest pair)",
            f"  DEM time step dt: {self.time_step:.4g} s (limit t_c / steps_per_contact "
            f"= {self.time_step_limit:.4g} s)",
            f"  DEM steps to run.t_end: {self.steps}",
            f"  pressure grid: {_grid_text(self.pressure_grid)}",
            f"  analysis grid: {_grid_text(self.analysis_grid)}",
            f"  seepage-force change bound: {self.force_change_bound:g} of the buoyant weight",
            f"  pressure tolerance: {self.pressure_tolerance:.3g} (relative residual)",
        ]
        return "\n".join(lines)


def _grid_text(g: PressureGrid) -> str:
    return f"{g.nx} x {g.ny} cells of {g.dx:.6g} x {g.dy:.6g} m"


def impact_speed(cfg: Config) -> float:
    """The impact speed the contacts are made stiff enough for [m/s]: ``contact.impact_speed``
    or free fall across the clear gap below the pack (an upper bound: the fluid slows the
    grains down)."""
    if cfg.contact.impact_speed is not None:
        return cfg.contact.impact_speed
    gap = (cfg.domain.height_d - cfg.domain.pack_height_d) * cfg.grains.diameter
    return float(np.sqrt(2.0 * cfg.run.gravity * gap))


def _stiffness_criteria(cfg: Config) -> tuple[float, float, float]:
    """(weight, impact) [N/m] and the impact speed [m/s] (``docs/dem.md``)."""
    g, c = cfg.grains, cfg.contact
    d = g.diameter
    m_b = float(sphere_mass(np.array(d), g.density - cfg.fluid.density))
    speed = impact_speed(cfg)
    weight = stiffness_for_overlap(
        buoyant_weight=m_b * cfg.run.gravity,
        n_layers=cfg.domain.pack_height_d,
        diameter=d,
        overlap_target=c.overlap_target,
    )
    impact = stiffness_for_impact(
        mass=float(sphere_mass(np.array(d * (1 + g.polydispersity)), g.density)),
        speed=speed,
        diameter=d,
        overlap_target=c.impact_overlap,
    )
    return weight, impact, speed


def derive(cfg: Config) -> Derived:
    """The parameters ``cfg`` derives, checked (:func:`check`: a ConfigError names the key
    that cannot be)."""
    g, c, n, dom = cfg.grains, cfg.contact, cfg.numerics, cfg.domain
    d = g.diameter
    if c.normal_stiffness:
        k_n, weight, impact, speed = c.normal_stiffness, None, None, None
    else:
        weight, impact, speed = _stiffness_criteria(cfg)
        k_n = max(weight, impact)
    e_w = c.wall_restitution if c.wall_restitution is not None else c.restitution
    law = ContactLaw.from_targets(
        k_n=k_n,
        restitution=c.restitution,
        friction=c.friction,
        wall_restitution=e_w,
        wall_friction=c.wall_friction if c.wall_friction is not None else c.friction,
        tangential_stiffness_ratio=c.tangential_stiffness_ratio,
    )
    m_min = float(sphere_mass(np.array(d * (1 - g.polydispersity)), g.density))
    t_c = min(contact_time(k_n, 0.5 * m_min, c.restitution), contact_time(k_n, m_min, e_w))
    limit = t_c / n.steps_per_contact
    dt = n.dt if n.dt is not None else limit
    width, height = dom.width_d * d, dom.height_d * d
    force_change, tolerance = coupling_bounds(
        n.coupling_predictor,
        cfg.fluid.compressible,
        n.coupling_max_force_change,
        n.pressure_tolerance,
    )
    derived = Derived(
        law=law,
        stiffness_weight=weight,
        stiffness_impact=impact,
        impact_speed=speed,
        contact_time=t_c,
        time_step_limit=limit,
        time_step=dt,
        steps=int(round(cfg.run.t_end / dt)),
        pressure_grid=PressureGrid.for_box(width, height, n.pressure_cell * d, dom.periodic_x),
        analysis_grid=PressureGrid.for_box(
            width, height, cfg.output.analysis_cell * d, dom.periodic_x
        ),
        force_change_bound=force_change,
        pressure_tolerance=tolerance,
    )
    check(cfg, derived)
    return derived


def check(cfg: Config, derived: Derived) -> None:
    """Refuse what the derived parameters rule out: a time step above t_c /
    steps_per_contact, a step count above ``numerics.max_steps``, or an estimated peak
    memory above what the machine has free."""
    dt, limit = derived.time_step, derived.time_step_limit
    if dt > limit * (1 + 1e-12):
        raise ConfigError(
            f"numerics.dt = {dt:g}: must be <= t_c / steps_per_contact = "
            f"{limit:.4g} s (contact time t_c = {derived.contact_time:.4g} s of the "
            "lightest pair, for accuracy and stability)"
        )
    steps = cfg.run.t_end / dt
    if steps > cfg.numerics.max_steps:
        raise ConfigError(
            f"run.t_end = {cfg.run.t_end:g} s at dt = {dt:.3g} s is {steps:.3g} "
            f"DEM steps, above numerics.max_steps = {cfg.numerics.max_steps:g} "
            "(raise it to run that long)"
        )
    dom = cfg.domain
    grains = dom.width_d * dom.pack_height_d * 1.05  # a 2D solid fraction of ~0.82
    cells = derived.analysis_grid.n_cells + 2 * derived.pressure_grid.n_cells
    need = grains * BYTES_PER_GRAIN + cells * BYTES_PER_CELL
    free = available_memory()
    if free is not None and need > 0.9 * free:
        raise ConfigError(
            f"domain {dom.width_d:g} d x {dom.height_d:g} d ({grains:.3g} grains): "
            f"the run needs ~{need / 2**30:.3g} GiB, {free / 2**30:.3g} GiB are "
            "free here"
        )


def plates_from_config(cfg: Config) -> PlateFriction | None:
    """The plates' friction of the config (None where ``plates.friction`` is 0)."""
    p = cfg.plates
    if p.friction <= 0.0:
        return None
    return PlateFriction(p.friction, p.redirection, p.gap_d * cfg.grains.diameter)


def dem_from_config(
    cfg: Config,
    pos,
    diameter,
    derived: Derived | None = None,
    *,
    gravity_sign: float = -1.0,
    drag_rate: float = 0.0,
    plates: bool = True,
) -> DEM:
    """A DEM of the config's cell, contact law, plates and numerics for the given grains
    (``plates=False``: without the plates' friction, as the pack is prepared);
    ``derived``: the config's record, derived here if None."""
    derived = derived or derive(cfg)
    d = cfg.grains.diameter
    box = Box(cfg.domain.width_d * d, cfg.domain.height_d * d, cfg.domain.periodic_x)
    n = len(pos)
    return DEM(
        pos,
        np.zeros((n, 2)),
        np.zeros(n),
        diameter,
        grain_density=cfg.grains.density,
        fluid_density=cfg.fluid.density,
        box=box,
        law=derived.law,
        dt=derived.time_step,
        gravity=(0.0, gravity_sign * cfg.run.gravity),
        skin=cfg.numerics.skin * d,
        max_overlap=cfg.numerics.max_overlap * d,
        threads=cfg.numerics.threads,
        drag_rate=drag_rate,
        plates=plates_from_config(cfg) if plates else None,
    )


def fluid_from_config(cfg: Config) -> FluidModel:
    """The config's fluid; with ``plates.gap_flow`` the plates' gap holds it back and the
    porosity cap is :data:`~granular_rt.fluid.closures.GAP_FLOW_PHI_MAX`."""
    f = cfg.fluid
    gap_flow = cfg.plates.gap_flow
    return FluidModel(
        viscosity=f.viscosity,
        compressible=f.compressible,
        grain_diameter=cfg.grains.diameter,
        mapping=f.porosity_mapping,
        closure=f.permeability_closure,
        phi_max=GAP_FLOW_PHI_MAX if gap_flow else f.porosity_max,
        p_initial=f.pressure_initial,
        density=f.density,
        gap=cfg.plates.gap_d * cfg.grains.diameter if gap_flow else math.inf,
    )


def coupling_from_config(cfg: Config, dem: DEM, derived: Derived | None = None) -> FluidCoupling:
    """The coupling a config asks for, on the DEM's grains (it sets their seepage force)."""
    derived = derived or derive(cfg)
    n = cfg.numerics
    return FluidCoupling(
        dem,
        fluid_from_config(cfg),
        derived.pressure_grid,
        interval=n.coupling_interval,
        max_travel=n.coupling_max_travel,
        max_force_change=derived.force_change_bound,
        rtol=derived.pressure_tolerance,
        predictor=n.coupling_predictor,
        force_measure=n.coupling_force_measure,
    )
