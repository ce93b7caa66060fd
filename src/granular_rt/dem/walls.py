"""The walls' forces on the grains, and the energy stored in all springs.

A wall is the contact law of :mod:`.forces` with a partner of infinite mass at rest; walls
are numbered as in ``wall_hist`` and ``chunk_wall_force``: 0 bottom (y = 0), 1 top
(y = H), 2 left (x = 0), 3 right (x = W).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .contact import contact_law
from .geometry import flat, flat_motion, min_image

__all__ = ["wall_forces", "elastic_energy"]

# unsigned indices (the kernels keep their index arithmetic in uint64)
_1 = np.uint64(1)
_2 = np.uint64(2)
_8 = np.uint64(8)


@njit(cache=True, error_model="numpy")
def wall_forces(c, w_lo, w_hi, g, nl, law, cell, dt, spring_dt, chunk_wall_force):
    """Wall forces on the grains ``nl.wall_grains[w_lo:w_hi]`` (chunk c): the partner is at
    rest with infinite mass, the normal n points from the grain to the wall; adds each
    wall's share to ``chunk_wall_force[c]`` [N]. Returns the largest wall overlap [m], its
    grain, and the largest approach speed p_n [m/s] of the wall contacts that close in
    this step (``g``, ``nl``, ``law``, ``cell``: bundles, :mod:`granular_rt.dem.bundles`).
    A grain apart from a wall by |v*| dt or more is skipped: the step-weighted dashpot
    needs a gap below |p_n| dt / 2 <= |v*| dt / 2."""
    x, v, vp, f = flat_motion(g)
    wh = flat(nl.wall_hist)
    omega, omega_pred, torque = g.omega, g.omega_pred, g.torque
    radius, inv_mass = g.radius, g.inv_mass
    wall_grains, wall_mask = nl.wall_grains, nl.wall_mask
    box_w, box_h = cell.width, cell.height
    wall_k_n, wall_k_t, wall_damp = law.wall_k_n, law.wall_k_t, law.wall_damp
    wall_friction, tangential_damping_ratio = law.wall_friction, law.tangential_damping_ratio
    max_ov = 0.0
    max_ov_i = -1
    onset = 0.0
    inv_wall_k_t = 1.0 / wall_k_t
    for q in range(w_lo, w_hi):
        i = np.uint64(wall_grains[q])
        ix = _2 * i
        iy = ix + _1
        xi_ = x[ix]
        yi = x[iy]
        vxi = v[ix]
        vyi = v[iy]
        pxi = vp[ix]
        pyi = vp[iy]
        ri = radius[i]
        wri = omega[i] * ri
        pwri = omega_pred[i] * ri
        reach = math.sqrt(pxi * pxi + pyi * pyi) * dt
        fxi = 0.0
        fyi = 0.0
        ti = 0.0
        w0 = _8 * i
        inv_mi = inv_mass[i]
        gamma_w = wall_damp / math.sqrt(inv_mi)
        inv_den_w = 1.0 / (1.0 + 0.5 * dt * gamma_w * inv_mi)
        mask = wall_mask[q]
        for w in range(4):
            if not (mask >> w) & 1:
                continue
            if w == 0:
                delta = ri - yi
                nx = 0.0
                ny = -1.0
            elif w == 1:
                delta = yi + ri - box_h
                nx = 0.0
                ny = 1.0
            elif w == 2:
                delta = ri - xi_
                nx = -1.0
                ny = 0.0
            else:
                delta = xi_ + ri - box_w
                nx = 1.0
                ny = 0.0
            q0 = w0 + _2 * np.uint64(w)
            if delta <= -reach:
                wh[q0] = 0.0
                wh[q0 + _1] = 0.0
                continue
            v_t = -vxi * ny + vyi * nx + wri
            p_n = pxi * nx + pyi * ny
            p_t = -pxi * ny + pyi * nx + pwri
            f_old = wh[q0 + _1]
            f_n, f_t, xi = contact_law(
                delta,
                p_n,
                p_t,
                v_t,
                wh[q0],
                f_old,
                inv_mi,
                gamma_w,
                inv_den_w,
                wall_k_n,
                wall_k_t,
                inv_wall_k_t,
                tangential_damping_ratio,
                wall_friction,
                dt,
                spring_dt,
            )
            wh[q0] = xi
            wh[q0 + _1] = f_n
            fx = -f_n * nx - f_t * ny
            fy = -f_n * ny + f_t * nx
            fxi += fx
            fyi += fy
            ti += ri * f_t
            chunk_wall_force[c, w, 0] -= fx
            chunk_wall_force[c, w, 1] -= fy
            if delta > max_ov:
                max_ov = delta
                max_ov_i = np.int64(i)
            if f_old == 0.0 and f_n != 0.0:
                onset = max(onset, p_n)
        f[ix] += fxi
        f[iy] += fyi
        torque[i] += ti
    return max_ov, max_ov_i, onset


@njit(cache=True)
def elastic_energy(
    pos,
    radius,
    nbr_start,
    nbr_j,
    hist,
    wall_hist,
    box_w,
    box_h,
    periodic,
    k_n,
    k_t,
    wall_k_n,
    wall_k_t,
):
    """Energy [J] stored in the normal and tangential springs of all contacts and walls."""
    n = radius.size
    e = 0.0
    half_w = 0.5 * box_w if periodic else np.inf
    for i in range(n):
        for k in range(nbr_start[i], nbr_start[i + 1]):
            j = nbr_j[k]
            dx = min_image(pos[j, 0] - pos[i, 0], box_w, half_w)
            dy = pos[j, 1] - pos[i, 1]
            delta = radius[i] + radius[j] - math.sqrt(dx * dx + dy * dy)
            if delta > 0.0:
                e += 0.5 * k_n * delta * delta + 0.5 * k_t * hist[k, 0] ** 2
        deltas = (
            radius[i] - pos[i, 1],
            pos[i, 1] + radius[i] - box_h,
            radius[i] - pos[i, 0],
            pos[i, 0] + radius[i] - box_w,
        )
        for w in range(4):
            if periodic and w >= 2:
                continue
            if deltas[w] > 0.0:
                e += 0.5 * wall_k_n * deltas[w] ** 2 + 0.5 * wall_k_t * wall_hist[i, w, 0] ** 2
    return e
