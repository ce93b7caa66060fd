"""Contact-law parameters: the analytic relations between e, zeta and t_c."""

import math

import pytest

from granular_rt.dem.parameters import (
    ContactLaw,
    contact_time,
    damping_ratio,
    restitution_from_damping,
    stiffness_for_overlap,
)


@pytest.mark.parametrize("e", [0.05, 0.3, 0.5, 0.9, 1.0])
def test_damping_ratio_inverts(e):
    assert restitution_from_damping(damping_ratio(e)) == pytest.approx(e, rel=1e-12)


def test_elastic_limits():
    assert damping_ratio(1.0) == 0.0
    # undamped: half a period of the spring, pi sqrt(m / k)
    assert contact_time(4.0, 1.0, 1.0) == pytest.approx(math.pi / 2.0, rel=1e-15)
    with pytest.raises(ValueError, match="restitution"):
        damping_ratio(0.0)


def test_law_and_stiffness():
    law = ContactLaw.from_targets(
        k_n=10.0,
        restitution=0.5,
        friction=0.3,
        wall_restitution=0.9,
        wall_friction=0.0,
        tangential_stiffness_ratio=2.0 / 7.0,
    )
    assert law.k_t == pytest.approx(20.0 / 7.0)
    assert law.damp == pytest.approx(2.0 * damping_ratio(0.5) * math.sqrt(10.0))
    assert law.tangential_damping_ratio == pytest.approx(2.0 / 7.0)  # same damping ratio
    k = stiffness_for_overlap(
        buoyant_weight=1e-8, n_layers=100, diameter=1e-4, overlap_target=0.005
    )
    assert k == pytest.approx(2.5 * 100 * 1e-8 / (0.005 * 1e-4))
