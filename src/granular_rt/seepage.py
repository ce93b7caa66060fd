"""The seepage force's kernels (numba): per cell after a solve, and per grain.

The coupling (:mod:`granular_rt.coupling`) calls them; each is a pure function of arrays.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .fluid.deposition import cic_stencil
from .fluid.operators import gradient_at

__all__ = ["seepage_force", "seepage_grains", "force_densities", "max_speed2", "N_FIELDS"]


#: the columns of the per-cell fields the grains read (:func:`force_densities` fills them,
#: :func:`seepage_force` gathers them): one row per cell, so that a grain's four cells
#: touch four cache lines, not twelve
N_FIELDS = 5  # g_x, g_y, b, r_x, r_y


@njit(parallel=True, cache=True)
def seepage_force(
    pos,
    vel,
    diameter,
    inv_mass,
    nx,
    ny,
    dx,
    dy,
    periodic_x,
    fields,
    with_rate,
    out,
    out_drag,
    out_rate,
    chunk_lo,
):
    """:func:`seepage_grains` over the grains' chunks ``chunk_lo`` (the DEM's: one per
    thread) in parallel; each grain's force is its own, so the result is the same bit for
    bit whatever the chunks. Returns the fastest drag relaxation rate [1/s]."""
    n_chunks = chunk_lo.size - 1
    fastest = np.zeros(n_chunks)
    for c in prange(n_chunks):
        fastest[c] = seepage_grains(
            chunk_lo[c],
            chunk_lo[c + 1],
            pos,
            vel,
            diameter,
            inv_mass,
            nx,
            ny,
            dx,
            dy,
            periodic_x,
            fields,
            with_rate,
            out,
            out_drag,
            out_rate,
        )
    return fastest.max() if n_chunks else 0.0


@njit(cache=True, error_model="numpy")
def seepage_grains(
    lo,
    hi,
    pos,
    vel,
    diameter,
    inv_mass,
    nx,
    ny,
    dx,
    dy,
    periodic_x,
    fields,
    with_rate,
    out,
    out_drag,
    out_rate,
):
    """Seepage force and its linearised self-drag per grain (and the force's trend);
    returns the fastest drag relaxation rate max_i beta_i / m_i [1/s] (``inv_mass``: 1/m_i).

    ``fields`` (n_cells, 5), by column: g_c = grad(P)_c / (1 - Phi_c) [Pa/m] (x, y), b_c =
    mu Phi_c / (kappa_c (1 - Phi_c)) [Pa s/m2] and the rate r_c of g_c [Pa/m/s] (x, y).
    out_i = -V_i sum_c w_ic g_c + beta_i v_i and out_drag_i = beta_i = V_i sum_c w_ic b_c:
    the DEM then applies out_i - beta_i v_i, which equals the seepage force at the solve and
    follows the grain's own velocity changes until the next one. With ``with_rate`` also
    out_rate_i = -V_i sum_c w_ic r_c [N/s], the trend of the pressure part at the grain
    (otherwise zero). Grains lo..hi-1."""
    fastest = 0.0
    for i in range(lo, hi):
        d = diameter[i]
        v = math.pi * d * d * d / 6.0
        c00, c10, c01, c11, w00, w10, w01, w11 = cic_stencil(
            pos[i, 0], pos[i, 1], nx, ny, dx, dy, periodic_x
        )
        gx = (
            w00 * fields[c00, 0]
            + w10 * fields[c10, 0]
            + w01 * fields[c01, 0]
            + w11 * fields[c11, 0]
        )
        gy = (
            w00 * fields[c00, 1]
            + w10 * fields[c10, 1]
            + w01 * fields[c01, 1]
            + w11 * fields[c11, 1]
        )
        beta = v * (
            w00 * fields[c00, 2]
            + w10 * fields[c10, 2]
            + w01 * fields[c01, 2]
            + w11 * fields[c11, 2]
        )
        out[i, 0] = -v * gx + beta * vel[i, 0]
        out[i, 1] = -v * gy + beta * vel[i, 1]
        out_drag[i] = beta
        fastest = max(fastest, beta * inv_mass[i])
        if with_rate:
            out_rate[i, 0] = -v * (
                w00 * fields[c00, 3]
                + w10 * fields[c10, 3]
                + w01 * fields[c01, 3]
                + w11 * fields[c11, 3]
            )
            out_rate[i, 1] = -v * (
                w00 * fields[c00, 4]
                + w10 * fields[c10, 4]
                + w01 * fields[c01, 4]
                + w11 * fields[c11, 4]
            )
        else:
            out_rate[i, 0] = 0.0
            out_rate[i, 1] = 0.0
    return fastest


@njit(cache=True)
def max_speed2(vel):
    """The largest squared speed of (N, 2) velocities [m2/s2]."""
    m = 0.0
    for i in range(vel.shape[0]):
        m = max(m, vel[i, 0] * vel[i, 0] + vel[i, 1] * vel[i, 1])
    return m


@njit(cache=True)
def force_densities(
    pressure,
    nx,
    ny,
    dx,
    dy,
    periodic_x,
    porosity,
    conductivity,
    velocity,
    plate_drag,
    held_is_porosity,
    fields,
    dt_fluid,
    grain_volume,
    measure,
    trend,
    per_grain,
):
    """One pass over the cells after a solve, in place on ``fields`` (n_cells, 5; the
    columns of :func:`seepage_force`): the seepage force density g = grad P / (1 - Phi)
    (grad P cell-centred, :func:`~granular_rt.fluid.operators.gradient_at`) replaces the
    last solve's, and the self-drag density is (held / K) / (1 - Phi) (held: Phi for a gas,
    1 for a liquid). Between a Hele-Shaw cell's plates (``plate_drag`` c_p = 12 mu / b^2 > 0
    [Pa s/m2]; K the gap's kappa_e / mu) the grains take the share rho = kappa_e / kappa =
    1 - c_p K / Phi of the interphase drag, and the plates the rest: g = ((1 - Phi + Phi rho)
    grad P + Phi rho c_p u) / (1 - Phi) with u the cell's grain ``velocity``, and the self-drag
    density held rho / (K (1 - Phi)). With ``measure`` the RMS over the grains (over cells
    weighted by their grain volume; with ``per_grain`` false over the occupied cells alike)
    of g minus what the predictor expected (the last g, plus its rate times dt_fluid with
    ``trend``); with ``trend`` the new rate (g - last g) / dt_fluid (otherwise
    the rate is left as it is). Returns the RMS."""
    s = 0.0
    volume = 0.0
    for j in range(ny):
        for i in range(nx):
            c = j * nx + i
            solid = 1.0 - porosity[c]
            grad_x, grad_y = gradient_at(pressure, i, j, nx, ny, dx, dy, periodic_x)
            held = porosity[c] if held_is_porosity else 1.0
            if plate_drag > 0.0:
                phi = porosity[c]
                grains = max(1.0 - plate_drag * conductivity[c] / phi, 0.0)  # rho
                pressure_share = solid + phi * grains
                gx = (pressure_share * grad_x + phi * grains * plate_drag * velocity[c, 0]) / solid
                gy = (pressure_share * grad_y + phi * grains * plate_drag * velocity[c, 1]) / solid
                held *= grains
            else:
                gx = grad_x / solid
                gy = grad_y / solid
            px = fields[c, 0]
            py = fields[c, 1]
            if measure and grain_volume[c] > 0.0:
                ex = px + fields[c, 3] * dt_fluid if trend else px
                ey = py + fields[c, 4] * dt_fluid if trend else py
                a = gx - ex
                b = gy - ey
                w = grain_volume[c] if per_grain else 1.0
                s += w * (a * a + b * b)
                volume += w
            fields[c, 0] = gx
            fields[c, 1] = gy
            fields[c, 2] = (held / conductivity[c]) / solid
            if trend:
                fields[c, 3] = (gx - px) / dt_fluid
                fields[c, 4] = (gy - py) / dt_fluid
    return math.sqrt(s / volume) if volume > 0.0 else 0.0
