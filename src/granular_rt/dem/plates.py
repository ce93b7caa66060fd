"""Friction of the grains on the two plates of a Hele-Shaw cell (a quasi-2D model).

The 2D cell is the plane between two plates a gap b apart. A grain pressed in that plane by
its contacts presses on the plates too: the plate-normal stress is a Janssen coefficient K
times the in-plane mean stress (the redirection of the quasi-2D models of confined
granular-fluid packs: Sandnes et al., "Labyrinth patterns in confined granular-fluid
systems", Phys. Rev. Lett. 2007; Eriksen et al., "Pattern formation of frictional fingers in
a gravitational potential", arXiv:1605.07436). For grain i, with its in-plane mean stress
times volume sigma_i V_i = (r_i / 2) sum_c f_n,c (the virial of its contacts' elastic
normal forces, grains and walls), the two plates' friction per volume 2 mu_p K sigma / b
bounds the plates' force on it by

    F_max,i = mu_p K (r_i / b) sum_c f_n,c.

Below the bound the grain sticks: a tangential spring to the plates (Cundall-Strack, with
history, the walls' tangential stiffness and damping) holds it; above it the grain slides
with |F| = F_max against its velocity. A grain with no contacts feels no plate friction
(the plates are vertical: gravity does not press on them). All of it acts only where
``PlateFriction`` is given; the 2D cell without plates is unchanged.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from numba import njit

from .geometry import min_image

__all__ = ["PlateFriction", "plate_load", "plate_forces"]


@dataclass(frozen=True)
class PlateFriction:
    """The plates' friction: coefficient mu_p [1], Janssen coefficient K [1], gap b [m]."""

    friction: float
    redirection: float
    gap: float
    #: the plates' velocity [m/s] in the plane (0 in a cell; a Janssen test pulls them to
    #: mobilise the friction everywhere, as the experiments of Vanel and Clement pull theirs)
    velocity: tuple[float, float] = (0.0, 0.0)

    @property
    def load_per_radius(self) -> float:
        """K / b [1/m]: F_max,i = mu_p (K / b) r_i sum_c f_n,c."""
        return self.redirection / self.gap


@njit(cache=True, error_model="numpy")
def plate_load(g, nl, law, cell, plates):
    """``plates.load``: load_i = the sum of the elastic normal forces k delta on grain i [N],
    from the grains in its list and from the walls (the floor, the lid and, unless periodic,
    the sides). ``g``, ``nl``, ``law``, ``cell``, ``plates``: the bundles of
    :mod:`granular_rt.dem.bundles`."""
    pos, radius, nbr_owner, nbr_j = g.pos, g.radius, nl.nbr_owner, nl.nbr_j
    k_n, wall_k_n, load = law.k_n, law.wall_k_n, plates.load
    width, height, periodic = cell.width, cell.height, cell.periodic
    n = radius.size
    half_w = 0.5 * width if periodic else math.inf
    for i in range(n):
        load[i] = 0.0
    for k in range(nbr_j.size):
        i = nbr_owner[k]
        j = nbr_j[k]
        dx = min_image(pos[j, 0] - pos[i, 0], width, half_w)
        dy = pos[j, 1] - pos[i, 1]
        rs = radius[i] + radius[j]
        d2 = dx * dx + dy * dy
        if d2 < rs * rs:
            f = k_n * (rs - math.sqrt(d2))
            load[i] += f
            load[j] += f
    for i in range(n):
        r = radius[i]
        x = pos[i, 0]
        y = pos[i, 1]
        s = 0.0
        if y < r:
            s += r - y
        if y > height - r:
            s += y - (height - r)
        if not periodic:
            if x < r:
                s += r - x
            if x > width - r:
                s += x - (width - r)
        load[i] += wall_k_n * s


@njit(cache=True, error_model="numpy")
def plate_forces(g, law, plates, spring_dt):
    """Add the plates' force on every grain: F = -k_t xi - gamma (v* - u), capped at F_max
    (module docstring), u the plates' velocity [m/s]. The spring xi [m] (``plates.hist``)
    advances by the half-step velocity relative to the plates times ``spring_dt`` [s]; its
    stiffness and damping are the walls' tangential ones (gamma = wall_damp
    tangential_damping_ratio sqrt(m_i)). A capped spring is reset so that it gives the cap
    (sliding). ``g``, ``law``, ``plates``: bundles (:mod:`granular_rt.dem.bundles`)."""
    vel, vel_pred, force, radius, mass = g.vel, g.vel_pred, g.force, g.radius, g.mass
    load, hist, friction = plates.load, plates.hist, plates.friction
    load_per_radius, ux, uy = plates.load_per_radius, plates.velocity_x, plates.velocity_y
    k_t, damp = law.wall_k_t, law.wall_damp * law.tangential_damping_ratio
    for i in range(radius.size):
        fmax = friction * load_per_radius * radius[i] * load[i]
        if fmax <= 0.0:
            hist[i, 0] = 0.0
            hist[i, 1] = 0.0
            continue
        hx = hist[i, 0] + (vel[i, 0] - ux) * spring_dt
        hy = hist[i, 1] + (vel[i, 1] - uy) * spring_dt
        gamma = damp * math.sqrt(mass[i])
        vx = vel_pred[i, 0] - ux
        vy = vel_pred[i, 1] - uy
        fx = -k_t * hx - gamma * vx
        fy = -k_t * hy - gamma * vy
        f2 = fx * fx + fy * fy
        if f2 > fmax * fmax:
            scale = fmax / math.sqrt(f2)
            fx *= scale
            fy *= scale
            hx = -(fx + gamma * vx) / k_t
            hy = -(fy + gamma * vy) / k_t
        hist[i, 0] = hx
        hist[i, 1] = hy
        force[i, 0] += fx
        force[i, 1] += fy
