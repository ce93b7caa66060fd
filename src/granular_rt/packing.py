"""The initial pack (docs/design.md, section 4), as in the experiment.

1. Sedimentation (:mod:`.sedimentation`): polydisperse disks are rained one by one onto a
   floor and roll down to a stable pocket (Visscher-Bolsterli deposition): a random, dense,
   force-free pack, like the experiment's grains accumulated at the bottom of the cell
   before it is turned over.
2. The cell is turned over: the pack is mirrored against the top wall and settled there
   under reversed gravity with the DEM (contact forces build up until its kinetic energy is
   negligible). The result, with gravity pointing down again, is the state at t = 0.

The seed fixes the pack: equal seeds give bit-identical packs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .config import Config
from .dem import (
    DEM,
    Box,
    ContactLaw,
    DEMError,
    PlateFriction,
    contact_time,
    sphere_mass,
    stiffness_for_impact,
    stiffness_for_overlap,
)
from .sedimentation import deposit, deposit_pack, draw_diameters

__all__ = [
    "draw_diameters",
    "deposit",
    "deposit_pack",
    "settle",
    "dem_from_config",
    "plates_from_config",
    "prepare_pack",
    "PackInfo",
]


def settle(
    dem: DEM,
    *,
    gravity: float,
    tolerance: float,
    max_time: float,
    check_every: int = 200,
    progress=None,
) -> int:
    """Step ``dem`` until its kinetic energy per grain falls below tolerance * m g d.

    Returns the number of steps taken; raises DEMError after ``max_time`` [s] of
    simulated time. ``progress(fraction)``, if given, hears after every check how far the
    kinetic energy has come down from its largest value to the threshold, in decades
    (0 to 1, never decreasing).
    """
    m_ref = float(np.mean(dem.mass))
    threshold = tolerance * m_ref * gravity * dem.d_ref * dem.n_grains
    steps = 0
    peak, done = threshold, 0.0
    while True:
        dem.step(check_every)
        steps += check_every
        energy = dem.kinetic_energy()
        if energy < threshold:
            if progress is not None:
                progress(1.0)
            return steps
        if progress is not None:
            peak = max(peak, energy)
            if peak > threshold:
                done = max(done, math.log(peak / energy) / math.log(peak / threshold))
            progress(done)
        if steps * dem.dt > max_time:
            ke = dem.kinetic_energy() / (dem.n_grains * m_ref * gravity * dem.d_ref)
            raise DEMError(
                f"settling did not converge: after {steps * dem.dt:.3g} s "
                f"(packing.settle_max_time) the kinetic energy per grain is "
                f"{ke:.3g} m g d, above packing.settle_tolerance = {tolerance:g}"
            )


@dataclass(frozen=True)
class PackInfo:
    """What the preparation did and derived."""

    n_grains: int
    k_n: float  # [N/m]
    dt: float  # [s]
    contact_time: float  # [s] of the lightest pair
    settle_steps: int
    solid_fraction: float  # 2D area fraction of the pack [1]
    max_overlap: float  # [d] after settling


def impact_speed(cfg: Config) -> float:
    """The impact speed the contacts are made stiff enough for [m/s]: ``contact.impact_speed``
    or free fall across the clear gap below the pack (an upper bound: the fluid slows the
    grains down)."""
    if cfg.contact.impact_speed is not None:
        return cfg.contact.impact_speed
    gap = (cfg.domain.height_d - cfg.domain.pack_height_d) * cfg.grains.diameter
    return float(np.sqrt(2.0 * cfg.run.gravity * gap))


def stiffness_criteria(cfg: Config) -> dict[str, float]:
    """The two stiffnesses k_n is the stiffer of [N/m] (``docs/dem.md``): ``weight`` (the
    pack's column weight on its deepest contact at ``contact.overlap_target``) and ``impact``
    (the largest grain closing at ``impact_speed`` [m/s] at ``contact.impact_overlap``)."""
    g, c = cfg.grains, cfg.contact
    d = g.diameter
    m_b = float(sphere_mass(np.array(d), g.density - cfg.fluid.density))
    speed = impact_speed(cfg)
    return {
        "weight": stiffness_for_overlap(
            buoyant_weight=m_b * cfg.run.gravity,
            n_layers=cfg.domain.pack_height_d,
            diameter=d,
            overlap_target=c.overlap_target,
        ),
        "impact": stiffness_for_impact(
            mass=float(sphere_mass(np.array(d * (1 + g.polydispersity)), g.density)),
            speed=speed,
            diameter=d,
            overlap_target=c.impact_overlap,
        ),
        "impact_speed": speed,
    }


def contact_law_from_config(cfg: Config) -> tuple[ContactLaw, float, float]:
    """The contact law, time step [s] and lightest-pair contact time [s] of a config."""
    g, c = cfg.grains, cfg.contact
    d = g.diameter
    if c.normal_stiffness:
        k_n = c.normal_stiffness
    else:
        k = stiffness_criteria(cfg)
        k_n = max(k["weight"], k["impact"])
    e_w = c.wall_restitution if c.wall_restitution is not None else c.restitution
    mu_w = c.wall_friction if c.wall_friction is not None else c.friction
    law = ContactLaw.from_targets(
        k_n=k_n,
        restitution=c.restitution,
        friction=c.friction,
        wall_restitution=e_w,
        wall_friction=mu_w,
        tangential_stiffness_ratio=c.tangential_stiffness_ratio,
    )
    m_min = float(sphere_mass(np.array(d * (1 - g.polydispersity)), g.density))
    t_c = min(contact_time(k_n, 0.5 * m_min, c.restitution), contact_time(k_n, m_min, e_w))
    limit = t_c / cfg.numerics.steps_per_contact
    dt = cfg.numerics.dt if cfg.numerics.dt is not None else limit
    if dt > limit * (1 + 1e-12):
        from .config import ConfigError

        raise ConfigError(
            f"numerics.dt = {dt:g}: must be <= t_c / steps_per_contact = "
            f"{limit:.4g} s (contact time t_c = {t_c:.4g} s of the lightest "
            "pair, for accuracy and stability)"
        )
    return law, dt, t_c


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
    *,
    gravity_sign: float = -1.0,
    drag_rate: float = 0.0,
    plates: bool = True,
) -> DEM:
    """A DEM of the config's cell, contact law, plates and numerics for the given grains
    (``plates=False``: without the plates' friction, as the pack is prepared)."""
    d = cfg.grains.diameter
    law, dt, _ = contact_law_from_config(cfg)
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
        law=law,
        dt=dt,
        gravity=(0.0, gravity_sign * cfg.run.gravity),
        skin=cfg.numerics.skin * d,
        max_overlap=cfg.numerics.max_overlap * d,
        threads=cfg.numerics.threads,
        drag_rate=drag_rate,
        plates=plates_from_config(cfg) if plates else None,
    )


def settle_drag_rate(cfg: Config, law: ContactLaw) -> float:
    """Background damping rate [1/s] for settling: ``packing.settle_damping`` times the
    critical damping 2 omega_1 of the pack's slowest compression mode, a chain of
    n = h_p / d contacts: omega_1 = (pi / 2n) sqrt(k_n / m)."""
    m = float(sphere_mass(np.array(cfg.grains.diameter), cfg.grains.density))
    omega_1 = 0.5 * math.pi / max(cfg.domain.pack_height_d, 1.0) * math.sqrt(law.k_n / m)
    return cfg.packing.settle_damping * 2.0 * omega_1


def prepare_pack(
    cfg: Config, *, n_grains: int | None = None, progress=None
) -> tuple[DEM, PackInfo]:
    """The state at t = 0: a sedimented pack turned over and settled against the top wall.

    The pack fills ``domain.pack_height_d``, or holds exactly ``n_grains`` grains if given.
    Returns the DEM (gravity pointing down, background damping off) and a summary;
    ``progress`` follows the settling (:func:`settle`).
    """
    d = cfg.grains.diameter
    dom = cfg.domain
    rng = np.random.default_rng(cfg.run.seed)
    if n_grains is None:
        pos, diam = deposit_pack(
            rng,
            width=dom.width_d * d,
            d=d,
            p=cfg.grains.polydispersity,
            height=dom.pack_height_d * d,
            periodic=dom.periodic_x,
        )
    else:
        pos, diam = deposit_pack(
            rng,
            width=dom.width_d * d,
            d=d,
            p=cfg.grains.polydispersity,
            n_grains=n_grains,
            periodic=dom.periodic_x,
        )
    top = float(np.max(pos[:, 1] + 0.5 * diam)) if len(pos) else 0.0
    if top >= dom.height_d * d:
        from .config import ConfigError

        raise ConfigError(
            f"domain.height_d = {dom.height_d:g}: the pack of {len(pos)} grains "
            f"is {top / d:.1f} d tall and does not fit"
        )
    solid = float(np.sum(np.pi * diam**2 / 4) / (dom.width_d * d * top))
    pos[:, 1] = dom.height_d * d - pos[:, 1]  # turn the cell over
    law, dt, t_c = contact_law_from_config(cfg)
    dem = dem_from_config(
        cfg, pos, diam, gravity_sign=+1.0, drag_rate=settle_drag_rate(cfg, law), plates=False
    )
    steps = settle(
        dem,
        gravity=cfg.run.gravity,
        tolerance=cfg.packing.settle_tolerance,
        max_time=cfg.packing.settle_max_time,
        progress=progress,
    )
    max_ov = dem.max_overlap() / d
    dem.drag_rate = 0.0
    dem.vel[:] = 0.0
    dem.omega[:] = 0.0
    dem.set_gravity((0.0, -cfg.run.gravity))
    dem.set_plates(plates_from_config(cfg))  # from t = 0: the pack settled without them
    dem.time = 0.0
    dem.step_count = 0
    info = PackInfo(
        n_grains=dem.n_grains,
        k_n=law.k_n,
        dt=dt,
        contact_time=t_c,
        settle_steps=steps,
        solid_fraction=solid,
        max_overlap=max_ov,
    )
    return dem, info
