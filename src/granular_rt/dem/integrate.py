"""Velocity-Verlet integration of translation and rotation.

One step of size dt:  v += dt/2 F/m;  x += dt v;  F = F(x, v);  v += dt/2 F/m  (and the same
for omega with the torque and I). Consecutive steps fuse the closing half kick of one step
with the opening half kick of the next into a full kick (``kick_factor = 1``).
Velocity-dependent forces (dashpots, drag) use the predicted full-step velocity
v* = v_{n+1/2} + dt/2 F_n/m rather than the half-step velocity (LAMMPS's choice, which
makes the damping first order); tangential springs advance with the half-step velocity,
the exact change of the contact point's position. See :mod:`granular_rt.dem.forces`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .geometry import flat, flat_motion, min_image, wrap

__all__ = ["kick_drift", "kick", "drift_keeps_walls", "BAD_NONE", "BAD_NONFINITE", "BAD_OUTSIDE"]

BAD_NONE = 0
BAD_NONFINITE = 1
BAD_OUTSIDE = 2


@njit(parallel=True, cache=True)
def kick_drift(g, body, nl, cell, out, ext_elapsed, dt, kick_factor):
    """Kick by ``kick_factor * dt`` with the current forces, drift by dt, predict the
    full-step velocity v* = v_{n+1/2} + dt/2 F_n/m (used by the dashpots, which makes the
    damping second-order accurate), then reset the forces to the body forces:

        F_i = (rho_g - rho_f) V_i g + F_ext,i + R_i t_e - beta_i v*_i - drag_rate m_i v*_i,
        tau_i = -drag_rate I_i w*_i

    with the external force F_ext, its rate R [N/s] times the time t_e = ``ext_elapsed``
    [s] since it was set, and its velocity coefficient beta [kg/s] (the fluid coupling's
    trend and linearised drag; ``has_external_force`` False skips reading the three arrays).
    ``g``, ``body``, ``nl``, ``cell``, ``out``: the bundles of
    :mod:`granular_rt.dem.bundles`.

    Also records, per chunk, whether a grain has moved more than half the skin about the
    common drift c = ``nl.drift_ref[:2]`` [m] since the list was built, the first grain
    with a non-finite state or outside the box, and the largest squared predicted and
    drift (half-step) speeds about the common velocity u = ``nl.drift_ref[2:4]`` [m/s].
    Returns, over all chunks (the caller then needs no array reductions of its own per
    step), ``(bad, rebuild, speed2, drift2)``:

    - ``rebuild``: the list may miss a pair or a wall contact. Any one vector c bounds two
      grains' relative displacement since the build, |d_i - d_j| <= |d_i - c| + |d_j - c|,
      so the list holds while every grain stays within half the skin of c and no grain
      that was not flagged near a wall can have come within half a skin of it
      (:func:`drift_keeps_walls`). A pack moving as a whole rebuilds when its grains
      spread, not each time it has moved half a skin; grains moving against the common
      drift rebuild it at worst twice as often (|d_i - c| <= 2 max |d|).
    - ``speed2`` [m2/s2]: max |v* - u|^2, which bounds half a pair's squared relative
      predicted speed, |v*_i - v*_j| / 2 <= max |v* - u|;
    - ``drift2`` [m2/s2]: max |v - u|^2 for the drift velocities (a step's relative
      displacement of two grains is at most twice its root times dt).
    """
    chunk_lo = nl.chunk_lo  # (read before the parallel loop: see bundles)
    for c in prange(chunk_lo.size - 1):
        _kick_drift_chunk(
            c,
            np.uint64(chunk_lo[c]),
            np.uint64(chunk_lo[c + 1]),
            g,
            body,
            nl,
            cell,
            out,
            ext_elapsed,
            dt,
            kick_factor,
        )
    rebuild = out.rebuild.max() != 0 or not drift_keeps_walls(nl)
    return out.bad_grain.max() >= 0, rebuild, out.speed2.max(), out.drift2.max()


@njit(cache=True)
def drift_keeps_walls(nl):
    """Whether the common drift c = ``nl.drift_ref[:2]`` [m] keeps the grains not flagged
    near a wall at the build at least half a skin from it: such a grain was at least
    ``nl.wall_room[w]`` + skin from wall w (0 bottom, 1 top, 2 left, 3 right) and has moved
    towards it by at most c's component towards it plus half a skin."""
    cx = nl.drift_ref[0]
    cy = nl.drift_ref[1]
    room = nl.wall_room
    return -cy <= room[0] and cy <= room[1] and -cx <= room[2] and cx <= room[3]


_1 = np.uint64(1)
_2 = np.uint64(2)


@njit(cache=True, error_model="numpy")
def _kick_drift_chunk(c, lo, hi, g, body, nl, cell, out, ext_elapsed, dt, kick_factor):
    """:func:`kick_drift` for the grains lo..hi-1 (chunk c), on flat views of the arrays."""
    x, v, vp, f = flat_motion(g)
    fe, fr, xb = flat(g.external_force), flat(g.external_force_rate), flat(nl.pos_build)
    omega, omega_pred, torque = g.omega, g.omega_pred, g.torque
    inv_mass, inv_inertia, mass, inertia = g.inv_mass, g.inv_inertia, g.mass, g.inertia
    buoyant_mass, external_drag = g.buoyant_mass, g.external_drag
    has_external_force, drag_rate = body.has_external_force, body.drag_rate
    gravity_x, gravity_y = body.gravity_x, body.gravity_y
    box_w, box_h, periodic, half_skin = cell.width, cell.height, cell.periodic, nl.half_skin
    lim2 = half_skin * half_skin
    cx, cy, ux, uy = nl.drift_ref[0], nl.drift_ref[1], nl.drift_ref[2], nl.drift_ref[3]
    moved = 0
    bad_i = -1
    bad_kind = BAD_NONE
    speed2 = 0.0
    drift2 = 0.0
    a = kick_factor * dt
    hdt = 0.5 * dt
    wrap_hi = box_w if periodic else np.inf
    wrap_lo = 0.0 if periodic else -np.inf
    half_w = 0.5 * box_w if periodic else np.inf
    for i in range(lo, hi):
        ix = _2 * i
        iy = ix + _1
        im = inv_mass[i]
        ax = f[ix] * im
        ay = f[iy] * im
        alpha = torque[i] * inv_inertia[i]
        vx = v[ix] + a * ax
        vy = v[iy] + a * ay
        w = omega[i] + a * alpha
        px = x[ix] + dt * vx
        py = x[iy] + dt * vy
        px = wrap(px, box_w, wrap_lo, wrap_hi)
        x[ix] = px
        x[iy] = py
        v[ix] = vx
        v[iy] = vy
        omega[i] = w
        vpx = vx + hdt * ax
        vpy = vy + hdt * ay
        wp = w + hdt * alpha
        vp[ix] = vpx
        vp[iy] = vpy
        omega_pred[i] = wp
        speed2 = max(speed2, (vpx - ux) * (vpx - ux) + (vpy - uy) * (vpy - uy))
        drift2 = max(drift2, (vx - ux) * (vx - ux) + (vy - uy) * (vy - uy))
        mb = buoyant_mass[i]
        fx = mb * gravity_x
        fy = mb * gravity_y
        tq = 0.0
        if has_external_force:
            beta = external_drag[i]
            fx += fe[ix] + ext_elapsed * fr[ix] - beta * vpx
            fy += fe[iy] + ext_elapsed * fr[iy] - beta * vpy
        if drag_rate != 0.0:
            fx -= drag_rate * mass[i] * vpx
            fy -= drag_rate * mass[i] * vpy
            tq = -drag_rate * inertia[i] * wp
        f[ix] = fx
        f[iy] = fy
        torque[i] = tq
        dx = min_image(px - xb[ix], box_w, half_w)
        dy = py - xb[iy]
        if (dx - cx) * (dx - cx) + (dy - cy) * (dy - cy) > lim2:
            moved = 1
        if bad_i < 0:
            if not (
                math.isfinite(px)
                and math.isfinite(py)
                and math.isfinite(vx)
                and math.isfinite(vy)
                and math.isfinite(w)
            ):
                bad_i = np.int64(i)
                bad_kind = BAD_NONFINITE
            elif py < 0.0 or py > box_h or (not periodic and (px < 0.0 or px > box_w)):
                bad_i = np.int64(i)
                bad_kind = BAD_OUTSIDE
    out.rebuild[c] = moved
    out.bad_grain[c] = bad_i
    out.bad_kind[c] = bad_kind
    out.speed2[c] = speed2
    out.drift2[c] = drift2


@njit(parallel=True, cache=True)
def kick(vel, omega, force, torque, inv_mass, inv_inertia, a, chunk_lo):
    """v += a F/m, omega += a tau/I  (a [s] is dt/2 for the closing half kick)."""
    n_chunks = chunk_lo.size - 1
    for c in prange(n_chunks):
        for i in range(chunk_lo[c], chunk_lo[c + 1]):
            vel[i, 0] += a * force[i, 0] * inv_mass[i]
            vel[i, 1] += a * force[i, 1] * inv_mass[i]
            omega[i] += a * torque[i] * inv_inertia[i]
