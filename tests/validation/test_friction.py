"""Validation 6-7: Coulomb friction and the tangential spring.

6. A sphere launched without spin along the floor slides, decelerating at mu_c g, while
   friction spins it up; it rolls without slipping once v = omega r, at v = 5/7 v0
   (I = 2/5 m r^2: from m dv = -F dt and I dw = F r dt).
7. The tangential force never exceeds mu_c times the normal force (property test).
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from granular_rt.dem import Box, contact_time
from granular_rt.dem.contact import contact_law

from ..conftest import D, grain_mass, make_dem, make_law

G = 9.81


@pytest.mark.parametrize("mu", [0.2, 0.5])
def test_sliding_sphere_decelerates_then_rolls_at_five_sevenths(mu):
    k_n = 1e3
    m = grain_mass()
    law = make_law(e=0.5, mu=mu, k_n=k_n)
    dt = contact_time(k_n, m, 0.5) / 20
    v0 = 0.1
    y_eq = 0.5 * D - m * G / k_n  # resting overlap under its weight
    dem = make_dem(
        [[2e-3, y_eq]], [[v0, 0.0]], law=law, dt=dt, gravity=(0.0, -G), box=Box(5e-2, 1e-2)
    )
    t_slide = 2.0 / 7.0 * v0 / (mu * G)  # analytic end of sliding
    times, speeds = [], []
    while dem.time < 2.5 * t_slide:
        dem.step(5)
        times.append(dem.time)
        speeds.append(dem.vel[0, 0])
    times, speeds = np.array(times), np.array(speeds)
    sliding = (times > 0.1 * t_slide) & (times < 0.8 * t_slide)
    decel = -np.polyfit(times[sliding], speeds[sliding], 1)[0]
    # the issue asks for 1 %; the model is exact here (the Coulomb force is constant while
    # sliding, torque and slip share the lever arm r), measured to 1e-9, so 1e-6 also
    # catches an inconsistent lever arm or a spring that leaks into the sliding phase
    assert decel == pytest.approx(mu * G, rel=1e-6)
    assert dem.vel[0, 0] == pytest.approx(5.0 / 7.0 * v0, rel=1e-6)
    # rolling without slipping: contact point at rest
    assert dem.vel[0, 0] + dem.omega[0] * 0.5 * D == pytest.approx(0.0, abs=1e-3 * v0)


@settings(max_examples=300, deadline=None)
@given(
    delta=st.floats(-1e-6, 1e-4),
    p_n=st.floats(-1.0, 1.0),
    p_t=st.floats(-1.0, 1.0),
    v_t=st.floats(-1.0, 1.0),
    xi=st.floats(-1e-3, 1e-3),
    f_old=st.floats(-1.0, 1.0),
    mu=st.floats(0.0, 2.0),
    e=st.floats(0.05, 1.0),
    k_n=st.floats(1e-1, 1e5),
)
def test_tangential_force_within_coulomb_limit(delta, p_n, p_t, v_t, xi, f_old, mu, e, k_n):
    law = make_law(e=e, mu=mu, k_n=k_n)
    m_eff = 0.5 * grain_mass()
    gamma_n = law.damp * math.sqrt(m_eff)
    dt = contact_time(k_n, m_eff, e) / 20
    inv_den = 1.0 / (1.0 + 0.5 * dt * gamma_n / m_eff)
    f_n, f_t, xi_new = contact_law(
        delta,
        p_n,
        p_t,
        v_t,
        xi,
        f_old,
        1.0 / m_eff,
        gamma_n,
        inv_den,
        law.k_n,
        law.k_t,
        1.0 / law.k_t,
        law.tangential_damping_ratio,
        mu,
        dt,
        dt,
    )
    assert abs(f_t) <= mu * max(f_n, 0.0) * (1 + 1e-12) + 1e-300
    if delta <= 0.0:
        assert f_t == 0.0 and xi_new == 0.0
    elif abs(f_t) < mu * max(f_n, 0.0) * (1 - 1e-9):  # sticking: the spring advanced
        assert xi_new == pytest.approx(xi + v_t * dt, rel=1e-12, abs=1e-300)
