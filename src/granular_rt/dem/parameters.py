"""Contact-law parameters: stiffness, damping and time step from physical targets.

Linear spring-dashpot (docs/design.md, section 3). For a contact of effective mass m_eff, normal
stiffness k_n and damping coefficient gamma_n = 2 zeta sqrt(k_n m_eff):

    e   = exp(-zeta pi / sqrt(1 - zeta^2))                      (restitution)
    t_c = pi / (omega_0 sqrt(1 - zeta^2)),  omega_0 = sqrt(k_n / m_eff)   (contact duration)

so that a restitution coefficient e fixes zeta = -ln e / sqrt(pi^2 + ln^2 e) for every pair,
whatever its masses (the damping coefficient scales with sqrt(m_eff)).
"""

from __future__ import annotations

import math
from typing import NamedTuple

__all__ = [
    "ContactLaw",
    "damping_ratio",
    "contact_time",
    "restitution_from_damping",
    "stiffness_for_overlap",
    "STIFFNESS_SAFETY",
]

# k_n from the overlap target: the deepest contact of a pack of n_layers = h_p / d grains
# carries about the weight of its column, F = n_layers m_b g (a hexagonal column gives 0.67 of
# that on each of its two supports; force chains in random packs carry up to a few times the
# mean). Settled polydisperse packs of 20, 60 and 100 layers showed maximal overlaps of
# 1.8, 2.2 and 2.4 times the target with the plain column weight; the factor below brings
# the maximum to or slightly below the target (tests/validation/test_packing.py checks it).
STIFFNESS_SAFETY = 2.5

# Tangential damping: the tangential effective mass of two spheres (I = m d^2/10) is 2/7 of
# the normal one, so gamma_t = gamma_n sqrt(2/7 * k_t/k_n) gives the tangential spring the
# same damping ratio as the normal one (gamma_t = 2/7 gamma_n for the default k_t = 2/7 k_n).
TANGENTIAL_MASS_RATIO = 2.0 / 7.0


def damping_ratio(restitution: float) -> float:
    """Damping ratio zeta (fraction of critical) that gives restitution coefficient e."""
    if not 0.0 < restitution <= 1.0:
        raise ValueError(f"restitution = {restitution!r}: must be in (0, 1]")
    ln_e = math.log(restitution)
    return -ln_e / math.sqrt(math.pi**2 + ln_e**2)


def restitution_from_damping(zeta: float) -> float:
    """Inverse of :func:`damping_ratio`."""
    return math.exp(-zeta * math.pi / math.sqrt(1.0 - zeta**2))


def contact_time(k_n: float, m_eff: float, restitution: float) -> float:
    """Duration t_c [s] of a linear spring-dashpot contact (until the overlap returns to 0)."""
    zeta = damping_ratio(restitution)
    return math.pi / (math.sqrt(k_n / m_eff) * math.sqrt(1.0 - zeta**2))


def stiffness_for_overlap(
    *, buoyant_weight: float, n_layers: float, diameter: float, overlap_target: float
) -> float:
    """Normal stiffness k_n [N/m] such that a column of ``n_layers`` grains of buoyant weight
    ``buoyant_weight`` [N] compresses its deepest contact by ``overlap_target`` * d."""
    force = STIFFNESS_SAFETY * max(n_layers, 1.0) * buoyant_weight
    return force / (overlap_target * diameter)


def stiffness_for_impact(
    *, mass: float, speed: float, diameter: float, overlap_target: float
) -> float:
    """Normal stiffness k_n [N/m] such that a grain of ``mass`` [kg] hitting a wall at
    ``speed`` [m/s] overlaps it by at most ``overlap_target`` * d: the undamped peak
    v sqrt(m / k) (damping only lowers it)."""
    return mass * speed * speed / (overlap_target * diameter) ** 2


class ContactLaw(NamedTuple):
    """Numbers the force kernels need, grain-grain and grain-wall, under one name each from
    here to the contact law (a named tuple: the compiled step takes it as it is).

    ``damp`` and ``wall_damp`` are 2 zeta sqrt(k_n): a pair's damping coefficient is
    damp * sqrt(m_eff).
    """

    k_n: float  # [N/m]
    k_t: float  # [N/m]
    damp: float  # [sqrt(N kg / m)]
    friction: float  # [1]
    wall_k_n: float  # [N/m]
    wall_k_t: float  # [N/m]
    wall_damp: float  # [sqrt(N kg / m)]
    wall_friction: float  # [1]
    tangential_damping_ratio: float  # gamma_t / gamma_n [1]

    @classmethod
    def from_targets(
        cls,
        *,
        k_n: float,
        restitution: float,
        friction: float,
        wall_restitution: float,
        wall_friction: float,
        tangential_stiffness_ratio: float,
    ) -> ContactLaw:
        """Build from the stiffness, restitution coefficients and friction coefficients."""
        k_t = tangential_stiffness_ratio * k_n
        return cls(
            k_n=k_n,
            k_t=k_t,
            damp=2.0 * damping_ratio(restitution) * math.sqrt(k_n),
            friction=friction,
            wall_k_n=k_n,
            wall_k_t=k_t,
            wall_damp=2.0 * damping_ratio(wall_restitution) * math.sqrt(k_n),
            wall_friction=wall_friction,
            tangential_damping_ratio=math.sqrt(TANGENTIAL_MASS_RATIO * tangential_stiffness_ratio),
        )
