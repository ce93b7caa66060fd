"""Validation 1-2: binary collisions against the analytic linear spring-dashpot solution.

For m_eff, k_n and e the analytic contact lasts t_c = pi / (omega_0 sqrt(1 - zeta^2)) and
the normal relative speed comes out reduced by e. The contact is resolved by the default
20 steps of the lightest pair; the scheme's impulse-weighted, pair-implicit dashpot is
second order, 0.4 % worst case over impact phases at e = 0.3 in a 1D model, so 1 % is a
tolerance with margin that a first-order dashpot (11 % at e = 0.3) fails.
"""

import numpy as np
import pytest

from granular_rt.dem import Box, contact_time

from ..conftest import D, contact_interval, grain_mass, make_dem, make_law

STEPS_PER_CONTACT = 20
PHASES = (0.0, 0.37, 0.71)  # where in a step the surfaces meet (fraction of dt)


def _collide(e, phase, wall: bool):
    m = grain_mass()
    m_eff = m if wall else 0.5 * m
    k_n = 1e3
    t_c = contact_time(k_n, m_eff, e)
    dt = t_c / STEPS_PER_CONTACT
    v0 = 0.05  # [m/s] approach speed of each grain (the grain for the wall)
    law = make_law(e=e, mu=0.5, k_n=k_n)
    if wall:
        gap0 = v0 * dt * (3 + phase)
        pos, vel = [[5e-3, 0.5 * D + gap0]], [[0.0, -v0]]
    else:
        gap0 = 2 * v0 * dt * (3 + phase)
        pos = [[5e-3 - 0.5 * D - gap0 / 2, 5e-3], [5e-3 + 0.5 * D + gap0 / 2, 5e-3]]
        vel = [[v0, 0.0], [-v0, 0.0]]
    dem = make_dem(pos, vel, law=law, dt=dt, box=Box(1e-2, 1e-2))
    t, gap = [0.0], [gap0]
    for _ in range(6 * STEPS_PER_CONTACT):
        dem.step(1)
        t.append(dem.time)
        gap.append(dem.pos[0, 1] - 0.5 * D if wall else dem.pos[1, 0] - dem.pos[0, 0] - D)
    t, gap = np.array(t), np.array(gap)
    t_in, t_out = contact_interval(t, gap)
    duration = t_out - t_in
    if wall:
        e_measured = dem.vel[0, 1] / v0
        spin = dem.omega[0]
    else:
        e_measured = (dem.vel[1, 0] - dem.vel[0, 0]) / (2 * v0)
        spin = dem.omega[0]
    return e_measured, duration / t_c, spin


@pytest.mark.parametrize("wall", [False, True], ids=["grain-grain", "grain-wall"])
@pytest.mark.parametrize("e", [0.3, 0.6, 0.9])
@pytest.mark.parametrize("phase", PHASES)
def test_restitution_and_contact_time(e, wall, phase):
    e_measured, duration_ratio, spin = _collide(e, phase, wall)
    assert e_measured == pytest.approx(e, rel=0.01)
    assert duration_ratio == pytest.approx(1.0, rel=0.02)
    assert spin == 0.0  # a head-on collision exerts no torque


def test_restitution_converges_at_second_order():
    """Halving dt cuts the restitution error about fourfold (second-order scheme)."""
    global STEPS_PER_CONTACT
    errors = []
    saved = STEPS_PER_CONTACT
    try:
        for n in (20, 40):
            STEPS_PER_CONTACT = n
            errors.append(abs(_collide(0.3, 0.37, False)[0] / 0.3 - 1))
    finally:
        STEPS_PER_CONTACT = saved
    assert errors[1] < errors[0] / 2.5  # ~4 for a clean second-order scheme
