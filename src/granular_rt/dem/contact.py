"""Contact forces: linear spring-dashpot normal law, Cundall-Strack tangential spring.

Conventions (2D, x horizontal, y up). For a pair (i, j) the unit normal n points from i to
j, the tangent is t = (-n_y, n_x). The overlap is delta = r_i + r_j - |x_j - x_i| > 0 in
contact. The velocity of i's contact point relative to j's is

    v_rel = v_i - v_j + (omega_i r_i + omega_j r_j) t,   v_n = v_rel . n (> 0 approaching),
                                                          v_t = v_rel . t.

The force on i is  F_i = -f_n n + f_t t  and F_j = -F_i; the torques are r_i f_t on i and
r_j f_t on j (lever arm the radius, not the radius less half the overlap). Walls are
the same law with a partner of infinite mass at rest. The tangential spring xi [m] is a
scalar along t: in 2D that is the Cundall-Strack spring rotated rigidly with the contact.

Time discretisation (see docs/dem.md). A force sampled once per step acts over the whole
step, so the kink of the spring force and the jump of the dashpot force when a contact opens
or closes cost phase-dependent errors: with plain sampling, restitution at e = 0.3 and 20
steps per contact is off by up to 11 %, and an elastic gas drifts by 1e-4 of its energy in
10,000 steps. Two measures make both second order:
1. in the step where the surfaces cross (|delta| < |v_n| dt / 2) the spring force is its
   average over the step, k_n (delta + |v_n| dt/2)^2 / (2 |v_n| dt), and the dashpot acts
   with the weight w = clamp(delta / (|v_n| dt) + 1/2, 0, 1), the fraction of the step in
   overlap;
2. the normal dashpot uses the pair's end-of-step approach speed v*, the predicted speed
   with this pair's own force change solved implicitly:
   v* = (p_n - dt/(2 m_eff) (f_spring - f_old)) / (1 + dt gamma_n w / (2 m_eff)).
"""

from __future__ import annotations

import math

from numba import njit

__all__ = ["contact_law"]


@njit(inline="always", cache=True, error_model="numpy")
def contact_law(
    delta,
    p_n,
    p_t,
    v_t,
    xi,
    f_old,
    inv_m_eff,
    gamma_n,
    inv_den,
    k_n,
    k_t,
    inv_k_t,
    tangential_damping_ratio,
    friction,
    dt,
    spring_dt,
):
    """One contact's forces over one step.

    Parameters
    ----------
    delta : overlap [m] (may be slightly negative: the dashpot's impulse weighting)
    p_n, p_t : predicted end-of-step normal approach speed and slip speed [m/s]
    v_t : half-step slip speed [m/s]; advances the tangential spring xi [m] by
        v_t spring_dt (spring_dt = dt when stepping, 0 when re-evaluating a state)
    f_old : the pair's normal force at the previous step [N]
    inv_m_eff : 1 / effective mass [1/kg]; gamma_n : normal damping coefficient [kg/s]
    inv_den : 1 / (1 + dt gamma_n inv_m_eff / 2), precomputed per pair [1]
    k_n, k_t : stiffnesses [N/m]; inv_k_t = 1 / k_t [m/N]
    tangential_damping_ratio : gamma_t / gamma_n; friction : the Coulomb coefficient mu
    dt : time step [s] (sets the dashpot's impulse weighting); spring_dt [s]

    Returns ``(f_n, f_t, xi_new)``: normal force [N] (repulsive > 0; the dashpot makes it
    slightly negative as surfaces part), tangential force on i along t [N], updated spring.
    The tangential force is capped at mu max(f_n, 0) (Coulomb); while sliding the spring
    holds the force it carries, xi = -f_t / k_t. Without overlap f_t = xi = 0.
    """
    half_travel = 0.5 * abs(p_n) * dt
    h = 0.5 * dt * inv_m_eff
    if delta >= half_travel:  # overlapping for the whole step (the common case)
        spring = k_n * delta
        f_n = spring + gamma_n * (p_n - h * (spring - f_old)) * inv_den
    elif delta <= -half_travel:
        f_n = 0.0
    else:  # surfaces cross during this step: step-averaged spring and dashpot weight
        w = 0.5 + 0.5 * delta / half_travel
        spring = k_n * (delta + half_travel) ** 2 / (4.0 * half_travel)
        f_n = spring + gamma_n * w * (p_n - h * (spring - f_old)) / (1.0 + h * gamma_n * w)
    if delta <= 0.0:
        return f_n, 0.0, 0.0
    xi = xi + v_t * spring_dt
    f_t = -(k_t * xi + tangential_damping_ratio * gamma_n * p_t)
    limit = friction * max(f_n, 0.0)
    if abs(f_t) > limit:
        f_t = math.copysign(limit, f_t)
        xi = -f_t * inv_k_t  # a product: LLVM computes this branch unconditionally
    return f_n, f_t, xi
