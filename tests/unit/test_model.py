"""The model a config derives (granular_rt.model): the record against the formulas of
docs/dem.md by hand, and the checks that need it."""

import math

import numpy as np
import pytest

from granular_rt.config import ConfigError, load_config
from granular_rt.model import Derived, check, coupling_from_config, dem_from_config, derive

G = 9.81


def _config(**sections):
    base = {
        "domain": {"width_d": 40, "height_d": 60, "pack_height_d": 20},
        "numerics": {"threads": 1},
    }
    for name, values in sections.items():
        base[name] = {**base.get(name, {}), **values}
    return load_config(base)


def test_the_record_is_the_formulas_by_hand():
    """k_n the stiffer of the column-weight criterion (2.5 n m_b g / (overlap_target d),
    n = h_p / d layers) and the impact criterion (m_max v^2 / (impact_overlap d)^2 at free
    fall across the gap, v = sqrt(2 g (H - h_p) d)); t_c of the lightest pair, dt =
    t_c / steps_per_contact; the grids; the coupling's bounds of a gas with the trend."""
    cfg = _config()
    c, g = cfg.contact, cfg.grains
    d = g.diameter
    volume = math.pi / 6 * d**3
    weight = 2.5 * 20 * volume * (g.density - cfg.fluid.density) * G / (c.overlap_target * d)
    speed = math.sqrt(2 * G * 40 * d)
    m_max = math.pi / 6 * (1.1 * d) ** 3 * g.density
    impact = m_max * speed**2 / (c.impact_overlap * d) ** 2
    r = derive(cfg)
    assert r.stiffness_weight == pytest.approx(weight, rel=1e-12)
    assert r.stiffness_impact == pytest.approx(impact, rel=1e-12)
    assert r.impact_speed == pytest.approx(speed, rel=1e-12)
    assert r.normal_stiffness == max(r.stiffness_weight, r.stiffness_impact) == r.law.k_n
    m_half = 0.5 * math.pi / 6 * (0.9 * d) ** 3 * g.density  # the lightest pair's m_eff
    ln_e = math.log(c.restitution)
    t_c = math.sqrt(m_half / r.law.k_n * (math.pi**2 + ln_e**2))
    assert r.contact_time == pytest.approx(t_c, rel=1e-12)
    assert (
        r.time_step
        == r.time_step_limit
        == pytest.approx(t_c / cfg.numerics.steps_per_contact, rel=1e-12)
    )
    assert r.steps == round(cfg.run.t_end / r.time_step)
    p, a = r.pressure_grid, r.analysis_grid
    assert (p.nx, p.ny, a.nx, a.ny) == (20, 30, 40, 60)  # cells of 2 d and 1 d
    assert (r.force_change_bound, r.pressure_tolerance) == (0.03, pytest.approx(1e-4))
    liquid = _config(
        fluid={"compressible": False, "density": 1000, "viscosity_mPa_s": 0.9},
        grains={"density": 2500},
    )
    assert derive(liquid).force_change_bound == 0.003  # (docs/fluid.md)
    # a given stiffness and step are taken as they are
    given = derive(_config(contact={"normal_stiffness": 50.0}, numerics={"dt": 1e-7}))
    assert given.law.k_n == 50.0 and given.stiffness_weight is None
    assert given.time_step == 1e-7 and "normal_stiffness_weight" not in given.attrs()


def test_what_is_built_from_the_record_is_the_record_s():
    cfg = _config()
    r = derive(cfg)
    d = cfg.grains.diameter
    pos = np.array([[10 * d, 50 * d], [20 * d, 50 * d]])
    dem = dem_from_config(cfg, pos, np.full(2, d), r)
    assert dem.law == r.law and dem.dt == r.time_step
    coupling = coupling_from_config(cfg, dem, r)
    assert coupling.grid == r.pressure_grid and coupling.rtol == r.pressure_tolerance
    assert coupling.controller.max_force_change == r.force_change_bound


@pytest.mark.parametrize(
    "change, message",
    [
        ({"numerics": {"dt": 1.0}}, r"numerics.dt = 1: must be <= t_c / steps_per_contact"),
        ({"run": {"t_end": 1e3}, "numerics": {"max_steps": 1_000_000}}, "above numerics.max_steps"),
        ({"domain": {"width_d": 1e5, "height_d": 1e5, "pack_height_d": 5e4}}, "GiB are free"),
    ],
    ids=["time step", "steps", "memory"],
)
def test_the_checks_that_need_the_record_refuse_in_one_line(change, message):
    cfg = _config(**change)
    with pytest.raises(ConfigError, match=message) as err:
        derive(cfg)
    assert "\n" not in str(err.value)


def test_check_takes_a_record_of_its_own():
    """check(cfg, derived) weighs the record it is given (a caller that derives its own)."""
    cfg = _config()
    r = derive(cfg)
    bad = Derived(**{**r.__dict__, "time_step": 2 * r.time_step_limit})
    with pytest.raises(ConfigError, match="must be <= t_c / steps_per_contact"):
        check(cfg, bad)
