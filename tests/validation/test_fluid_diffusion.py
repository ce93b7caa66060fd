"""Compressible solver against linear diffusion.

A fixed uniform bed (porosity Phi, permeability kappa) fills a closed column; at t = 0 the
pressure on its left face steps from P0 to P0 + dp. For dp << P0 the gas obeys the linear
diffusion equation Phi dP/dt = (P0 kappa / mu) d2P/dx2, whose solution with a fixed value at
x = 0 and no flux at x = L is the Fourier series below.
"""

import numpy as np
import pytest

from granular_rt.fluid import CompressibleSolver, PressureGrid
from granular_rt.fluid.operators import DirichletFaces  # (imposed pressures: tests only)

L = 0.02  # column length [m]
PHI = 0.36
KAPPA = 1.2e-11  # Carman-Kozeny at Phi = 0.36, d = 140 um [m2]
MU = 1.8e-5  # air [Pa s]
P0 = 101325.0
K = KAPPA / MU
D = K * P0 / PHI  # diffusivity [m2/s]
T_DIFF = L * L / D  # diffusion time [s]


def step_response(x, t, dp, n_terms=2000):
    """P - P0 for the step dp at x = 0, no flux at x = L, uniform initial pressure."""
    n = np.arange(n_terms)[:, None]
    m = (2 * n + 1) * np.pi / (2 * L)
    series = (4 / ((2 * n + 1) * np.pi) * np.sin(m * x) * np.exp(-m * m * D * t)).sum(axis=0)
    return dp * (1.0 - series)


def run_column(n_cells, dt, t_start, t_end, dp, *, exact_start=True, record=()):
    grid = PressureGrid(n_cells, 1, L / n_cells, L / n_cells)
    solver = CompressibleSolver(
        grid,
        np.full(n_cells, PHI),
        P0,
        rtol=1e-12,
        dirichlet=DirichletFaces.on_walls(grid, left=P0 + dp),
    )
    if exact_start:
        solver.pressure = P0 + step_response(grid.x, t_start, dp)
    n_steps = int(round((t_end - t_start) / dt))
    history = {}
    for k in range(1, n_steps + 1):
        solver.step(dt, np.full(n_cells, PHI), np.full(n_cells, K), np.zeros((n_cells, 2)))
        t = t_start + k * dt
        for tr in record:
            if abs(t - tr) < 0.5 * dt:
                history[tr] = solver.pressure - P0
    return grid, solver.pressure - P0, history


def test_step_history_matches_fourier_series():
    """From the true step (t = 0, uniform P0 inside): every recorded profile within 1 % of dp."""
    dp = 1e-3 * P0  # a small step: the nonlinearity P kappa/mu is then a 1e-3 effect
    times = [0.005 * T_DIFF, 0.02 * T_DIFF, 0.05 * T_DIFF, 0.1 * T_DIFF, 0.3 * T_DIFF]
    # D dt / Delta^2 = 2. Crank-Nicolson is not L-stable: with 5 (dt = 5e-4 T) the step rings
    # near the wall at first (4.5 % at 0.005 T, measured) and is gone by 0.02 T (7e-5).
    dt = 0.0002 * T_DIFF
    grid, _, hist = run_column(100, dt, 0.0, times[-1], dp, exact_start=False, record=times)
    errors = [np.abs(hist[t] - step_response(grid.x, t, dp)).max() / dp for t in times]
    assert max(errors) < 0.01, errors
    # and the history at a point mid-column (the pressure signal arriving)
    mid = grid.nx // 2
    seen = np.array([hist[t][mid] for t in times])
    want = step_response(grid.x[mid : mid + 1], np.array(times), dp)
    np.testing.assert_allclose(seen, want, atol=0.01 * dp)


def _errors_vs(ns, dts, dp):
    t0, t1 = 0.02 * T_DIFF, 0.12 * T_DIFF
    out = []
    for n, dt in zip(ns, dts, strict=True):
        grid, p, _ = run_column(n, dt, t0, t1, dp)
        out.append(np.abs(p - step_response(grid.x, t1, dp)).max() / dp)
    return np.array(out)


@pytest.mark.parametrize("axis", ["space", "time"])
def test_second_order_convergence(axis):
    """Smooth start (the exact profile at t0): the error falls by 4 per halving of Delta (at
    a time step small enough not to matter) and of dt (on a fine grid)."""
    dp = 1e-7 * P0  # linear regime: the nonlinearity (1e-7) stays below the errors measured
    if axis == "space":
        errs = _errors_vs([16, 32, 64], [2e-4 * T_DIFF] * 3, dp)
    else:
        errs = _errors_vs([512] * 3, [0.01 * T_DIFF, 0.005 * T_DIFF, 0.0025 * T_DIFF], dp)
    orders = np.log2(errs[:-1] / errs[1:])
    assert np.all(orders > 1.8), (errs, orders)
