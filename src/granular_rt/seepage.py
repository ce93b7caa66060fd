"""The seepage force's kernels (numba): per cell after a solve, and per grain.

The coupling (:mod:`granular_rt.coupling`) calls them; each is a pure function of arrays.
"""

from __future__ import annotations

import math

from numba import njit

from .fluid.deposition import cic_stencil
from .fluid.operators import gradient_at

__all__ = ["seepage_force", "force_densities", "max_speed2"]


@njit(cache=True, error_model="numpy")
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
    force_per_volume,
    drag_per_volume,
    rate_per_volume,
    out,
    out_drag,
    out_rate,
):
    """Seepage force and its linearised self-drag per grain (and the force's trend);
    returns the fastest drag relaxation rate max_i beta_i / m_i [1/s] (``inv_mass``: 1/m_i).

    out_i = -V_i sum_c w_ic g_c + beta_i v_i and out_drag_i = beta_i = V_i sum_c w_ic b_c,
    with g_c = grad(P)_c / (1 - Phi_c) [Pa/m] ((n_cells, 2)) and b_c = mu Phi_c / (kappa_c
    (1 - Phi_c)) [Pa s/m2]: the DEM then applies out_i - beta_i v_i, which equals the seepage
    force at the solve and follows the grain's own velocity changes until the next one.
    With ``rate_per_volume`` (n_cells, 2) [Pa/m/s] not empty, also out_rate_i = -V_i sum_c
    w_ic r_c [N/s], the trend of the pressure part at the grain."""
    with_rate = rate_per_volume.shape[0] > 0
    fastest = 0.0
    for i in range(pos.shape[0]):
        d = diameter[i]
        v = math.pi * d * d * d / 6.0
        c00, c10, c01, c11, w00, w10, w01, w11 = cic_stencil(
            pos[i, 0], pos[i, 1], nx, ny, dx, dy, periodic_x
        )
        gx = (
            w00 * force_per_volume[c00, 0]
            + w10 * force_per_volume[c10, 0]
            + w01 * force_per_volume[c01, 0]
            + w11 * force_per_volume[c11, 0]
        )
        gy = (
            w00 * force_per_volume[c00, 1]
            + w10 * force_per_volume[c10, 1]
            + w01 * force_per_volume[c01, 1]
            + w11 * force_per_volume[c11, 1]
        )
        beta = v * (
            w00 * drag_per_volume[c00]
            + w10 * drag_per_volume[c10]
            + w01 * drag_per_volume[c01]
            + w11 * drag_per_volume[c11]
        )
        out[i, 0] = -v * gx + beta * vel[i, 0]
        out[i, 1] = -v * gy + beta * vel[i, 1]
        out_drag[i] = beta
        fastest = max(fastest, beta * inv_mass[i])
        if with_rate:
            out_rate[i, 0] = -v * (
                w00 * rate_per_volume[c00, 0]
                + w10 * rate_per_volume[c10, 0]
                + w01 * rate_per_volume[c01, 0]
                + w11 * rate_per_volume[c11, 0]
            )
            out_rate[i, 1] = -v * (
                w00 * rate_per_volume[c00, 1]
                + w10 * rate_per_volume[c10, 1]
                + w01 * rate_per_volume[c01, 1]
                + w11 * rate_per_volume[c11, 1]
            )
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
    held_is_porosity,
    new,
    drag,
    previous,
    rate,
    dt_fluid,
    grain_volume,
    measure,
    trend,
):
    """One pass over the cells after a solve: the seepage force density g = grad P / (1 -
    Phi) (``new``; grad P cell-centred, :func:`~granular_rt.fluid.operators.gradient_at`)
    and the self-drag density (held / K) / (1 - Phi) (``drag``; held: Phi for a gas, 1 for a
    liquid); with ``measure`` the RMS over occupied cells of g minus what the predictor
    expected (``previous``, plus ``rate`` dt_fluid with ``trend``); with ``trend`` the new
    rate (g - previous) / dt_fluid. ``previous`` becomes g. Returns the RMS."""
    s = 0.0
    n = 0
    for j in range(ny):
        for i in range(nx):
            c = j * nx + i
            solid = 1.0 - porosity[c]
            grad_x, grad_y = gradient_at(pressure, i, j, nx, ny, dx, dy, periodic_x)
            gx = grad_x / solid
            gy = grad_y / solid
            new[c, 0] = gx
            new[c, 1] = gy
            held = porosity[c] if held_is_porosity else 1.0
            drag[c] = (held / conductivity[c]) / solid
            px = previous[c, 0]
            py = previous[c, 1]
            if measure and grain_volume[c] > 0.0:
                ex = px + rate[c, 0] * dt_fluid if trend else px
                ey = py + rate[c, 1] * dt_fluid if trend else py
                a = gx - ex
                b = gy - ey
                s += a * a + b * b
                n += 1
            if trend:
                rate[c, 0] = (gx - px) / dt_fluid
                rate[c, 1] = (gy - py) / dt_fluid
            previous[c, 0] = gx
            previous[c, 1] = gy
    return math.sqrt(s / n) if n else 0.0
