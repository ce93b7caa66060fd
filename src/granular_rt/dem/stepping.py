"""The step loop in compiled code: consecutive velocity-Verlet steps between list rebuilds.

:meth:`granular_rt.dem.DEM.step` calls :func:`advance`, which runs the kernels of
:mod:`integrate`, :mod:`forces` and :mod:`neighbors` step after step and returns to Python
only when the steps are done, the Verlet list needs a rebuild or a guard trips. A step
called from Python cost ~10 us of argument passing for its two kernels (measured on four
grains), 4 % of a step of a 10,000-grain pack; the arithmetic is the same, so runs are
bit-identical to the loop in Python.
"""

from __future__ import annotations

import math

from numba import njit

from .forces import compute_forces
from .integrate import kick_drift
from .neighbors import add_spills

__all__ = ["advance", "step_forces", "STOP_DONE", "STOP_BAD_STATE", "STOP_REBUILD", "STOP_OVERLAP"]

STOP_DONE = 0  # all steps taken
STOP_BAD_STATE = 1  # a grain is non-finite or outside the box (after the drift)
STOP_REBUILD = 2  # the list needs a rebuild (after the drift, before the forces)
STOP_OVERLAP = 3  # an overlap above the guard (after the forces)


@njit(cache=True)
def step_forces(
    speed2,
    dt,
    spring_dt,
    pos,
    vel,
    omega,
    vel_pred,
    omega_pred,
    radius,
    inv_mass,
    force,
    torque,
    nbr_start,
    nbr_owner,
    nbr_j,
    hist,
    pair_damp,
    active,
    wall_hist,
    wall_grains,
    wall_mask,
    wall_lo,
    chunk_lo,
    spill,
    cross_k,
    box_w,
    box_h,
    periodic,
    k_n,
    k_t,
    gt_ratio,
    mu,
    k_n_w,
    k_t_w,
    damp_w,
    mu_w,
    chunk_overlap,
    chunk_overlap_grain,
    chunk_wall_force,
):
    """The contact and wall forces of a step (:func:`granular_rt.dem.forces.compute_forces`)
    with the reactions of chunk-crossing pairs added; springs advance by v_t spring_dt [s].
    ``speed2`` [m2/s2] bounds the grains' squared predicted speed: |v_n| dt / 2 <=
    (|v_i| + |v_j|) dt / 2 <= max |v| dt, so pairs that close may feel the step-weighted
    dashpot. Returns the largest overlap [m]."""
    max_ov = compute_forces(
        pos,
        vel,
        omega,
        vel_pred,
        omega_pred,
        radius,
        inv_mass,
        force,
        torque,
        nbr_start,
        nbr_owner,
        nbr_j,
        hist,
        pair_damp,
        active,
        wall_hist,
        wall_grains,
        wall_mask,
        wall_lo,
        chunk_lo,
        spill,
        box_w,
        box_h,
        periodic,
        math.sqrt(speed2) * dt,
        k_n,
        k_t,
        gt_ratio,
        mu,
        k_n_w,
        k_t_w,
        damp_w,
        mu_w,
        dt,
        spring_dt,
        chunk_overlap,
        chunk_overlap_grain,
        chunk_wall_force,
    )
    if cross_k.size:
        add_spills(cross_k, nbr_j, spill, force, torque)
    return max_ov


@njit(cache=True)
def advance(
    n_steps,
    kick_factor,
    time,
    ext_time,
    dt,
    max_overlap_allowed,
    # grain state and properties
    pos,
    vel,
    omega,
    vel_pred,
    omega_pred,
    force,
    torque,
    radius,
    inv_mass,
    inv_inertia,
    mass,
    inertia,
    buoyant_mass,
    ext_force,
    ext_drag,
    ext_rate,
    has_external,
    gx,
    gy,
    drag_rate,
    # list, chunks and their companions
    pos_build,
    half_skin,
    nbr_start,
    nbr_owner,
    nbr_j,
    hist,
    pair_damp,
    active,
    wall_hist,
    wall_grains,
    wall_mask,
    wall_lo,
    chunk_lo,
    spill,
    cross_k,
    # box and contact law
    box_w,
    box_h,
    periodic,
    k_n,
    k_t,
    gt_ratio,
    mu,
    k_n_w,
    k_t_w,
    damp_w,
    mu_w,
    # per-chunk outputs
    chunk_rebuild,
    chunk_bad_grain,
    chunk_bad_kind,
    chunk_speed2,
    chunk_overlap,
    chunk_overlap_grain,
    chunk_wall_force,
):
    """Take up to ``n_steps`` steps from ``time`` [s]; the first kicks by ``kick_factor``
    dt (1/2 after a closing half kick, 1 in a run of steps), later ones by dt.

    Returns ``(steps, time, stop, speed2)``: the steps taken, the time after them [s],
    why it stopped (``STOP_*``) and the last drift's largest squared predicted speed
    [m2/s2] (what the forces of a step stopped by ``STOP_REBUILD`` need). A step stopped
    by ``STOP_BAD_STATE`` or ``STOP_REBUILD`` is counted but its forces are not yet
    evaluated; ``STOP_OVERLAP`` stops after the forces of the step.
    """
    speed2 = 0.0
    for s in range(n_steps):
        factor = kick_factor if s == 0 else 1.0
        bad, rebuild, speed2 = kick_drift(
            pos,
            vel,
            omega,
            vel_pred,
            omega_pred,
            force,
            torque,
            inv_mass,
            inv_inertia,
            mass,
            inertia,
            buoyant_mass,
            ext_force,
            ext_drag,
            ext_rate,
            time + dt - ext_time,
            has_external,
            gx,
            gy,
            drag_rate,
            dt,
            factor,
            chunk_lo,
            pos_build,
            half_skin,
            box_w,
            box_h,
            periodic,
            chunk_rebuild,
            chunk_bad_grain,
            chunk_bad_kind,
            chunk_speed2,
        )
        time += dt
        if bad:
            return s + 1, time, STOP_BAD_STATE, speed2
        if rebuild:
            return s + 1, time, STOP_REBUILD, speed2
        max_ov = step_forces(
            speed2,
            dt,
            dt,
            pos,
            vel,
            omega,
            vel_pred,
            omega_pred,
            radius,
            inv_mass,
            force,
            torque,
            nbr_start,
            nbr_owner,
            nbr_j,
            hist,
            pair_damp,
            active,
            wall_hist,
            wall_grains,
            wall_mask,
            wall_lo,
            chunk_lo,
            spill,
            cross_k,
            box_w,
            box_h,
            periodic,
            k_n,
            k_t,
            gt_ratio,
            mu,
            k_n_w,
            k_t_w,
            damp_w,
            mu_w,
            chunk_overlap,
            chunk_overlap_grain,
            chunk_wall_force,
        )
        if max_ov > max_overlap_allowed:
            return s + 1, time, STOP_OVERLAP, speed2
    return n_steps, time, STOP_DONE, speed2
