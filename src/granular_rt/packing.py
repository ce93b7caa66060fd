"""The initial pack (DESIGN section 4), as in the experiment.

1. Sedimentation: polydisperse disks are rained one by one onto a floor and roll down to a
   stable pocket (Visscher-Bolsterli deposition): a random, dense, force-free pack, like the
   experiment's grains accumulated at the bottom of the cell before it is turned over.
2. The cell is turned over: the pack is mirrored against the top wall and settled there
   under reversed gravity with the DEM (contact forces build up until its kinetic energy is
   negligible). The result, with gravity pointing down again, is the state at t = 0.

The seed fixes the pack: equal seeds give bit-identical packs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from .config import Config
from .dem import (
    DEM,
    Box,
    ContactLaw,
    DEMError,
    contact_time,
    sphere_mass,
    stiffness_for_impact,
    stiffness_for_overlap,
)

__all__ = [
    "draw_diameters",
    "deposit",
    "deposit_pack",
    "settle",
    "dem_from_config",
    "prepare_pack",
    "PackInfo",
]


def draw_diameters(rng: np.random.Generator, n: int, d: float, p: float) -> np.ndarray:
    """n diameters uniform in [d(1-p), d(1+p)] [m]."""
    return d * (1.0 + p * (2.0 * rng.random(n) - 1.0))


# --------------------------------------------------------------------------------------------
# 1. sequential deposition


@njit(cache=True)
def _dx(a, b, width, periodic):
    d = a - b
    if periodic:
        d -= width * np.rint(d / width)
    return d


@njit(cache=True)
def _drop(x, y_from, r, exclude, pos, rad, head, nxt, ncx, ncy, cs, width, periodic, colmax):
    """Highest resting height (<= y_from) of a disk of radius r falling at x, ignoring grain
    ``exclude``; returns it and the support index (-1 for the floor)."""
    best_y = r
    best_j = -1
    cx = min(max(int(x / cs), 0), ncx - 1)
    top = 0.0
    for o in range(-1, 2):
        kx = cx + o
        if periodic:
            kx %= ncx
        elif kx < 0 or kx >= ncx:
            continue
        top = max(top, colmax[kx])
    row = min(int(min(top, y_from) / cs) + 1, ncy - 1)
    while row >= 0:
        if (row + 1) * cs + 2.0 * cs <= best_y:
            break
        for o in range(-1, 2):
            kx = cx + o
            if periodic:
                kx %= ncx
            elif kx < 0 or kx >= ncx:
                continue
            j = head[row * ncx + kx]
            while j >= 0:
                dx = _dx(x, pos[j, 0], width, periodic)
                rr = r + rad[j]
                if abs(dx) < rr and j != exclude:
                    yc = pos[j, 1] + math.sqrt(rr * rr - dx * dx)
                    if yc <= y_from + 1e-12 * rr and yc > best_y:
                        best_y = yc
                        best_j = j
                j = nxt[j]
        row -= 1
    return best_y, best_j


@njit(cache=True)
def _roll(x, y, r, j, s, pos, rad, head, nxt, ncx, ncy, cs, width, periodic):
    """Roll a disk resting on grain j in direction s (+1: towards +x) until it meets an
    obstacle. Returns (x, y, kind, k): kind 0 = grain k, 1 = wall, 2 = floor, 3 = fell off j
    (at the height of j's centre)."""
    xj = pos[j, 0]
    yj = pos[j, 1]
    big_r = r + rad[j]
    theta = math.atan2(_dx(x, xj, width, periodic), y - yj)  # angle from the vertical
    end = s * 0.5 * math.pi
    best = s * (end - theta)  # remaining angle to roll
    kind = 3
    hit = -1
    # side walls: centre x = r or x = width - r
    if not periodic:
        wall_x = width - r if s > 0 else r
        c = (wall_x - xj) / big_r
        if abs(c) <= 1.0:
            phi = math.asin(c)
            adv = s * (phi - theta)
            if 1e-12 < adv < best:
                best = adv
                kind = 1
    # floor: centre y = r
    c = (r - yj) / big_r
    if abs(c) <= 1.0:
        phi = s * math.acos(c)
        adv = s * (phi - theta)
        if 1e-12 < adv < best:
            best = adv
            kind = 2
    cx = min(max(int(xj / cs), 0), ncx - 1)
    cy = min(max(int(yj / cs), 0), ncy - 1)
    for oy in range(-2, 3):
        ky = cy + oy
        if ky < 0 or ky >= ncy:
            continue
        for ox in range(-2, 3):
            kx = cx + ox
            if periodic:
                kx %= ncx
            elif kx < 0 or kx >= ncx:
                continue
            k = head[ky * ncx + kx]
            while k >= 0:
                if k != j:
                    ex = _dx(pos[k, 0], xj, width, periodic)
                    ey = pos[k, 1] - yj
                    dist = math.sqrt(ex * ex + ey * ey)
                    rk = r + rad[k]
                    if 0.0 < dist < big_r + rk:
                        a = (big_r * big_r - rk * rk + dist * dist) / (2.0 * dist)
                        h2 = big_r * big_r - a * a
                        if h2 >= 0.0:
                            h = math.sqrt(h2)
                            for sign in (-1.0, 1.0):
                                px = (a * ex - sign * h * ey) / dist
                                py = (a * ey + sign * h * ex) / dist
                                phi = math.atan2(px, py)
                                adv = s * (phi - theta)
                                if 1e-12 < adv < best:
                                    best = adv
                                    kind = 0
                                    hit = k
                k = nxt[k]
    phi = theta + s * best
    if kind == 3:
        phi = end
    nx_ = xj + big_r * math.sin(phi)
    if periodic:
        nx_ -= width * math.floor(nx_ / width)
    return nx_, yj + big_r * math.cos(phi), kind, hit


@njit(cache=True)
def deposit(radii, x_random, side_random, width, periodic, height_target, cs, ncy):
    """Rain disks of the given radii, one by one, onto a floor at y = 0.

    Each disk falls at x = x_random[i] * width, rolls over the disks it meets and stops in
    the first stable pocket (two supports on either side of its centre, or a support and a
    wall, or the floor). ``side_random`` breaks ties for a disk landing dead on top of
    another. Stops after all disks or once every column's surface reaches
    ``height_target`` [m] (<= 0: no target). Returns (positions, number placed).
    """
    n = radii.size
    ncx = max(1, int(width / cs))
    cs_x = width / ncx
    pos = np.zeros((n, 2))
    head = -np.ones(ncx * ncy, dtype=np.int64)
    nxt = -np.ones(n, dtype=np.int64)
    colmax = np.zeros(ncx)
    placed = 0
    for i in range(n):
        r = radii[i]
        x = r + x_random[i] * (width - 2.0 * r)
        if periodic:
            x = x_random[i] * width
        y, j = _drop(
            x, 1e300, r, -1, pos, radii, head, nxt, ncx, ncy, cs_x, width, periodic, colmax
        )
        for _ in range(10000):
            if j < 0:
                break
            dx = _dx(x, pos[j, 0], width, periodic)
            s = 1.0 if dx > 0.0 else -1.0
            if dx == 0.0:
                s = 1.0 if side_random[i] > 0.5 else -1.0
            x, y, kind, k = _roll(
                x, y, r, j, s, pos, radii, head, nxt, ncx, ncy, cs_x, width, periodic
            )
            if kind == 1 or kind == 2:
                break
            if kind == 3:
                y, j = _drop(
                    x, y, r, j, pos, radii, head, nxt, ncx, ncy, cs_x, width, periodic, colmax
                )
                continue
            # resting on j and k: stable if the centre lies between them
            dj = _dx(pos[j, 0], x, width, periodic)
            dk = _dx(pos[k, 0], x, width, periodic)
            if dj * dk <= 0.0:
                break
            j = k
        row = int(y / cs_x)
        if row >= ncy:
            raise ValueError("deposition grid too short: raise the height bound")
        cx = min(max(int(x / cs_x), 0), ncx - 1)
        pos[i, 0] = x
        pos[i, 1] = y
        c = row * ncx + cx
        nxt[i] = head[c]
        head[c] = i
        colmax[cx] = max(colmax[cx], y + r)
        placed = i + 1
        if height_target > 0.0 and colmax.min() >= height_target:
            break
    return pos[:placed], placed


def deposit_pack(
    rng: np.random.Generator,
    *,
    width: float,
    d: float,
    p: float,
    height: float | None = None,
    n_grains: int | None = None,
    periodic: bool = False,
) -> tuple[np.ndarray, np.ndarray]:
    """A sedimented pack on a floor at y = 0 [m]: either ``n_grains`` grains, or grains up to
    ``height`` (those reaching above it are removed, leaving a flat top).

    Returns (positions (N, 2), diameters (N,)).
    """
    if (height is None) == (n_grains is None):
        raise ValueError("give exactly one of height, n_grains")
    if n_grains is None:
        # generous upper bound: random packs of disks are denser than 0.75
        n_max = int(1.2 * width * height / (0.75 * math.pi * (d * (1 - p)) ** 2 / 4)) + 10
    else:
        n_max = int(n_grains)
    diam = draw_diameters(rng, n_max, d, p)
    x_random = rng.random(n_max)
    side_random = rng.random(n_max)
    cs = d * (1.0 + p)  # cell side: the largest diameter
    total_area = float(np.sum(np.pi * diam**2 / 4))
    h_bound = total_area / (0.5 * width) + (height or 0.0) + 10 * cs
    ncy = int(h_bound / cs) + 4
    pos, placed = deposit(
        0.5 * diam,
        x_random,
        side_random,
        width,
        periodic,
        float(height) if height is not None else -1.0,
        cs,
        ncy,
    )
    diam = diam[:placed]
    if height is not None:
        keep = pos[:, 1] + 0.5 * diam <= height
        pos, diam = pos[keep], diam[keep]
    # number grains row by row (rows one diameter high): neighbours are close in memory,
    # which keeps the force loop in cache and chunk-crossing pairs rare
    order = np.lexsort((pos[:, 0], np.floor(pos[:, 1] / d)))
    return np.ascontiguousarray(pos[order]), diam[order]


# --------------------------------------------------------------------------------------------
# 2. settling with the DEM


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


def contact_law_from_config(cfg: Config) -> tuple[ContactLaw, float, float]:
    """The contact law, time step [s] and lightest-pair contact time [s] of a config."""
    g, c = cfg.grains, cfg.contact
    d = g.diameter
    m_b = float(sphere_mass(np.array(d), g.density - cfg.fluid.density))
    k_n = c.normal_stiffness or max(
        stiffness_for_overlap(
            buoyant_weight=m_b * cfg.run.gravity,
            n_layers=cfg.domain.pack_height_d,
            diameter=d,
            overlap_target=c.overlap_target,
        ),
        stiffness_for_impact(
            mass=float(sphere_mass(np.array(d * (1 + g.polydispersity)), g.density)),
            speed=impact_speed(cfg),
            diameter=d,
            overlap_target=c.impact_overlap,
        ),
    )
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


def dem_from_config(
    cfg: Config, pos, diameter, *, gravity_sign: float = -1.0, drag_rate: float = 0.0
) -> DEM:
    """A DEM of the config's cell, contact law and numerics for the given grains."""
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
    dem = dem_from_config(cfg, pos, diam, gravity_sign=+1.0, drag_rate=settle_drag_rate(cfg, law))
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
