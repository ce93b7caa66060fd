"""The Verlet list's rebuild test about the grains' common drift (integrate.kick_drift): a
pack moving as a whole keeps its list until its grains spread, and no pair or wall contact
is ever missed, whichever way the pack moves, in boxes with walls and periodic ones."""

import numpy as np
import pytest

from granular_rt.dem import Box, contact_time

from ..conftest import D, grain_mass, make_dem, make_law

K_N = 1e3
LAW = make_law(e=0.5, mu=0.5, k_n=K_N)
DT = contact_time(K_N, 0.5 * grain_mass(0.9 * D), 0.5) / 20
#: a speed whose impact on a wall presses a grain 5 % d into it
SPEED = 0.05 * D * np.sqrt(K_N / grain_mass(D))


def _block(seed: int, heading: float, spread: float, periodic: bool):
    """A block of 12 x 12 grains 1.1 d apart in the middle of a 30 d box, moving as a whole at SPEED
    along ``heading`` [rad], each grain's velocity off by ``spread`` SPEED (Gaussian)."""
    rng = np.random.default_rng(seed)
    xs, ys = np.meshgrid(np.arange(12), np.arange(12))
    pos = (np.c_[xs.ravel(), ys.ravel()] * 1.1 + 9.5) * D  # no grain touches another
    common = np.array([np.cos(heading), np.sin(heading)])
    vel = SPEED * (common + spread * rng.normal(size=pos.shape))
    diam = D * (1 + 0.05 * (2 * rng.random(len(pos)) - 1))
    return pos, vel, diam, Box(30 * D, 30 * D, periodic_x=periodic)


def _cases(n=6, seed=11):
    """A family of moving blocks: random headings (towards every wall and corner; in the
    periodic boxes at least 30 degrees off the seam's axis, so that they meet a wall),
    spreads of 1-20 % of the common speed, walled and periodic boxes."""
    rng = np.random.default_rng(seed)
    cases = []
    for k in range(n):
        periodic = k % 2 == 1
        heading = rng.uniform(0, 2 * np.pi)
        while periodic and abs(np.sin(heading)) < 0.5:
            heading = rng.uniform(0, 2 * np.pi)
        cases.append((int(rng.integers(1 << 16)), heading, rng.uniform(0.01, 0.2), periodic))
    return cases


def _unlisted_gap_and_wall_gap(dem) -> tuple[float, float]:
    """The smallest gap [m] between grains the list does not pair, and the smallest gap to
    a wall of a grain not flagged near it."""
    n = dem.n_grains
    listed = np.zeros((n, n), dtype=bool)
    owner = np.repeat(np.arange(n), np.diff(dem.nbr_start))
    listed[owner, dem.nbr_j] = True
    listed |= listed.T | np.eye(n, dtype=bool)
    d = dem.pos[None, :, :] - dem.pos[:, None, :]
    if dem.box.periodic_x:
        d[..., 0] -= dem.box.width * np.rint(d[..., 0] / dem.box.width)
    gap = np.hypot(d[..., 0], d[..., 1]) - dem.radius[:, None] - dem.radius[None, :]
    x, y, r = dem.pos[:, 0], dem.pos[:, 1], dem.radius
    walls = np.c_[y - r, dem.box.height - y - r, x - r, dem.box.width - x - r]
    if dem.box.periodic_x:
        walls[:, 2:] = np.inf
    flags = dem.derive_list_arrays()[:, None] >> np.arange(4) & 1
    return gap[~listed].min(initial=np.inf), walls[flags == 0].min(initial=np.inf)


@pytest.mark.parametrize("seed, heading, spread, periodic", _cases())
def test_a_block_moving_as_a_whole_misses_no_contact(seed, heading, spread, periodic):
    """Stepped until it has hit the walls and bounced, the block's list holds at every
    step what a list must: the grains it does not pair are apart (a skin less their
    relative travel since the build), and those it does not flag near a wall are at least
    half a skin from it. In its free flight, the first 6 d, it rebuilds as its grains
    spread, not as they travel: the fastest of 144 grains is ~3.2 spreads off the common
    velocity (a Rayleigh maximum), so about 3.2 spread times as often as the travel over
    half a skin would rebuild it; asked: 4x."""
    pos, vel, diam, box = _block(seed, heading, spread, periodic)
    dem = make_dem(pos, vel, law=LAW, dt=DT, box=box, diameter=diam)
    flight = int(6 * D / (SPEED * DT))
    start = dem.n_rebuilds
    dem.step(flight)
    travel_rebuilds = SPEED * flight * DT / (0.5 * dem.skin)  # 40
    assert dem.n_rebuilds - start <= 4 * spread * travel_rebuilds + 1
    pair_gap, wall_gap = np.inf, np.inf
    for _ in range(int(18 * D / (SPEED * DT))):  # to a wall (9-18 d) and back
        dem.step(1)
        gaps = _unlisted_gap_and_wall_gap(dem)
        pair_gap, wall_gap = min(pair_gap, gaps[0]), min(wall_gap, gaps[1])
    assert dem.peaks[0] > 0.01 * D  # it hit a wall: overlaps of 1-5 % d
    assert dem.n_rebuilds - start > 5  # and the bounce spread it
    assert pair_gap > 0 and wall_gap > 0.5 * dem.skin * (1 - 1e-9)


def test_the_drift_bound_waits_for_the_walls():
    """A tight block (spread 0.1 %) heading straight down rebuilds only when its drift has
    brought grains not flagged near the floor to within half a skin of it: the first
    rebuild comes once the block has fallen its gap to the floor less a skin, not half a
    skin after the start, and the floor then carries the block."""
    pos, vel, diam, box = _block(3, -0.5 * np.pi, 0.001, False)
    dem = make_dem(pos, vel, law=LAW, dt=DT, box=box, diameter=diam)
    gap = (pos[:, 1] - 0.5 * diam).min()  # 9 d: no grain near the floor at the build
    room = dem._wall_room[0]
    assert room == pytest.approx(gap - dem.skin, rel=1e-12)
    start = dem.n_rebuilds
    fallen = 0.0
    while dem.n_rebuilds == start:
        dem.step(1)
        fallen = pos[:, 1].mean() - dem.pos[:, 1].mean()
    # the drift c went past the room in the step of the rebuild (a step moves 1e-4 d)
    assert room < fallen < room + 0.01 * D
    dem.step(int(2 * D / (SPEED * DT)))
    assert dem.wall_forces()[0, 1] < 0 and dem.contact_count() > 0


def test_the_common_drift_is_checkpointed_and_older_checkpoints_restore():
    """The drift and velocity the rebuild test is taken about are state: a moving block
    restored from its declared state continues bit for bit. A checkpoint written before
    they existed restores with them as built, and the list it continues with still misses
    no contact (any common drift gives valid bounds)."""
    from granular_rt.state import capture, restore

    pos, vel, diam, box = _block(5, 1.0, 0.05, True)
    dem = make_dem(pos, vel, law=LAW, dt=DT, box=box, diameter=diam)
    dem.step(700)
    assert np.abs(dem._drift_ref).max() > 0
    arrays, scalars = {}, {}
    capture(dem, "dem", arrays, scalars)
    copy = make_dem(pos, vel, law=LAW, dt=DT, box=box, diameter=diam)
    restore(copy, "dem", arrays, scalars)
    copy.restored()
    del arrays["dem/_drift_ref"]
    older = make_dem(pos, vel, law=LAW, dt=DT, box=box, diameter=diam)
    restore(older, "dem", arrays, scalars)
    older.restored()
    dem.step(300)
    copy.step(300)
    np.testing.assert_array_equal(copy.pos, dem.pos)
    np.testing.assert_array_equal(copy._drift_ref, dem._drift_ref)
    for _ in range(300):
        older.step(1)
        pair_gap, wall_gap = _unlisted_gap_and_wall_gap(older)
        assert pair_gap > 0 and wall_gap > 0.5 * older.skin * (1 - 1e-9)


def test_the_common_velocity_is_the_grains_mean_taken_every_few_steps():
    """u is the grains' mean velocity, taken again every COMMON_VELOCITY_STEPS steps: a
    block in free flight (no forces, so its velocities stay as set) holds its mean from
    the first take on, and a change of the velocities reaches u within that many steps."""
    from granular_rt.dem.stepping import COMMON_VELOCITY_STEPS

    pos, vel, diam, box = _block(9, 0.3, 0.002, True)
    dem = make_dem(pos, vel, law=LAW, dt=DT, box=box, diameter=diam)
    dem.step(3)
    np.testing.assert_allclose(dem._drift_ref[2:4], vel.mean(axis=0), rtol=1e-12)
    dem.vel[:] = -dem.vel
    dem.step(COMMON_VELOCITY_STEPS - 1)
    np.testing.assert_allclose(dem._drift_ref[2:4], -vel.mean(axis=0), rtol=1e-12)
