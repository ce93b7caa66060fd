"""Validation 5 and the initial pack (docs/design.md, section 4).

5. A settled pack at rest: the bottom wall carries the grains' buoyant weight. Side walls
   carry part of it by friction (Janssen), so the exact balance is tested with periodic x
   and with frictionless side walls. The 0.5 % tolerance leaves room for the residual
   motion allowed by the settling tolerance (kinetic energy <= 1e-6 m g d per grain).
"""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from granular_rt.config import load_config
from granular_rt.model import dem_from_config, derive
from granular_rt.packing import (
    deposit_pack,
    prepare_pack,
    settle,
    settle_drag_rate,
)

G = 9.81


def small_config(contact=None, **domain):
    dom = {"width_d": 40, "height_d": 60, "pack_height_d": 20, **domain}
    return load_config(
        {"domain": dom, "numerics": {"threads": 1}, "run": {"seed": 7}, "contact": contact or {}}
    )


def _gaps(pos, diam, width, periodic):
    box = [width, 1e9] if periodic else None
    p = np.c_[pos[:, 0] % width, pos[:, 1]] if periodic else pos
    pairs = cKDTree(p, boxsize=box).query_pairs(1.2 * diam.max(), output_type="ndarray")
    d = pos[pairs[:, 1]] - pos[pairs[:, 0]]
    if periodic:
        d[:, 0] -= width * np.rint(d[:, 0] / width)
    return np.hypot(d[:, 0], d[:, 1]) - 0.5 * (diam[pairs[:, 0]] + diam[pairs[:, 1]])


@pytest.mark.parametrize("periodic", [False, True])
def test_deposition_is_dense_random_and_overlap_free(periodic):
    cfg = small_config(periodic_x=periodic)
    d = cfg.grains.diameter
    width = cfg.domain.width_d * d
    pos, diam = deposit_pack(
        np.random.default_rng(1), width=width, d=d, p=0.1, height=20 * d, periodic=periodic
    )
    gaps = _gaps(pos, diam, width, periodic)
    assert gaps.min() > -1e-9 * d  # touching, never overlapping
    # each grain rests on two supports: ~4 contacts per grain on average (isostatic)
    contacts = 2 * np.count_nonzero(gaps < 1e-9 * d) / len(pos)
    assert 3.5 < contacts < 4.2
    solid = np.sum(np.pi * diam**2 / 4) / (width * 20 * d)
    assert 0.76 < solid < 0.84  # random 2D disk packs: 0.78-0.84 (hexagonal: 0.907)
    assert np.all(pos[:, 1] - 0.5 * diam > -1e-12 * d)
    assert np.all(pos[:, 1] + 0.5 * diam <= 20 * d)
    assert np.all((diam >= 0.9 * d) & (diam <= 1.1 * d))


@pytest.mark.parametrize("side", ["periodic", "frictionless walls"])
def test_settled_pack_bottom_wall_carries_buoyant_weight(side):
    if side == "periodic":
        cfg = small_config(periodic_x=True)
    else:
        cfg = load_config(
            {
                "domain": {"width_d": 40, "height_d": 60, "pack_height_d": 20},
                "contact": {"wall_friction": 0.0},
                "numerics": {"threads": 1},
                "run": {"seed": 7},
            }
        )
    d = cfg.grains.diameter
    pos, diam = deposit_pack(
        np.random.default_rng(2),
        width=cfg.domain.width_d * d,
        d=d,
        p=0.1,
        height=20 * d,
        periodic=cfg.domain.periodic_x,
    )
    law = derive(cfg).law
    dem = dem_from_config(cfg, pos, diam, gravity_sign=-1.0, drag_rate=settle_drag_rate(cfg, law))
    settle(dem, gravity=G, tolerance=1e-6, max_time=0.2)
    # the settling drag would carry part of the weight of a creeping pack: switch it off
    # and average the wall force over ~100 contact times, several periods of the pack's
    # slowest mode (momentum balance: the average equals the weight up to the change of
    # momentum over the window; measured 3e-4 and 6e-4 of the weight)
    dem.drag_rate = 0.0
    samples = []
    for _ in range(200):
        dem.step(10)
        samples.append(-dem.wall_forces()[0, 1])
    weight = np.sum(dem.buoyant_mass) * G
    assert weight < np.sum(dem.mass) * G  # buoyancy is on (air, 1.2 kg/m3)
    assert np.mean(samples) == pytest.approx(weight, rel=0.005)
    assert abs(dem.wall_forces()[1, 1]) == 0.0  # nothing touches the top wall


def test_prepare_pack_turns_the_cell_over():
    # slow impacts: k_n from the pack's weight (the impact criterion would be the stiffer)
    cfg = small_config(contact={"impact_speed": 0.01}, periodic_x=True)
    d = cfg.grains.diameter
    heard = []
    dem, info = prepare_pack(cfg, progress=heard.append)
    # the settling's progress: decades of kinetic energy come down, never back, ending at 1
    assert heard[-1] == 1.0 and np.all(np.diff(heard) >= 0.0)
    assert len(heard) == info.settle_steps // 200 and 0.0 < heard[len(heard) // 2] < 1.0
    h = cfg.domain.height_d * d
    assert dem.gravity[1] == pytest.approx(-G)  # released: gravity points down again
    assert dem.time == 0.0 and dem.kinetic_energy() == 0.0
    # the pack hangs from the top wall, clear fluid below
    assert np.min(dem.pos[:, 1]) > h - (cfg.domain.pack_height_d + 1) * d
    assert np.max(dem.pos[:, 1] + dem.radius) >= h - 1e-3 * d
    assert 0.76 < info.solid_fraction < 0.86
    # k_n from the overlap target: the settled maximum lands near it (docs/design.md: 0.5 % d)
    assert 0.3 * cfg.contact.overlap_target < info.max_overlap < 1.2 * cfg.contact.overlap_target


def test_pack_fixed_by_seed():
    a, _ = prepare_pack(small_config())
    b, _ = prepare_pack(small_config())
    c, _ = prepare_pack(
        load_config(
            {
                "domain": {"width_d": 40, "height_d": 60, "pack_height_d": 20},
                "numerics": {"threads": 1},
                "run": {"seed": 8},
            }
        )
    )
    assert np.array_equal(a.pos, b.pos) and np.array_equal(a.diameter, b.diameter)
    assert a.n_grains != c.n_grains or not np.array_equal(a.pos, c.pos)


@pytest.mark.parametrize("e", [0.5, 0.9])
def test_impact_stiffness_bounds_the_overlap_of_a_grain_hitting_the_floor(e):
    """k_n from contact.impact_overlap: the largest grain hitting the floor at impact_speed
    overlaps it by at most impact_overlap d (less with damping: 0.85 of it at e = 0.9)."""
    from granular_rt.dem import DEM, Box

    cfg = small_config(contact={"restitution": e})
    d = cfg.grains.diameter
    derived = derive(cfg)
    law, dt, v = derived.law, derived.time_step, derived.impact_speed
    assert v == pytest.approx(np.sqrt(2 * G * 40 * d))  # free fall across the 40 d gap
    big = d * (1 + cfg.grains.polydispersity)
    dem = DEM(
        np.array([[20 * d, 0.5 * big + 1e-3 * d]]),
        np.array([[0.0, -v]]),
        np.zeros(1),
        np.array([big]),
        grain_density=cfg.grains.density,
        fluid_density=0.0,
        box=Box(40 * d, 60 * d),
        law=law,
        dt=dt,
        gravity=(0.0, 0.0),
        skin=0.3 * d,
        max_overlap=0.05 * d,
        threads=1,
    )
    deepest = 0.0
    for _ in range(200):
        dem.step(1)
        deepest = max(deepest, 0.5 * big - dem.pos[0, 1])
    assert 0.5 * cfg.contact.impact_overlap < deepest / d <= cfg.contact.impact_overlap
