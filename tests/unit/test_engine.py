"""DEM engine mechanics: neighbour list, contact history, periodicity, determinism, guards."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from granular_rt.dem import Box, DEMError, contact_time

from ..conftest import D, grain_mass, make_dem, make_law


def _random_gas(n=400, seed=0, width=40 * D, speed=0.05):
    rng = np.random.default_rng(seed)
    side = int(np.ceil(np.sqrt(n)))
    xs, ys = np.meshgrid(np.arange(side), np.arange(side))
    pos = (np.c_[xs.ravel(), ys.ravel()][:n] + 0.5) * (width / side)
    vel = rng.normal(0, speed, (n, 2))
    diam = D * (1 + 0.1 * (2 * rng.random(n) - 1))
    return pos, vel, diam, Box(width, width)


def _dt():
    return contact_time(1e3, 0.5 * grain_mass(0.9 * D), 0.5) / 20


def test_verlet_list_matches_brute_force():
    pos, vel, diam, box = _random_gas(speed=0.5)
    dem = make_dem(pos, vel, law=make_law(k_n=1e3), dt=_dt(), box=box, diameter=diam)
    dem.step(600)
    i = np.repeat(np.arange(dem.n_grains), np.diff(dem.nbr_start))
    listed = set(zip(i.tolist(), dem.nbr_j.tolist(), strict=True))
    pairs = cKDTree(dem.pos_build).query_pairs(2.2 * D, output_type="ndarray")
    d = np.hypot(*(dem.pos_build[pairs[:, 1]] - dem.pos_build[pairs[:, 0]]).T)
    within = d < 0.5 * (diam[pairs[:, 0]] + diam[pairs[:, 1]]) + dem.skin
    expected = {(int(a), int(b)) for a, b in pairs[within]}
    assert listed == expected
    assert dem.n_rebuilds > 1


@pytest.mark.parametrize("cells", [3, 4, 9])
def test_periodic_verlet_list_matches_brute_force(cells):
    """Across the seam too, for periodic rows of 3 cells (each row's run wraps at both
    ends) and wider ones: the list holds exactly the pairs within r_i + r_j + skin under
    the minimum image, once each (j > i)."""
    cutoff = 1.1 * D + 0.3 * D  # 2 r_max + skin: the neighbour cell's side
    width = cells * cutoff * 1.05
    pos, vel, diam, box = _random_gas(n=cells * 40, seed=cells, width=width, speed=0.5)
    row, col = np.divmod(np.arange(len(pos)), cells)
    pos[:, 0] = (col + 0.5 * (row % 2) + 0.25) * (width / cells)
    pos[:, 1] = (row + 0.5) * 1.15 * D
    box = Box(width, pos[:, 1].max() + D, periodic_x=True)
    dem = make_dem(pos, vel, law=make_law(k_n=1e3), dt=_dt(), box=box, diameter=diam)
    assert dem.grid.ncx == cells
    dem.step(300)
    i = np.repeat(np.arange(dem.n_grains), np.diff(dem.nbr_start))
    assert np.all(dem.nbr_j > i)
    listed = list(zip(i.tolist(), dem.nbr_j.tolist(), strict=True))
    assert len(set(listed)) == len(listed)
    d = dem.pos_build[None, :, :] - dem.pos_build[:, None, :]
    d[..., 0] -= width * np.rint(d[..., 0] / width)
    dist = np.hypot(d[..., 0], d[..., 1])
    reach = 0.5 * (diam[:, None] + diam[None, :]) + dem.skin
    a, b = np.nonzero(np.triu(dist < reach, k=1))
    assert set(listed) == set(zip(a.tolist(), b.tolist(), strict=True))
    seam = np.abs(dem.pos_build[dem.nbr_j, 0] - dem.pos_build[i, 0]) > 0.5 * width
    assert seam.any()


def test_list_companions_match_their_definitions():
    """Owners, pair damping, wall flags and the room a common drift has towards each wall
    as their definitions give them, walled and periodic; the wall springs of grains that
    moved away from a wall are cleared."""
    from granular_rt.dem.neighbors import clear_far_wall_history

    for periodic in (False, True):
        pos, vel, diam, box = _random_gas(seed=7, speed=0.3)
        pos -= 0.45 * D  # the first row and column within a skin of the walls
        box = Box(box.width, box.height, periodic_x=periodic)
        law = make_law(e=0.5, mu=0.5, k_n=1e3)
        dem = make_dem(pos, vel, law=law, dt=_dt(), box=box, diameter=diam)
        dem.step(50)
        mask = dem.derive_list_arrays()
        owner = np.repeat(np.arange(dem.n_grains), np.diff(dem.nbr_start))
        np.testing.assert_array_equal(dem.nbr_owner, owner)
        inv_m_eff = dem.inv_mass[owner] + dem.inv_mass[dem.nbr_j]
        gamma = law.damp / np.sqrt(inv_m_eff)
        np.testing.assert_allclose(dem._pair_damp[:, 0], gamma, rtol=1e-14)
        np.testing.assert_allclose(
            dem._pair_damp[:, 1], 1 / (1 + 0.5 * dem.dt * gamma * inv_m_eff), rtol=1e-14
        )
        x, y, r, s = dem.pos_build[:, 0], dem.pos_build[:, 1], dem.radius, dem.skin
        near = np.c_[
            y - r < s,
            y + r > box.height - s,
            (x - r < s) & (not periodic),
            (x + r > box.width - s) & (not periodic),
        ]
        np.testing.assert_array_equal(mask, near @ (1 << np.arange(4)))
        gaps = np.c_[y - r, box.height - y - r, x - r, box.width - x - r]
        room = np.where(near, np.inf, gaps).min(axis=0) - s
        room[2:] = np.inf if periodic else room[2:]
        np.testing.assert_allclose(dem._wall_room, room, rtol=1e-12)
        assert near[:, 0].any() and near[:, 2].any() != periodic
        np.testing.assert_array_equal(dem.wall_grains, np.flatnonzero(near.any(axis=1)))
        hist = np.ones((dem.n_grains, 4, 2))
        clear_far_wall_history(mask, hist)
        np.testing.assert_array_equal(hist[..., 0], near)
        np.testing.assert_array_equal(hist[..., 1], near)


def test_compiled_step_loop_equals_the_kernels_step_by_step():
    """DEM.step runs its steps in compiled code: the same kernels, called one step at a
    time from Python with the rebuilds in between, give the same numbers bit for bit
    (two chunks, a periodic box, an external force with its trend and drag, damping)."""
    pos, vel, diam, box = _random_gas(seed=8, speed=0.5)
    box = Box(box.width, box.height, periodic_x=True)
    law = make_law(e=0.5, mu=0.5, k_n=1e3)
    rng = np.random.default_rng(8)
    dems = []
    for _ in range(2):
        dem = make_dem(
            pos, vel, law=law, dt=_dt(), box=box, diameter=diam, threads=2, gravity=(0.0, -9.81)
        )
        dem.drag_rate = 5.0
        dem.external_force[:] = rng.normal(0, 1e-7, (dem.n_grains, 2))
        dem.external_force_rate[:] = rng.normal(0, 1e-4, (dem.n_grains, 2))
        dem.external_drag[:] = 1e-6
        dem.external_time = 1e-5
        dem.has_external_force = True
        rng = np.random.default_rng(8)
        dems.append(dem)
    compiled, by_hand = dems
    n = 700
    compiled.step(n)
    for s in range(n):
        bad, rebuild, speed2 = by_hand._kick_drift(by_hand.dt, 0.5 if s == 0 else 1.0)
        by_hand.step_count += 1
        by_hand.time += by_hand.dt
        assert not bad
        if rebuild:
            by_hand.rebuild()
        by_hand._contact_forces(by_hand.dt, speed2)
    from granular_rt.dem.integrate import kick

    kick(
        by_hand.vel,
        by_hand.omega,
        by_hand.force,
        by_hand.torque,
        by_hand.inv_mass,
        by_hand.inv_inertia,
        0.5 * by_hand.dt,
        by_hand.chunk_lo,
    )
    assert compiled.n_rebuilds == by_hand.n_rebuilds > 3
    assert compiled.step_count == by_hand.step_count == n and compiled.time == by_hand.time
    for name in ("pos", "vel", "omega", "force", "torque", "hist", "wall_hist"):
        np.testing.assert_array_equal(getattr(compiled, name), getattr(by_hand, name), err_msg=name)


def test_contact_count_and_chunks_weight_the_contacts():
    """The load balance counts overlapping listed pairs exactly and splits the weighted
    work (4 per grain + 1 per listed pair + 7 per contact) within one grain's share."""
    from granular_rt.dem.neighbors import balanced_chunks, contacts_per_grain

    pos, vel, diam, box = _random_gas(n=900, speed=0.0)
    pos[:450] *= np.array([1.0, 0.5])  # the lower half squeezed: overlaps there only
    pos[:450, 1] += 0.02 * D  # keep the squeezed grains off the floor
    dem = make_dem(pos, vel, law=make_law(k_n=1e3), dt=_dt(), box=box, diameter=diam)
    count = contacts_per_grain(dem.pos, dem.radius, dem.nbr_start, dem.nbr_j, box.width, False)
    owner = np.repeat(np.arange(dem.n_grains), np.diff(dem.nbr_start))
    gap = np.hypot(*(dem.pos[dem.nbr_j] - dem.pos[owner]).T) - (
        dem.radius[owner] + dem.radius[dem.nbr_j]
    )
    expected = np.bincount(owner[gap < 0], minlength=dem.n_grains)
    np.testing.assert_array_equal(count, expected)
    assert count.sum() > 100
    work = 4 + np.diff(dem.nbr_start) + 7 * count
    for n_chunks in (2, 3):
        lo = balanced_chunks(dem.nbr_start, n_chunks, count)
        shares = [work[a:b].sum() for a, b in zip(lo[:-1], lo[1:], strict=True)]
        assert max(shares) - min(shares) <= 2 * work.max()
        plain = balanced_chunks(dem.nbr_start, n_chunks)
        assert not np.array_equal(plain, lo)  # the contacts move the split


def test_one_pass_list_and_its_overflow_fallback_agree(monkeypatch):
    """A partner table too narrow for some grain falls back to the two-scan build."""
    from granular_rt.dem import neighbors

    pos, vel, diam, box = _random_gas(width=22 * D)  # spacing 1.1 d: ~4 partners
    dem = make_dem(pos, vel, law=make_law(k_n=1e3), dt=_dt(), box=box, diameter=diam)
    args = (
        dem.pos,
        dem.radius,
        dem.skin,
        box.width,
        False,
        dem.grid,
        dem._cell_start,
        dem._cell_grains,
    )
    start, nbr_j, counts = neighbors.build_neighbour_list(*args)
    assert 1 < counts.max() <= neighbors._TABLE_CAPACITY
    monkeypatch.setattr(neighbors, "_TABLE_CAPACITY", 1)
    start1, nbr_j1, counts1 = neighbors.build_neighbour_list(*args)
    np.testing.assert_array_equal(start1, start)
    np.testing.assert_array_equal(nbr_j1, nbr_j)


def test_contact_history_survives_rebuild():
    """A sticking contact keeps its tangential spring when the list is rebuilt."""
    law = make_law(e=0.5, mu=1.0, k_n=1e3)
    pos = [[4e-3, 5e-3], [5e-3 - 1e-6, 5e-3]]
    dem = make_dem(pos, [[0.0, 0.01], [0.0, -0.01]], law=law, dt=_dt())
    dem.step(3)
    before = dem.hist.copy()
    dem.rebuild()
    assert np.array_equal(dem.hist, before) and before[0, 0] != 0.0


def test_periodic_x_wraps_and_interacts_across_the_seam():
    law = make_law(e=0.9, mu=0.0, k_n=1e3)
    box = Box(10 * D, 10 * D, periodic_x=True)
    gap = 0.05 * D
    pos = [[0.5 * D, 5 * D], [10 * D - 0.5 * D - gap, 5 * D]]
    dem = make_dem(pos, [[-0.05, 0.0], [0.05, 0.0]], law=law, dt=_dt(), box=box)
    dem.step(400)
    # they met across x = 0 and bounced back: grain 0 now moves towards +x
    assert dem.vel[0, 0] > 0.04 and dem.vel[1, 0] < -0.04
    assert np.all((dem.pos[:, 0] >= 0) & (dem.pos[:, 0] < box.width))


def test_same_chunk_count_is_bit_reproducible():
    pos, vel, diam, box = _random_gas(seed=4)
    law = make_law(e=0.5, mu=0.5, k_n=1e3)
    runs = []
    for _ in range(2):
        dem = make_dem(pos, vel, law=law, dt=_dt(), box=box, diameter=diam, threads=2)
        dem.step(500)
        runs.append(dem.pos.copy())
    assert np.array_equal(runs[0], runs[1])


def test_threads_agree_to_rounding():
    """Different chunk counts change only the order of a few force sums."""
    pos, vel, diam, box = _random_gas(seed=5)
    law = make_law(e=0.5, mu=0.5, k_n=1e3)
    out = []
    for threads in (1, 2):
        dem = make_dem(pos, vel, law=law, dt=_dt(), box=box, diameter=diam, threads=threads)
        dem.step(50)
        out.append(dem.pos.copy())
    assert np.allclose(out[0], out[1], rtol=0, atol=1e-12 * D)


def test_guard_non_finite():
    dem = make_dem([[5e-3, 5e-3]], law=make_law(), dt=1e-6)
    dem.vel[0, 0] = np.nan
    with pytest.raises(DEMError, match=r"step 1 \(t = 1e-06 s\): grain 0 has a non-finite"):
        dem.step(5)


def test_guard_grain_outside_box():
    dem = make_dem([[5e-3, 5e-3]], [[0.0, -2e3]], law=make_law(), dt=1e-6)
    with pytest.raises(DEMError, match=r"grain 0 left the box: position"):
        dem.step(10)


def test_guard_overlap_names_grain_and_value():
    law = make_law(e=0.5, mu=0.5, k_n=1e3)
    pos = [[4.5e-3, 5e-3], [5.5e-3 + 1e-6, 5e-3]]
    dem = make_dem(pos, [[5.0, 0.0], [-5.0, 0.0]], law=law, dt=_dt(), max_overlap=0.05 * D)
    with pytest.raises(
        DEMError,
        match=r"grain \d has an overlap of 0\.\d+ d, above the "
        r"allowed 0\.05 d \(numerics\.max_overlap\)",
    ) as err:
        dem.step(200)
    # it stopped at the first step above the guard, and says which
    assert f"step {dem.step_count} " in str(err.value) and dem.step_count < 200
    assert dem.max_overlap() > 0.05 * D
    gap = np.hypot(*(dem.pos[1] - dem.pos[0])) - D
    assert -gap == pytest.approx(dem.max_overlap(), rel=1e-9)


def test_wall_forces_balance_a_resting_grain():
    k_n = 1e3
    m = grain_mass()
    law = make_law(e=0.5, k_n=k_n)
    dem = make_dem([[5e-3, 0.5 * D - m * 9.81 / k_n]], law=law, dt=_dt(), gravity=(0, -9.81))
    dem.step(200)
    assert dem.wall_forces()[0, 1] == pytest.approx(-m * 9.81, rel=1e-4)
    assert dem.memory_bytes() > 0


def test_resorting_keeps_the_physics_and_the_history():
    """Grains renumbered for locality carry their state and contact history with them."""
    pos, vel, diam, box = _random_gas(seed=6, speed=0.3)
    law = make_law(e=0.5, mu=0.5, k_n=1e3)
    plain = make_dem(pos, vel, law=law, dt=_dt(), box=box, diameter=diam)
    mixed = make_dem(pos, vel, law=law, dt=_dt(), box=box, diameter=diam)
    plain.step(200)
    mixed.step(200)
    mixed._lag_sorted = -64  # force a re-sort at the next rebuild
    mixed.rebuild()
    assert mixed.n_sorts == 1 and not np.array_equal(mixed.grain_id, np.arange(400))
    # same pairs and the same springs, under the new numbering
    plain.rebuild()

    def pairs(dem):
        own = np.repeat(np.arange(dem.n_grains), np.diff(dem.nbr_start))
        a, b = dem.grain_id[own], dem.grain_id[dem.nbr_j]
        return {(min(p, q), max(p, q)): tuple(h) for p, q, h in zip(a, b, dem.hist, strict=True)}

    assert pairs(plain) == pairs(mixed)
    plain.step(100)
    mixed.step(100)
    back = np.empty_like(mixed.pos)
    back[mixed.grain_id] = mixed.pos
    assert np.allclose(back, plain.pos, rtol=0, atol=1e-9 * D)


def test_a_restored_state_steps_bit_for_bit():
    """A DEM restored from its declared state continues exactly as the original: the
    list-derived arrays (owners, pair damping, wall flags) are not saved but derived again
    from the restored list."""
    from granular_rt.state import capture, restore

    pos, vel, diam, box = _random_gas(seed=3, speed=0.5)
    pos[:, 1] = np.clip(pos[:, 1], 0.6 * D, None)  # some grains on the floor
    law = make_law(e=0.5, mu=0.5, k_n=1e3)
    original = make_dem(pos, vel, law=law, dt=_dt(), box=box, diameter=diam)
    original.step(600)
    assert original.n_rebuilds > 1  # the list differs from the one built at t = 0
    arrays, scalars = {}, {}
    capture(original, "dem", arrays, scalars)
    derived = ("nbr_owner", "_active", "_pair_damp", "wall_grains", "_wall_mask", "_wall_lo")
    assert not any(f"dem/{name}" in arrays for name in derived)
    copy = make_dem(pos, vel, law=law, dt=_dt(), box=box, diameter=diam)  # list of t = 0
    restore(copy, "dem", arrays, scalars)
    assert copy.restored() == copy.n_chunks  # same chunks: nothing split again
    assert original.wall_grains.size > 0
    original.step(100)
    copy.step(100)
    np.testing.assert_array_equal(copy.pos, original.pos)
    np.testing.assert_array_equal(copy.hist, original.hist)


@pytest.mark.parametrize("saved, resumed", [(1, 2), (2, 1), (2, 3)])
def test_a_state_restored_with_another_thread_count_continues_the_same_motion(saved, resumed):
    """A checkpoint written with one thread count and resumed with another (another
    numerics.threads, or null threads on another machine) has its list split again into the
    new engine's chunks: the per-chunk arrays match the chunks (a mismatch wrote past them),
    the last evaluation's largest overlap and wall force are kept, and the motion is the
    same to rounding (the chunk-crossing reactions are summed in another order)."""
    from granular_rt.state import capture, restore

    pos, vel, diam, box = _random_gas(seed=5, speed=0.5)
    pos[:, 1] = np.clip(pos[:, 1], 0.6 * D, None)
    law = make_law(e=0.5, mu=0.5, k_n=1e3)
    original = make_dem(pos, vel, law=law, dt=_dt(), box=box, diameter=diam, threads=saved)
    original.step(600)
    arrays, scalars = {}, {}
    capture(original, "dem", arrays, scalars)
    copy = make_dem(pos, vel, law=law, dt=_dt(), box=box, diameter=diam, threads=resumed)
    restore(copy, "dem", arrays, scalars)
    assert copy.restored() == saved
    assert copy.chunk_lo.size == resumed + 1 and copy.chunk_lo[-1] == copy.n_grains
    for name in ("_chunk_overlap", "_chunk_overlap_grain", "_chunk_wall_force"):
        assert getattr(copy, name).shape[0] == resumed, name
    assert copy.max_overlap() == original.max_overlap()
    np.testing.assert_allclose(copy.wall_forces(), original.wall_forces(), rtol=1e-12, atol=0)
    original.step(1)
    copy.step(1)
    scale = np.abs(original.force).max()
    np.testing.assert_allclose(copy.force, original.force, rtol=0, atol=1e-12 * scale)
    original.step(200)
    copy.step(200)
    # 200 steps amplify rounding (1e-16 relative) by far less than 1e7
    np.testing.assert_allclose(copy.pos, original.pos, rtol=0, atol=1e-9 * D)


@pytest.mark.parametrize("threads", [1, 2])
def test_the_kept_pairs_refresh_changes_no_bit(threads):
    """The pairs within reach are swept only when the grains' travel has used up the
    margin they were kept with (stepping.sweep_due): a colliding, falling gas stepped with
    no margin (a sweep nearly every step), the default one and a whole skin ends bit for
    bit in the same state, with far fewer sweeps at the larger margins."""
    pos, vel, diam, box = _random_gas(n=600, seed=4, speed=0.3)
    law = make_law(e=0.5, mu=0.5, k_n=1e3)
    states, sweeps = [], []
    for margin in (0.0, None, 1.0):
        dem = make_dem(
            pos, vel, law=law, dt=_dt(), box=box, diameter=diam, threads=threads,
            gravity=(0.0, -9.81),
        )  # fmt: skip
        if margin is not None:
            dem.sweep_margin = margin * dem.skin
        start = dem.n_sweeps
        for _ in range(60):  # in calls of 10 steps, as a coupled run makes them
            dem.step(10)
        states.append({k: getattr(dem, k).copy() for k in ("pos", "vel", "omega", "hist")})
        sweeps.append(dem.n_sweeps - start)
        assert dem.contact_count() > 0 and dem.n_rebuilds > 2
    for other in states[1:]:
        for name, value in states[0].items():
            np.testing.assert_array_equal(other[name], value, err_msg=name)
    # measured 595, 94 and 12 sweeps in 600 steps (one thread)
    assert sweeps[0] > 550 and sweeps[1] < 200 and sweeps[2] < 0.5 * sweeps[1]


def test_each_chunk_reports_its_own_overlaps_and_wall_forces():
    """The parallel kernels write every chunk's outputs (numba drops writes made through a
    named tuple's field inside a parallel loop: the kernels must not): two chunks of two
    pressed pairs each, the second pressed harder, and a grain on the floor in each."""
    law = make_law(k_n=1e3)
    r = 0.5 * D
    pos = [
        [2 * D, r - 0.01 * D],  # chunk 0: on the floor, 1 % d into it
        [2 * D, 3 * D],
        [2 * D + 0.98 * D, 3 * D],  # a pair 2 % d apart
        [7 * D, r - 0.03 * D],  # chunk 1: 3 % d into the floor
        [7 * D, 3 * D],
        [7 * D + 0.96 * D, 3 * D],  # a pair 4 % d apart
    ]
    dem = make_dem(pos, law=law, dt=1e-7, threads=2)
    assert dem.n_chunks == 2 and list(dem.chunk_lo) == [0, 3, 6]
    np.testing.assert_allclose(dem._chunk_overlap, [0.02 * D, 0.04 * D], rtol=1e-9)
    assert list(dem._chunk_overlap_grain) in ([1, 4], [2, 5], [1, 5], [2, 4])
    # the floor carries each chunk's grain: k_n times its overlap, to the 0.1 % by which the
    # step in which a contact closes weights its spring (the grains start at rest in it)
    floor = dem._chunk_wall_force[:, 0, 1]
    np.testing.assert_allclose(floor, [-1e3 * 0.01 * D, -1e3 * 0.03 * D], rtol=2e-3)
    dem.step(1)
    assert np.all(dem._chunk_speed2 > 0)  # (the kick-drift's outputs, per chunk)
