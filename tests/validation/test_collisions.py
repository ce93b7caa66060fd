"""Validation 1-2: binary collisions against the analytic linear spring-dashpot solution.

For m_eff, k_n and e the analytic contact lasts t_c = pi / (omega_0 sqrt(1 - zeta^2)) and
the normal relative speed comes out reduced by e. The contact is resolved by the default
16 steps of the lightest pair; the scheme's impulse-weighted, pair-implicit dashpot is
second order, 0.67 % worst case over e = 0.3-0.9 and seven impact phases at 16 steps
(0.43 % at 20), so 1 % is a tolerance with margin that a first-order dashpot (11 % at
e = 0.3 and 20 steps) fails.
"""

import numpy as np
import pytest

from granular_rt.config.sections import Numerics
from granular_rt.dem import Box, contact_time, damping_ratio

from ..conftest import D, contact_interval, grain_mass, make_dem, make_law

STEPS_PER_CONTACT = Numerics().steps_per_contact  # the default resolution (16)
PHASES = (0.0, 0.37, 0.71)  # where in a step the surfaces meet (fraction of dt)
V0 = 0.05  # [m/s] approach speed of each grain (the grain for the wall)
K_N = 1e3  # [N/m]


def _collide(e, phase, wall: bool, peaks: list | None = None):
    """(restitution, contact time / t_c, spin) of a head-on collision; ``peaks`` gets the
    engine's peaks (largest overlap [m], closing speeds [m/s]) when given."""
    m = grain_mass()
    m_eff = m if wall else 0.5 * m
    k_n = K_N
    t_c = contact_time(k_n, m_eff, e)
    dt = t_c / STEPS_PER_CONTACT
    v0 = V0
    law = make_law(e=e, mu=0.5, k_n=k_n)
    if wall:
        gap0 = v0 * dt * (3 + phase)
        pos, vel = [[5e-3, 0.5 * D + gap0]], [[0.0, -v0]]
    else:
        gap0 = 2 * v0 * dt * (3 + phase)
        pos = [[5e-3 - 0.5 * D - gap0 / 2, 5e-3], [5e-3 + 0.5 * D + gap0 / 2, 5e-3]]
        vel = [[v0, 0.0], [-v0, 0.0]]
    dem = make_dem(pos, vel, law=law, dt=dt, box=Box(1e-2, 1e-2))
    dem.take_peaks()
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
    if peaks is not None:
        peaks.extend(dem.take_peaks())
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


def _peak_overlap(speed, m_eff, k_n, e):
    """The largest overlap [m] of a linear spring-dashpot contact closing at ``speed``:
    delta(t) = speed / w_d exp(-zeta w_0 t) sin(w_d t), largest at tan(w_d t) = w_d / (zeta w_0)."""
    zeta = damping_ratio(e)
    w0 = np.sqrt(k_n / m_eff)
    wd = w0 * np.sqrt(1 - zeta**2)
    t = np.arctan2(wd, zeta * w0) / wd
    return speed / wd * np.exp(-zeta * w0 * t) * np.sin(wd * t)


@pytest.mark.parametrize("wall", [False, True], ids=["grain-grain", "grain-wall"])
@pytest.mark.parametrize("e", [0.3, 0.9])
@pytest.mark.parametrize("phase", PHASES)
def test_the_peaks_are_the_closing_speed_and_the_analytic_largest_overlap(e, wall, phase):
    """What a run records of its contacts: the approach speed where a contact closes (the
    predicted end-of-step speed of the step the surfaces meet in: exact without other
    forces, to rounding) and the largest overlap over every step, against the analytic
    peak of the damped oscillator within 1 % (sampled at 16 steps per contact the sampled
    peak lies within 1 - cos(pi / 32) = 0.5 % of the true one; the scheme's own error is
    below that, as restitution and contact time show)."""
    peaks = []
    _collide(e, phase, wall, peaks)
    overlap, pair, at_wall = peaks
    m = grain_mass()
    speed = V0 if wall else 2 * V0
    assert (at_wall if wall else pair) == pytest.approx(speed, rel=1e-9)
    assert (pair if wall else at_wall) == 0.0
    assert overlap == pytest.approx(_peak_overlap(speed, m if wall else m / 2, K_N, e), rel=0.01)
