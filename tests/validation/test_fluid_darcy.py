"""Incompressible solver: Darcy flow through fixed beds, a manufactured solution with a 1e4
permeability contrast, and the discrete divergence of the total flux."""

import numpy as np
import pytest

from granular_rt.coupling import FluidModel
from granular_rt.fluid import (
    CompressibleSolver,
    IncompressibleSolver,
    PressureGrid,
    deposit,
)
from granular_rt.fluid.closures import carman_kozeny
from granular_rt.fluid.operators import DirichletFaces  # (imposed pressures: tests only)

MU = 1e-3  # [Pa s]
D = 140e-6  # [m]


def _bed(nx, ny, cell=2 * D):
    return PressureGrid(nx, ny, cell, cell)


def test_uniform_bed_carries_carman_kozeny_flux():
    """Flux through a uniform bed = kappa_CK dP / (mu L), in every face row (to 1e-8)."""
    grid = _bed(12, 40)
    phi = 0.36
    kappa = float(carman_kozeny(phi, D))
    dp = 250.0
    solver = IncompressibleSolver(grid, dirichlet=DirichletFaces.on_walls(grid, bottom=dp, top=0.0))
    solver.solve(np.full(grid.n_cells, kappa / MU), np.zeros((grid.n_cells, 2)))
    flux = solver.face_flux()[grid.face_axis == 1].reshape(grid.ny - 1, grid.nx)
    expected = kappa * dp / (MU * grid.height) * grid.dx  # per face (width dx)
    np.testing.assert_allclose(flux, expected, rtol=1e-7)
    # the pressure is linear between the imposed faces
    p = solver.pressure.reshape(grid.ny, grid.nx)[:, 0]
    np.testing.assert_allclose(p, dp * (1 - grid.y / grid.height), rtol=1e-7, atol=1e-8 * dp)


def test_grain_bed_carries_carman_kozeny_flux():
    """A bed of real grains (a square lattice spaced Delta/2, deposited on the grid) gives
    the Carman-Kozeny flux of its deposited porosity within 1 %."""
    cell = 3 * D
    grid = PressureGrid(8, 24, cell, cell, periodic_x=True)
    a = cell / 2
    xs = (np.arange(2 * grid.nx) + 0.25) * a
    ys = (np.arange(2 * grid.ny) + 0.25) * a
    x, y = np.meshgrid(xs, ys)
    pos = np.c_[x.ravel(), y.ravel()]
    dep = deposit(grid, pos, np.zeros_like(pos), np.full(len(pos), D))
    model = FluidModel(viscosity=MU, compressible=False, grain_diameter=D, closure="carman_kozeny")
    phi = model.porosity(dep.area_fraction)
    inner = phi.reshape(grid.ny, grid.nx)[1:-1]
    assert np.ptp(inner) < 1e-12  # uniform away from the bottom and top walls
    dp = 100.0
    solver = IncompressibleSolver(grid, dirichlet=DirichletFaces.on_walls(grid, bottom=dp, top=0.0))
    solver.solve(model.permeability(phi) / MU, np.zeros((grid.n_cells, 2)))
    q = solver.boundary_outflow()[: grid.nx].sum() / grid.width  # through the bottom [m/s]
    expected = -float(carman_kozeny(inner[0, 0], D)) * dp / (MU * grid.height)
    assert q == pytest.approx(expected, rel=0.01)


def test_layered_beds_in_series_and_parallel():
    """Layers across the flow add resistances (harmonic mean), layers along it add fluxes:
    the face harmonic mean makes both exact."""
    grid = _bed(10, 30)
    rng = np.random.default_rng(3)
    dp = 10.0
    bc = DirichletFaces.on_walls(grid, bottom=dp, top=0.0)
    zero_u = np.zeros((grid.n_cells, 2))
    rows = 10.0 ** rng.uniform(-13, -9, grid.ny) / MU  # contrast up to 1e4
    series = IncompressibleSolver(grid, rtol=1e-12, dirichlet=bc)
    series.solve(np.repeat(rows, grid.nx), zero_u)
    q = -series.boundary_outflow()[: grid.nx].sum() / grid.width
    assert q == pytest.approx(dp / (grid.dy * np.sum(1.0 / rows)), rel=1e-7)
    cols = 10.0 ** rng.uniform(-13, -9, grid.nx) / MU
    parallel = IncompressibleSolver(grid, rtol=1e-12, dirichlet=bc)
    parallel.solve(np.tile(cols, grid.ny), zero_u)
    q = -parallel.boundary_outflow()[: grid.nx] / grid.dx
    np.testing.assert_allclose(q, cols * dp / grid.height, rtol=1e-7)


def test_compressible_steady_flow_follows_p_squared_law():
    """Steady gas flow through a uniform bed: the mass flux is kappa (P1^2 - P2^2)/(2 mu L),
    i.e. the volume flux at pressure P is that divided by P (within 0.5 %)."""
    grid = PressureGrid(40, 1, 2 * D, 2 * D)
    phi, kappa, mu = 0.36, 1.2e-11, 1.8e-5
    p1, p2 = 1.3e5, 1.0e5
    solver = CompressibleSolver(
        grid,
        np.full(grid.n_cells, phi),
        p2,
        rtol=1e-12,
        dirichlet=DirichletFaces.on_walls(grid, left=p1, right=p2),
    )
    t_diff = grid.width**2 * mu * phi / (kappa * p2)
    for _ in range(400):
        solver.step(
            0.01 * t_diff,
            np.full(grid.n_cells, phi),
            np.full(grid.n_cells, kappa / mu),
            np.zeros((grid.n_cells, 2)),
        )
    p = solver.pressure
    np.testing.assert_allclose(p, np.sqrt(p1**2 - (p1**2 - p2**2) * grid.x / grid.width), rtol=5e-3)
    # mass flux between the two middle cells
    i = grid.nx // 2
    mass_flux = kappa / mu * 0.5 * (p[i - 1] + p[i]) * (p[i - 1] - p[i]) / grid.dx
    assert mass_flux == pytest.approx(kappa * (p1**2 - p2**2) / (2 * mu * grid.width), rel=5e-3)


def _manufactured(n):
    """div(K grad P) = f on the unit square, zero flux on the walls, K = 10^(2 + 2 tanh)."""
    grid = PressureGrid(n, n, 1.0 / n, 1.0 / n)
    x, y = np.meshgrid(grid.x, grid.y)
    w = 0.1
    k = 10.0 ** (2.0 + 2.0 * np.tanh((y - 0.5) / w))  # from ~1 to ~1e4
    dk_dy = k * np.log(10.0) * 2.0 / w / np.cosh((y - 0.5) / w) ** 2
    p = np.cos(np.pi * x) * np.cos(np.pi * y)
    # div(K grad P) = K lap P + dK/dy dP/dy
    f = k * (-2 * np.pi**2 * p) + dk_dy * (-np.pi * np.cos(np.pi * x) * np.sin(np.pi * y))
    solver = IncompressibleSolver(grid, rtol=1e-10)
    # div(K grad P) = div u - source with u = 0  ->  source = -f
    solver.solve(k.ravel(), np.zeros((grid.n_cells, 2)), source=-f.ravel())
    num = solver.pressure.reshape(n, n)
    exact = p - p.mean()
    return np.sqrt(np.mean((num - exact) ** 2)), np.abs(num - exact).max(), k.max() / k.min()


def test_manufactured_solution_converges_at_second_order():
    results = [_manufactured(n) for n in (32, 64, 128)]
    l2 = np.array([r[0] for r in results])
    linf = np.array([r[1] for r in results])
    assert results[-1][2] > 0.9e4  # the permeability contrast really is ~1e4
    assert np.all(np.log2(l2[:-1] / l2[1:]) > 1.8), l2
    assert np.all(np.log2(linf[:-1] / linf[1:]) > 1.7), linf


def test_total_flux_divergence_vanishes_in_every_cell():
    """Random moving grains over a clear gap: the net outflow of the total volume flux
    (1 - Phi) u + Phi v of every cell is zero to the solver tolerance."""
    rng = np.random.default_rng(7)
    grid = PressureGrid(30, 40, 2 * D, 2 * D)
    n = 3000
    pos = np.c_[rng.uniform(0, grid.width, n), rng.uniform(0.4, 1.0, n) * grid.height]
    vel = rng.normal(0.0, 0.05, (n, 2))
    dep = deposit(grid, pos, vel, np.full(n, D))
    model = FluidModel(viscosity=MU, compressible=False, grain_diameter=D)
    phi = model.porosity(dep.area_fraction)
    solver = IncompressibleSolver(grid, rtol=1e-8)
    solver.solve(model.permeability(phi) / MU, dep.velocity)
    residual = np.abs(solver.flux_divergence())
    scale = solver.residual_scale()
    assert scale > 0
    assert residual.max() <= 1e-8 * scale * 1.01
    # the Darcy fluid velocity closes the books: (1-Phi) u + Phi v = u - K grad P on faces
    assert np.abs(solver.face_flux()).max() > 1e3 * residual.max()
