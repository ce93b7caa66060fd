"""The plates of a Hele-Shaw cell: their friction on the grains against analytic answers."""

import numpy as np
import pytest

from granular_rt.dem import Box, PlateFriction, contact_time

from ..conftest import D, grain_mass, make_dem, make_law

N_ROW = 8
SQUEEZE = 0.02 * D  # the row is this much longer than the box is wide
K_N = 1e3


def _row(mu_plate, redirection=0.5, gap=2 * D, n=N_ROW):
    """A row of n grains squeezed between frictionless side walls, off the floor, between
    plates: every contact carries f = k_n SQUEEZE / (n + 1). The squeeze relaxes without
    gravity or plates first (with them the plates would hold part of it)."""
    width = n * D - SQUEEZE
    box = Box(width, 20 * D)
    x = (np.arange(n) + 0.5) * (width / n)
    pos = np.c_[x, np.full(n, 10 * D)]
    law = make_law(e=0.5, mu=0.5, k_n=K_N, mu_wall=0.0)
    dt = contact_time(K_N, 0.5 * grain_mass(), 0.5) / 40
    plates = PlateFriction(mu_plate, redirection, gap)
    dem = make_dem(pos, law=law, dt=dt, box=box)
    dem.step(4000)
    dem.vel[:] = 0.0
    dem.set_gravity((0.0, -9.81))
    dem.set_plates(plates)
    return dem, plates


def _bound_over_weight(dem, plates):
    """F_max / W per grain, from the analytic contact force (two contacts per grain)."""
    f = K_N * SQUEEZE / (dem.n_grains + 1)
    fmax = plates.friction * plates.load_per_radius * (0.5 * D) * 2 * f
    return fmax / (grain_mass() * 9.81)


def test_the_plates_load_is_the_redirected_contact_force():
    dem, _ = _row(0.3)
    dem.step(2000)
    f = K_N * SQUEEZE / (N_ROW + 1)
    np.testing.assert_allclose(dem._plate_load, 2 * f, rtol=1e-3)


@pytest.mark.parametrize("ratio", [1.5, 3.0])
def test_a_row_is_held_below_the_coulomb_limit(ratio):
    """Weight below mu_p K (r / b) sum f_n: the row stops, the plates' springs carry its
    weight. Released from rest, the first swing reaches twice the weight, past a bound of
    1.5 W (the row slips a little before it sticks) but not past 3 W (the sag is then the
    weight over the spring's stiffness exactly)."""
    dem, plates = _row(1.0)
    dem, plates = _row(ratio / _bound_over_weight(dem, plates))
    assert _bound_over_weight(dem, plates) == pytest.approx(ratio)
    y0 = dem.pos[:, 1].copy()
    dem.step(20000)
    weight = grain_mass() * 9.81
    k_t = dem.law.wall_k_t
    assert np.abs(dem.vel[:, 1]).max() < 1e-6 * np.sqrt(9.81 * D)
    np.testing.assert_allclose(-k_t * dem.plate_hist[:, 1], weight, rtol=1e-4)
    sag = y0 - dem.pos[:, 1]
    if ratio > 2:
        np.testing.assert_allclose(sag, weight / k_t, rtol=1e-4)
    else:
        assert np.all(sag > 1.05 * weight / k_t)


@pytest.mark.parametrize("ratio", [0.25, 0.75])
def test_a_grain_slides_past_the_coulomb_limit_at_the_analytic_acceleration(ratio):
    """Weight above the bound: a grain squeezed between the side walls slides with
    a = g (1 - F_max / W), the friction at the bound against the motion. (One grain: a
    squeezed row sliding past the bound buckles, as a compressed chain does once nothing
    holds it, at the rate sqrt(2 f_n / (d m)).)"""
    dem, plates = _row(1.0, n=1)
    dem, plates = _row(ratio / _bound_over_weight(dem, plates), n=1)
    dem.step(3000)  # the spring stretches to the bound: sliding from here
    v0, t0 = dem.vel[0, 1], dem.time
    dem.step(20000)
    a = (dem.vel[0, 1] - v0) / (dem.time - t0)
    assert a == pytest.approx(-9.81 * (1 - ratio), rel=1e-6)
    assert dem.force[0, 1] == pytest.approx(-(1 - ratio) * grain_mass() * 9.81, rel=1e-6)


def test_no_plates_means_no_plate_force():
    """Without PlateFriction the same row falls freely (the side walls are frictionless)."""
    dem, _ = _row(1.0)
    dem.set_plates(None)
    t0 = dem.time
    dem.step(5000)
    np.testing.assert_allclose(dem.vel[:, 1], -9.81 * (dem.time - t0), rtol=1e-6)
    assert not dem.plate_hist.any()


def test_the_plates_springs_are_checkpointed_and_older_checkpoints_restore():
    """A held row restored from its declared state continues bit for bit (the springs to
    the plates are state); a checkpoint written before the plates existed holds no
    springs, and restores with them at zero."""
    from granular_rt.state import capture, restore

    dem, plates = _row(1.0)
    dem, plates = _row(2.0 / _bound_over_weight(dem, plates))
    dem.step(3000)
    assert np.abs(dem.plate_hist).max() > 0
    arrays, scalars = {}, {}
    capture(dem, "dem", arrays, scalars)
    copy, _ = _row(plates.friction)
    restore(copy, "dem", arrays, scalars)
    copy.restored()
    dem.step(500)
    copy.step(500)
    np.testing.assert_array_equal(copy.pos, dem.pos)
    np.testing.assert_array_equal(copy.plate_hist, dem.plate_hist)
    del arrays["dem/plate_hist"]
    older, _ = _row(plates.friction)
    restore(older, "dem", arrays, scalars)
    assert not older.plate_hist.any()


@pytest.mark.parametrize("n", [3, 10, 40])
def test_a_column_between_plates_saturates_as_janssen_says(n):
    """A single file of n grains on the floor between frictionless side walls, the plates
    pulled up slowly so that their friction is mobilised everywhere (as Janssen experiments
    pull theirs). Grain k from the top carries f_k (1 + a) = f_(k-1) (1 - a) + W with
    a = mu_p K r / b, so the floor load saturates at W / (2 a) (5 W here, reached within
    ~20 grains). Tolerance: the column's residual oscillation after the settling time."""
    mu, redirection, gap = 0.4, 0.5, D
    box = Box(D, (n + 4) * D)
    law = make_law(e=0.5, mu=0.5, k_n=K_N, mu_wall=0.0)
    dt = contact_time(K_N, 0.5 * grain_mass(), 0.5) / 40
    pos = np.c_[np.full(n, 0.5 * D), (np.arange(n) + 0.5) * 1.02 * D + 0.005 * D]
    pulled = PlateFriction(mu, redirection, gap, velocity=(0.0, 1e-3 * np.sqrt(9.81 * D)))
    dem = make_dem(pos, law=law, dt=dt, box=box, gravity=(0.0, -9.81), plates=pulled)
    dem.step(60000)
    weight = grain_mass() * 9.81
    a = mu * redirection * (0.5 * D) / gap
    expected = 0.0
    for _ in range(n):
        expected = (expected * (1 - a) + weight) / (1 + a)
    floor = -dem.wall_forces()[0, 1]
    assert floor == pytest.approx(expected, rel=2e-3)
    if n >= 40:  # saturated: the floor holds W / (2 a), the plates the rest
        assert floor == pytest.approx(weight / (2 * a), rel=1e-3)
