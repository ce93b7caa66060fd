"""Validation 3-4: the velocity-Verlet integrator.

3. Elastic (e = 1), frictionless grains in a closed box without gravity conserve
   KE + spring energy; the energy error of a second-order symplectic scheme is O(dt^2).
4. Verlet is exact for a constant force: free fall matches x0 + v0 t + g t^2 / 2 to
   rounding.
"""

import numpy as np
import pytest

from granular_rt.dem import Box, contact_time

from ..conftest import D, grain_mass, make_dem, make_law


def _gas(n_side=25, n_rows=20, spacing=1.6 * D, speed=0.05, seed=3):
    rng = np.random.default_rng(seed)
    xs, ys = np.meshgrid(np.arange(n_side), np.arange(n_rows))
    pos = np.c_[xs.ravel(), ys.ravel()] * spacing + spacing
    vel = rng.normal(0.0, speed, size=pos.shape)
    diam = D * (1 + 0.1 * (2 * rng.random(len(pos)) - 1))
    box = Box((n_side + 1) * spacing, (n_rows + 1) * spacing)
    return pos, vel, diam, box


def _energy_error(steps_per_contact, sim_time):
    pos, vel, diam, box = _gas()
    law = make_law(e=1.0, mu=0.0, k_n=1e3)
    t_c = contact_time(1e3, 0.5 * grain_mass(0.9 * D), 1.0)
    dt = t_c / steps_per_contact
    dem = make_dem(pos, vel, law=law, dt=dt, box=box, diameter=diam, max_overlap=0.5 * D)
    e0 = dem.kinetic_energy() + dem.elastic_energy()
    worst = 0.0
    n_steps = int(round(sim_time / dt))
    for _ in range(n_steps // 100):
        dem.step(100)
        worst = max(worst, abs(dem.kinetic_energy() + dem.elastic_energy() - e0) / e0)
    return worst, n_steps, dem


def test_energy_conserved_over_10000_steps():
    t_c = contact_time(1e3, 0.5 * grain_mass(0.9 * D), 1.0)
    worst, n_steps, dem = _energy_error(20, 10_000 * t_c / 20)
    assert n_steps == 10_000
    assert dem.n_grains == 500
    assert dem.n_rebuilds > 10  # the grains really moved and collided
    assert worst < 1e-4


def test_energy_error_second_order_in_dt():
    t_c = contact_time(1e3, 0.5 * grain_mass(0.9 * D), 1.0)
    sim_time = 2_000 * t_c / 20
    coarse, _, _ = _energy_error(20, sim_time)
    fine, _, _ = _energy_error(40, sim_time)
    # O(dt^2): halving dt divides the error by 4; allow 2.5-6.5 for the collision-to-
    # collision scatter of the error's amplitude
    assert 2.5 < coarse / fine < 6.5


def test_free_fall_is_exact():
    g = -9.81
    law = make_law()
    x0, y0, vx0, vy0 = 4e-3, 8e-3, 0.01, 0.2
    dt = 1e-5
    dem = make_dem([[x0, y0]], [[vx0, vy0]], law=law, dt=dt, gravity=(0.0, g), box=Box(1e-2, 1e-2))
    errors = []
    for _ in range(20):
        dem.step(10)
        t = dem.time
        y = y0 + vy0 * t + 0.5 * g * t * t
        errors.append(abs(dem.pos[0, 1] - y) / y)
        errors.append(abs(dem.pos[0, 0] - (x0 + vx0 * t)) / x0)
        errors.append(abs(dem.vel[0, 1] - (vy0 + g * t)) / abs(vy0))
    assert max(errors) < 1e-12


def test_free_fall_with_buoyancy():
    """The body force is the buoyant weight (rho_g - rho_f) V g on the grain mass."""
    g = -9.81
    law = make_law()
    dem = make_dem([[5e-3, 8e-3]], law=law, dt=1e-5, gravity=(0.0, g), fluid_density=250.0)
    dem.step(100)
    t = dem.time
    assert dem.pos[0, 1] == pytest.approx(8e-3 + 0.5 * g * 0.75 * t * t, rel=1e-12)
