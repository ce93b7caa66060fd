"""The coupled grains + fluid against known answers."""

import numpy as np
import pytest

from granular_rt.config import load_config
from granular_rt.coupling import FluidCoupling
from granular_rt.dem import DEM, Box, ContactLaw
from granular_rt.fluid import PressureGrid
from granular_rt.fluid.deposition import interpolate
from granular_rt.fluid.model import FluidModel
from granular_rt.model import coupling_from_config
from granular_rt.packing import prepare_pack

G = 9.81
LAW = ContactLaw.from_targets(
    k_n=10.0,
    restitution=0.5,
    friction=0.5,
    wall_restitution=0.5,
    wall_friction=0.5,
    tangential_stiffness_ratio=2 / 7,
)


def _dem(pos, d, rho_g, rho_f, box, dt):
    n = len(pos)
    return DEM(
        pos,
        np.zeros((n, 2)),
        np.zeros(n),
        np.full(n, d),
        grain_density=rho_g,
        fluid_density=rho_f,
        box=box,
        law=LAW,
        dt=dt,
        gravity=(0.0, -G),
        skin=0.3 * d,
        max_overlap=0.05 * d,
        threads=1,
    )


def test_closed_cell_conserves_gas_mass_and_grains():
    """A pack falling in air in a closed cell: sum(Phi P dA) is constant to 1e-10 relative at
    every solve, and no grain is lost, while the pressure really does change."""
    cfg = load_config(
        {
            "domain": {"width_d": 30, "height_d": 40, "pack_height_d": 15},
            "run": {"seed": 1},
            "numerics": {"threads": 1},
        }
    )
    dem, _ = prepare_pack(cfg)
    n0 = dem.n_grains
    coupling = coupling_from_config(cfg, dem)
    m0 = coupling.solver.mass()
    worst = 0.0
    spread = []
    while dem.time < 0.03:
        coupling.advance(500)
        worst = max(worst, abs(coupling.solver.mass() - m0) / m0)
        p = coupling.solver.pressure
        spread.append(p.max() - p.min())
        assert dem.n_grains == n0
        assert np.isfinite(dem.pos).all()
    assert worst < 1e-10
    assert coupling.n_solves > 100
    assert max(spread) > 1.0  # [Pa]: the grains did drive a pressure field
    assert len(np.unique(dem.grain_id)) == n0


@pytest.mark.parametrize("cell_d", [2.0, 4.0])
def test_single_grain_settles_at_closure_terminal_velocity(cell_d):
    """One glass grain in water: at steady state its velocity relative to the local Darcy
    fluid velocity (interpolated with the deposition weights) is the Stokes velocity the
    carman_kozeny_stokes closure gives an isolated grain, within 2 %.

    The grain itself falls faster, by the fluid it drags along in its own cells (a property
    of the Darcy-scale model, documented in docs/fluid.md); that ratio is checked to stay
    in its measured band so that a change of it is seen.
    """
    d, rho_g, rho_f, mu = 140e-6, 2500.0, 1000.0, 1e-3
    width = height = 80 * d
    box = Box(width, height)
    dem = _dem(np.array([[0.5 * width + 0.3 * d, 0.9 * height]]), d, rho_g, rho_f, box, dt=5e-6)
    grid = PressureGrid.for_box(width, height, cell_d * d)
    model = FluidModel(viscosity=mu, compressible=False, grain_diameter=d)
    coupling = FluidCoupling(dem, model, grid)
    u_stokes = (rho_g - rho_f) * G * d * d / (18 * mu)
    tau = rho_g * d * d / (18 * mu)  # Stokes relaxation time [s]
    coupling.advance_to(25 * tau)
    # the speed varies a little as the grain crosses cells (the porosity of its cells
    # changes): average the force balance over three cell crossings; the closure's drag is
    # linear in the slip, so the mean slip is the Stokes velocity up to the mean acceleration
    v_start, t_start = dem.vel[0, 1], dem.time
    slips, speeds = [], []
    while dem.time < t_start + 3 * grid.dy / abs(v_start):
        coupling.advance(20)
        # advance() ends with a solve: positions, fields and forces are all at this time
        slip = interpolate(grid, coupling.fluid_velocity() - coupling.velocity, dem.pos)[0]
        slips.append(slip[1])
        speeds.append(-dem.vel[0, 1])
    mean_accel = (dem.vel[0, 1] - v_start) / (dem.time - t_start)
    assert abs(mean_accel) < 1e-3 * G  # terminal: no net acceleration over the window
    assert np.mean(slips) == pytest.approx(u_stokes, rel=0.02)
    assert np.ptp(speeds) < 0.05 * np.mean(speeds)
    assert 2.5 < np.mean(speeds) / u_stokes < 5.0  # measured 3.96 (2 d cells), 2.99 (4 d)


def _suspension_layer(d, cell, nx, ny, rows, y0):
    """A square lattice spaced cell/2 (uniform deposit away from its edges)."""
    a = cell / 2
    xs = (np.arange(2 * nx) + 0.25) * a
    ys = (np.arange(rows) + 0.25) * a + y0
    x, y = np.meshgrid(xs, ys)
    return np.c_[x.ravel(), y.ravel()]


@pytest.mark.parametrize("fluid", ["water", "air"])
def test_hindered_settling_velocity(fluid):
    """A uniform suspension in a periodic column settles at
    u = kappa(Phi) (1 - Phi) (rho_g - rho_f) g / mu within 3 %.

    The suspension fills the column from the floor up to clear fluid on top, a stable
    interface (a suspension layer over clear fluid would be the granular Rayleigh-Taylor
    instability itself: its fingers speed the layer up within tens of relaxation times)."""
    if fluid == "water":
        d, rho_g, rho_f, mu, compressible, dt = 140e-6, 2500.0, 1000.0, 1e-3, False, 2e-6
    else:
        d, rho_g, rho_f, mu, compressible, dt = 80e-6, 1050.0, 1.2, 1.8e-5, True, 5e-6
    cell = 2.4 * d  # lattice spacing 1.2 d: Phi = 0.655, no contacts
    nx, ny, rows = 6, 60, 100
    box = Box(nx * cell, ny * cell, periodic_x=True)
    pos = _suspension_layer(d, cell, nx, ny, rows, y0=0.5 * cell)
    dem = _dem(pos, d, rho_g, rho_f, box, dt)
    grid = PressureGrid.for_box(box.width, box.height, cell, periodic_x=True)
    model = FluidModel(viscosity=mu, compressible=compressible, grain_diameter=d)
    coupling = FluidCoupling(dem, model, grid, max_travel=0.05)
    row = dem.grain_id // (2 * nx)
    phi = float(coupling.porosity.reshape(ny, nx)[25, 0])
    kappa = float(model.permeability(phi))
    tau = rho_g * kappa * (1 - phi) / (mu * phi)  # drag relaxation time
    u_expected = kappa * (1 - phi) * (rho_g - rho_f) * G / mu
    coupling.advance_to(6 * tau)
    middle = (row >= 40) & (row < 60)
    u = -dem.vel[middle, 1].mean()
    assert u == pytest.approx(u_expected, rel=0.03)
    assert dem.vel[middle, 1].std() < 0.01 * u  # the middle of the layer moves as a block
    if compressible:
        p = coupling.solver.pressure
        assert (p.max() - p.min()) / model.p_initial < 1e-3  # small overpressure
