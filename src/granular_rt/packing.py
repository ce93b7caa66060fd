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
from .dem import DEM, ContactLaw, DEMError, sphere_mass
from .errors import ConfigError
from .model import Derived, dem_from_config, derive, plates_from_config
from .sedimentation import deposit, deposit_pack, draw_diameters

__all__ = [
    "draw_diameters",
    "deposit",
    "deposit_pack",
    "settle",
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
    """What the preparation did, and the parameters it ran with."""

    n_grains: int
    derived: Derived  # k_n, dt, t_c, ... (granular_rt.model)
    settle_steps: int
    solid_fraction: float  # 2D area fraction of the pack [1]
    max_overlap: float  # [d] after settling


def settle_drag_rate(cfg: Config, law: ContactLaw) -> float:
    """Background damping rate [1/s] for settling: ``packing.settle_damping`` times the
    critical damping 2 omega_1 of the pack's slowest compression mode, a chain of
    n = h_p / d contacts: omega_1 = (pi / 2n) sqrt(k_n / m)."""
    m = float(sphere_mass(np.array(cfg.grains.diameter), cfg.grains.density))
    omega_1 = 0.5 * math.pi / max(cfg.domain.pack_height_d, 1.0) * math.sqrt(law.k_n / m)
    return cfg.packing.settle_damping * 2.0 * omega_1


def prepare_pack(
    cfg: Config, derived: Derived | None = None, *, n_grains: int | None = None, progress=None
) -> tuple[DEM, PackInfo]:
    """The state at t = 0: a sedimented pack turned over and settled against the top wall.

    The pack fills ``domain.pack_height_d``, or holds exactly ``n_grains`` grains if given.
    Returns the DEM (gravity pointing down, background damping off) and a summary;
    ``derived``: the config's record (:func:`granular_rt.model.derive`, made here if None);
    ``progress`` follows the settling (:func:`settle`).
    """
    derived = derived or derive(cfg)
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
        raise ConfigError(
            f"domain.height_d = {dom.height_d:g}: the pack of {len(pos)} grains "
            f"is {top / d:.1f} d tall and does not fit"
        )
    solid = float(np.sum(np.pi * diam**2 / 4) / (dom.width_d * d * top))
    pos[:, 1] = dom.height_d * d - pos[:, 1]  # turn the cell over
    dem = dem_from_config(
        cfg,
        pos,
        diam,
        derived,
        gravity_sign=+1.0,
        drag_rate=settle_drag_rate(cfg, derived.law),
        plates=False,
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
        derived=derived,
        settle_steps=steps,
        solid_fraction=solid,
        max_overlap=max_ov,
    )
    return dem, info
