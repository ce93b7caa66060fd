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
from .plates import plate_forces, plate_load

__all__ = [
    "advance",
    "drift",
    "step_forces",
    "sweep_due",
    "STOP_DONE",
    "STOP_BAD_STATE",
    "STOP_REBUILD",
    "STOP_OVERLAP",
]

STOP_DONE = 0  # all steps taken
STOP_BAD_STATE = 1  # a grain is non-finite or outside the box (after the drift)
STOP_REBUILD = 2  # the list needs a rebuild (after the drift, before the forces)
STOP_OVERLAP = 3  # an overlap above the guard (after the forces)
#: steps between two takes of the grains' mean velocity (the common velocity u of
#: :func:`drift`): a pass over the grains every 16 steps costs ~1/16 of one, and u then
#: lags the mean by at most 16 steps of its acceleration (16 g dt ~ 1e-3 m/s at dt 6 us)
COMMON_VELOCITY_STEPS = 16


@njit(cache=True)
def drift(b, ext_elapsed, dt, kick_factor):
    """Kick, drift and body forces of one step (:func:`granular_rt.dem.integrate.kick_drift`)
    on the bundles ``b``; returns (a grain is bad, a rebuild is due, the largest squared
    predicted speed about the common velocity [m2/s2]) and adds the bound on the step's
    displacement to the travel since the last sweep of the pairs within reach
    (``verlet_list.sweep[1]``).

    The common drift c = ``drift_ref[:2]`` [m] (zero at a build) advances by dt times the
    common velocity u = ``drift_ref[2:4]`` [m/s], the grains' mean drift velocity, taken
    again every ``COMMON_VELOCITY_STEPS`` steps (``drift_ref[4]`` counts them; a serial pass,
    so u does not depend on the thread count): any c and u give valid bounds, and the
    closer they follow the grains the fewer rebuilds and sweeps a pack moving as a whole
    needs."""
    nl, g = b.verlet_list, b.grains
    ref = nl.drift_ref
    ref[0] += dt * ref[2]
    ref[1] += dt * ref[3]
    bad, rebuild, speed2, drift2 = kick_drift(
        g, b.body, nl, b.cell, b.out, ext_elapsed, dt, kick_factor
    )
    ref[4] += 1.0
    if ref[4] >= COMMON_VELOCITY_STEPS or dt == 0.0:
        mean_velocity(g.vel, ref)
    nl.sweep[1] += math.sqrt(drift2) * dt
    return bad, rebuild, speed2


@njit(cache=True)
def mean_velocity(vel, ref):
    """Set ``ref[2:4]`` to the mean of ``vel`` (N, 2) [m/s] (zero for no grains) and
    ``ref[4]``, the steps since, to zero."""
    sx = 0.0
    sy = 0.0
    n = vel.shape[0]
    for i in range(n):
        sx += vel[i, 0]
        sy += vel[i, 1]
    ref[2] = sx / n if n else 0.0
    ref[3] = sy / n if n else 0.0
    ref[4] = 0.0


@njit(cache=True)
def sweep_due(nl, reach):
    """Whether the pairs kept within reach must be swept again before this step's forces:
    a pair left out at the last sweep was farther apart than r_i + r_j + R (R =
    ``nl.sweep[0]``), and has closed by at most twice the largest travel T since
    (``nl.sweep[1]``), so none can be within r_i + r_j + ``reach`` while 2 T + reach <= R.
    Then the kept pairs are a superset of the pairs within reach, and the contact law
    treats the extra ones as a sweep would (apart beyond the dashpot's band: no force,
    history cleared). Also due after a list rebuild or a state set from outside
    (``nl.sweep[2]``)."""
    return nl.sweep[2] != 0.0 or 2.0 * nl.sweep[1] + reach > nl.sweep[0]


@njit(cache=True)
def step_forces(speed2, dt, spring_dt, b):
    """The contact and wall forces of a step (:func:`granular_rt.dem.forces.compute_forces`)
    with the reactions of chunk-crossing pairs added, and the plates' friction where it acts
    (:mod:`granular_rt.dem.plates`); springs advance by v_t spring_dt [s]. Raises
    ``out.peaks`` to this step's largest overlap [m] and closing speeds [m/s].
    ``speed2`` [m2/s2] bounds the grains' squared predicted speed about some common
    velocity u: |v_n| dt / 2 <= (|v_i - u| + |v_j - u|) dt / 2 <= max |v - u| dt, so pairs
    within that reach may feel the step-weighted dashpot. Returns the largest overlap [m]."""
    g, nl, out = b.grains, b.verlet_list, b.out
    reach = math.sqrt(speed2) * dt
    sweep = sweep_due(nl, reach)
    if sweep:  # keep the pairs within reach + margin until the next sweep
        nl.sweep[0] = reach + nl.sweep_margin
        nl.sweep[1] = 0.0
        nl.sweep[2] = 0.0
        nl.sweep[3] += 1.0
    max_ov = compute_forces(g, nl, b.law, b.cell, out, sweep, reach, dt, spring_dt)
    out.peaks[0] = max(out.peaks[0], max_ov)
    for c in range(out.onset.shape[0]):
        out.peaks[1] = max(out.peaks[1], out.onset[c, 0])
        out.peaks[2] = max(out.peaks[2], out.onset[c, 1])
    if nl.cross_k.size:
        add_spills(nl.cross_k, nl.nbr_j, nl.spill, g.force, g.torque)
    if b.plates.enabled:
        plate_load(g, nl, b.law, b.cell, b.plates)
        plate_forces(g, b.law, b.plates, spring_dt)
    return max_ov


@njit(cache=True)
def advance(n_steps, kick_factor, time, dt, max_overlap_allowed, b):
    """Take up to ``n_steps`` steps from ``time`` [s]; the first kicks by ``kick_factor``
    dt (1/2 after a closing half kick, 1 in a run of steps), later ones by dt. ``b``: the
    grains, body forces, Verlet list, contact law, cell, per-chunk outputs and plates
    (:func:`granular_rt.dem.bundles.of`).

    Returns ``(steps, time, stop, speed2)``: the steps taken, the time after them [s],
    why it stopped (``STOP_*``) and the last drift's largest squared predicted speed about
    the common velocity [m2/s2] (what the forces of a step stopped by ``STOP_REBUILD``
    need, :func:`drift`). A step stopped
    by ``STOP_BAD_STATE`` or ``STOP_REBUILD`` is counted but its forces are not yet
    evaluated; ``STOP_OVERLAP`` stops after the forces of the step.
    """
    speed2 = 0.0
    for s in range(n_steps):
        factor = kick_factor if s == 0 else 1.0
        bad, rebuild, speed2 = drift(b, time + dt - b.body.external_time, dt, factor)
        time += dt
        if bad:
            return s + 1, time, STOP_BAD_STATE, speed2
        if rebuild:
            return s + 1, time, STOP_REBUILD, speed2
        max_ov = step_forces(speed2, dt, dt, b)
        if max_ov > max_overlap_allowed:
            return s + 1, time, STOP_OVERLAP, speed2
    return n_steps, time, STOP_DONE, speed2
