"""The contact forces of a step: every pair of the Verlet list and every grain near a wall,
per chunk of grains in parallel, with the law of :mod:`.contact` (its docstring has the
conventions and the time discretisation) and the walls of :mod:`.walls`."""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .contact import contact_law
from .geometry import flat, flat_motion, min_image
from .walls import wall_forces

__all__ = ["compute_forces"]

# Walls, in the order of ``wall_hist`` and ``chunk_wall_force``:
# 0: bottom (y = 0), 1: top (y = H), 2: left (x = 0), 3: right (x = W).


@njit(parallel=True, cache=True)
def compute_forces(g, nl, law, cell, out, sweep, reach, dt, spring_dt):
    """Add contact and wall forces and torques to the grains' ``force`` and ``torque``
    (``g``, ``nl``, ``law``, ``cell``, ``out``: the bundles of :mod:`granular_rt.dem.bundles`).

    The half Verlet list is flat: entry k pairs ``nbr_owner[k]`` with ``nbr_j[k]`` (owners
    ascending, ``nbr_start`` their CSR offsets). ``hist[k] = (xi, f_n)`` holds each listed
    pair's tangential spring [m] and last normal force [N]; ``wall_hist[i, wall]`` the same
    for walls, which are looked at only for the grains ``wall_grains`` (ascending; within a
    skin of a wall when the list was built; chunk c owns ``wall_grains[wall_lo[c]:
    wall_lo[c+1]]``) and only for the walls set in their bit mask ``wall_mask`` (bit w).
    ``pair_damp[k] = (gamma_n, 1 / (1 + dt gamma_n / (2 m_eff)))`` are the listed pairs'
    damping constants (:func:`granular_rt.dem.neighbors.list_companions`). ``reach`` [m]
    bounds |v_n| dt / 2 over all pairs (pairs closer than that may feel the
    impulse-weighted dashpot; a grain at a wall bounds its own, :func:`walls.wall_forces`).

    With ``sweep`` each chunk first sweeps its list entries without branches, keeping the
    numbers of the pairs within ``nl.sweep[0]`` (>= reach) in ``active`` (``kept[c]`` of
    them from the chunk's first entry) and clearing the history of the others; without it
    the kept pairs of the last sweep are used again (:func:`granular_rt.dem.stepping.
    sweep_due` says when that is exact). Then the contact law runs over the kept pairs only:
    in a flat loop the in-or-out test costs no branch mispredictions and no short inner
    loops (docs/notes/dem-performance.md).

    Grains are processed in the contiguous chunks [chunk_lo[t], chunk_lo[t+1]), one per
    thread. A chunk writes forces only on its own grains; a pair whose partner j lies in a
    later chunk stores its reaction in ``spill[k]`` (added afterwards in a fixed order by
    :func:`granular_rt.dem.neighbors.add_spills`), so results do not depend on scheduling.

    Springs advance with the half-step velocities ``vel``, ``omega``; dashpots use the
    predicted full-step velocities ``vel_pred``, ``omega_pred``. Per chunk it records the
    largest overlap [m] and its grain, the force the grains exert on each wall,
    ``out.wall_force[t, wall, xy]`` [N], and the largest normal approach speed [m/s] of
    the contacts that close in this step, ``out.onset[t, 0]`` between grains and
    ``out.onset[t, 1]`` at walls (a contact closes where its last normal force was zero
    and this one is not); returns the largest overlap [m].
    """
    # the arrays the parallel loop reads and writes, taken out of the bundles before it
    # (numba's parallel loops lose writes made through a bundle's field: see bundles)
    chunk_lo, nbr_start, kept, wall_lo = nl.chunk_lo, nl.nbr_start, nl.kept, nl.wall_lo
    overlap, overlap_grain, wall_force, onset_speed = (
        out.overlap,
        out.overlap_grain,
        out.wall_force,
        out.onset,
    )
    sweep_reach = nl.sweep[0]
    for c in prange(chunk_lo.size - 1):
        hi = np.uint64(chunk_lo[c + 1])
        k_lo = np.uint64(nbr_start[chunk_lo[c]])
        k_hi = np.uint64(nbr_start[hi])
        if sweep:
            kept[c] = _pairs_within_reach(k_lo, k_hi, g, nl, cell, sweep_reach)
        n_kept = np.uint64(kept[c])
        max_ov, max_ov_i, onset = _pair_forces(
            k_lo, k_lo + n_kept, hi, g, nl, law, cell, reach, dt, spring_dt
        )
        for w in range(4):
            wall_force[c, w, 0] = 0.0
            wall_force[c, w, 1] = 0.0
        w_ov, w_ov_i, w_onset = wall_forces(
            c, wall_lo[c], wall_lo[c + 1], g, nl, law, cell, dt, spring_dt, wall_force
        )
        if w_ov > max_ov:
            max_ov = w_ov
            max_ov_i = w_ov_i
        overlap[c] = max_ov
        overlap_grain[c] = max_ov_i
        onset_speed[c, 0] = onset
        onset_speed[c, 1] = w_onset
    return overlap.max()


_0 = np.uint64(0)
_1 = np.uint64(1)
_2 = np.uint64(2)
_3 = np.uint64(3)


@njit(cache=True, error_model="numpy")
def _pairs_within_reach(k_lo, k_hi, g, nl, cell, reach):
    """Keep (in ``nl.active[k_lo:]``) the list entries k_lo..k_hi-1 whose centres are
    closer than r_i + r_j + reach, clear the others' history; returns how many were kept.
    Branch-free: the keep flag is added to the count and multiplies the history."""
    x, h = flat(g.pos), flat(nl.hist)
    radius, nbr_owner, nbr_j, active = g.radius, nl.nbr_owner, nl.nbr_j, nl.active
    box_w, periodic = cell.width, cell.periodic
    half_w = 0.5 * box_w if periodic else np.inf
    m = k_lo
    for k in range(k_lo, k_hi):
        i = np.uint64(nbr_owner[k])
        j = np.uint64(nbr_j[k])
        dx = min_image(x[_2 * j] - x[_2 * i], box_w, half_w)
        dy = x[_2 * j + _1] - x[_2 * i + _1]
        rr = radius[i] + radius[j] + reach
        keep = dx * dx + dy * dy < rr * rr
        active[m] = k
        m += _1 if keep else _0
        scale = 1.0 if keep else 0.0
        h[_2 * k] *= scale
        h[_2 * k + _1] *= scale
    return m - k_lo


@njit(cache=True, error_model="numpy")
def _pair_forces(q_lo, q_hi, hi, g, nl, law, cell, reach, dt, spring_dt):
    """Contact law for the kept pairs ``nl.active[q_lo:q_hi]`` of a chunk whose grains end
    before ``hi``; returns the largest overlap [m], its grain, and the largest approach
    speed p_n [m/s] of the pairs whose contact closes in this step."""
    x, v, vp, f = flat_motion(g)
    h, pair_damp, sp = flat(nl.hist), flat(nl.pair_damp), flat(nl.spill)
    omega, omega_pred, torque = g.omega, g.omega_pred, g.torque
    radius, inv_mass = g.radius, g.inv_mass
    nbr_owner, nbr_j, active = nl.nbr_owner, nl.nbr_j, nl.active
    box_w, periodic = cell.width, cell.periodic
    k_n, k_t, friction = law.k_n, law.k_t, law.friction
    tangential_damping_ratio = law.tangential_damping_ratio
    max_ov = 0.0
    max_ov_i = -1
    onset = 0.0
    quarter_dt2 = 0.25 * dt * dt
    half_w = 0.5 * box_w if periodic else np.inf
    inv_k_t = 1.0 / k_t
    for q in range(q_lo, q_hi):
        k = np.uint64(active[q])
        i = np.uint64(nbr_owner[k])
        j = np.uint64(nbr_j[k])
        ix = _2 * i
        iy = ix + _1
        jx = _2 * j
        jy = jx + _1
        k0 = _2 * k
        k1 = k0 + _1
        dx = min_image(x[jx] - x[ix], box_w, half_w)
        dy = x[jy] - x[iy]
        ri = radius[i]
        rj = radius[j]
        rs = ri + rj
        r2 = dx * dx + dy * dy
        rs2 = rs * rs
        if r2 > rs2:
            # apart by gap = dist - rs: the dashpot's weighting needs gap < |v_n| dt/2
            # <= reach, so a pair kept beyond reach (within the sweep's margin) leaves
            # first, without its velocities; then gap < |dp| dt/2, tested without a
            # square root as gap (dist + rs) = r2 - rs^2 with dist + rs < 2 rs + reach.
            near = rs + reach
            if r2 >= near * near:
                h[k0] = 0.0
                h[k1] = 0.0
                continue
            dpx = vp[ix] - vp[jx]
            dpy = vp[iy] - vp[jy]
            g2 = r2 - rs2
            e = 2.0 * rs + reach
            if g2 * g2 >= (dpx * dpx + dpy * dpy) * quarter_dt2 * e * e:
                h[k0] = 0.0
                h[k1] = 0.0
                continue
        else:
            dpx = vp[ix] - vp[jx]
            dpy = vp[iy] - vp[jy]
        dist = math.sqrt(r2)
        delta = rs - dist
        inv_dist = 1.0 / dist
        nx = dx * inv_dist
        ny = dy * inv_dist
        dvx = v[ix] - v[jx]
        dvy = v[iy] - v[jy]
        v_t = -dvx * ny + dvy * nx + omega[i] * ri + omega[j] * rj
        p_n = dpx * nx + dpy * ny
        p_t = -dpx * ny + dpy * nx + omega_pred[i] * ri + omega_pred[j] * rj
        inv_m_eff = inv_mass[i] + inv_mass[j]
        gamma_n = pair_damp[k0]
        inv_den = pair_damp[k1]
        f_old = h[k1]
        f_n, f_t, xi = contact_law(
            delta,
            p_n,
            p_t,
            v_t,
            h[k0],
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
        )
        h[k0] = xi
        h[k1] = f_n
        fx = -f_n * nx - f_t * ny
        fy = -f_n * ny + f_t * nx
        f[ix] += fx
        f[iy] += fy
        torque[i] += ri * f_t
        if j < hi:
            f[jx] -= fx
            f[jy] -= fy
            torque[j] += rj * f_t
        else:
            c0 = _3 * k
            sp[c0] = -fx
            sp[c0 + _1] = -fy
            sp[c0 + _2] = rj * f_t
        if delta > max_ov:
            max_ov = delta
            max_ov_i = np.int64(i)
        if f_old == 0.0 and f_n != 0.0:
            onset = max(onset, p_n)
    return max_ov, max_ov_i, onset
