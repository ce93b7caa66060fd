"""The pore fluid between the plates of a Hele-Shaw cell against analytic answers: Poiseuille
flow through a clear gap (b^2 / 12), the plates holding back the flux the grains carry, the
drag on a grain in the gap's flow, and the closed cell's gas mass."""

import numpy as np
import pytest

from granular_rt.config import ConfigError, load_config
from granular_rt.coupling import FluidCoupling
from granular_rt.dem import Box
from granular_rt.fluid import CompressibleSolver, IncompressibleSolver, PressureGrid
from granular_rt.fluid.closures import GAP_FLOW_PHI_MAX, porosity_from_area_fraction
from granular_rt.fluid.model import FluidModel
from granular_rt.fluid.operators import DirichletFaces  # (imposed pressures: tests only)
from granular_rt.model import coupling_from_config, fluid_from_config
from granular_rt.packing import prepare_pack

from ..conftest import make_dem, make_law

MU = 1e-3  # [Pa s]
D = 140e-6  # [m]
GAP = 7.0 * D  # [m]: 1 mm plates' gap at 140 um


def _model(compressible=False, mu=MU, **kw):
    return FluidModel(
        viscosity=mu,
        compressible=compressible,
        grain_diameter=D,
        phi_max=GAP_FLOW_PHI_MAX,
        gap=GAP,
        **kw,
    )


def _glass_grain(pos, box, dt):
    """One glass grain (diameter D) in water at ``pos`` [m], at rest."""
    return make_dem(
        [pos],
        law=make_law(k_n=10.0),
        dt=dt,
        box=box,
        gravity=(0.0, -9.81),
        diameter=D,
        grain_density=2500.0,
        fluid_density=1000.0,
        skin=0.3 * D,
        max_overlap=0.05 * D,
    )


def test_clear_gap_carries_poiseuille_flux():
    """A clear gap between walls held at two pressures carries b^2 dP / (12 mu L): to 1e-7
    (what the porosity cap leaves of the grains' resistance, 1.5e-9 (b/d)^2 = 7e-8)."""
    grid = PressureGrid(12, 40, 2 * D, 2 * D)
    model = _model()
    phi, conductivity = model.porosity_and_conductivity(np.zeros(grid.n_cells))
    dp = 3.0
    solver = IncompressibleSolver(
        grid,
        rtol=1e-12,
        dirichlet=DirichletFaces.on_walls(grid, bottom=dp, top=0.0),
        plate_drag=model.plate_drag,
    )
    solver.solve(conductivity, np.zeros((grid.n_cells, 2)))
    flux = solver.face_flux()[grid.face_axis == 1].reshape(grid.ny - 1, grid.nx)
    expected = GAP**2 / 12 * dp / (MU * grid.height) * grid.dx  # per face (width dx)
    np.testing.assert_allclose(flux, expected, rtol=1e-7)
    # without the plates the same clear cell is limited only by the 2D cap's Stokes drag
    no_plates = FluidModel(viscosity=MU, compressible=False, grain_diameter=D)
    assert no_plates.porosity_and_conductivity(np.zeros(1))[1][0] > 1.3 * conductivity[0]


def test_clear_gap_gas_follows_the_p_squared_law():
    """Steady gas flow through a clear gap: the profile is P^2 linear (to 0.5 %, the scheme's
    steady error on 40 cells) and the mass flux b^2 (P1^2 - P2^2) / (24 mu L) (to 1e-5;
    measured 7e-8 after four diffusion times)."""
    mu = 1.8e-5
    grid = PressureGrid(40, 1, 2 * D, 2 * D)
    model = _model(compressible=True, mu=mu)
    phi, conductivity = model.porosity_and_conductivity(np.zeros(grid.n_cells))
    p1, p2 = 1.3e5, 1.0e5
    solver = CompressibleSolver(
        grid,
        phi,
        p2,
        rtol=1e-12,
        dirichlet=DirichletFaces.on_walls(grid, left=p1, right=p2),
        plate_drag=model.plate_drag,
    )
    t_diff = grid.width**2 * mu * 12 / (GAP**2 * p2)
    for _ in range(400):
        solver.step(0.01 * t_diff, phi, conductivity, np.zeros((grid.n_cells, 2)))
    p = solver.pressure
    np.testing.assert_allclose(p, np.sqrt(p1**2 - (p1**2 - p2**2) * grid.x / grid.width), rtol=5e-3)
    i = grid.nx // 2
    mass_flux = conductivity[i] * 0.5 * (p[i - 1] + p[i]) * (p[i - 1] - p[i]) / grid.dx
    assert mass_flux == pytest.approx(GAP**2 * (p1**2 - p2**2) / (24 * mu * grid.width), rel=1e-5)


def test_the_plates_hold_back_the_flux_the_grains_carry():
    """A layer of grains moving down at u in a closed column: the total flux u + w is zero,
    with w = -K (grad P + c_p u), so grad P = (1 / K - c_p) u inside it (to 1e-8), against
    u / K without the plates; every cell's net outflow vanishes to the solver tolerance."""
    grid = PressureGrid(6, 60, 2 * D, 2 * D)
    model = _model()
    s2 = np.zeros((grid.ny, grid.nx))
    s2[20:40] = 0.4  # Phi = 0.78: the plates' share c_p K = 0.9 %
    phi, conductivity = model.porosity_and_conductivity(s2.ravel())
    u = -2e-3  # [m/s]
    velocity = np.zeros((grid.n_cells, 2))
    velocity[(s2 > 0).ravel(), 1] = u
    solver = IncompressibleSolver(grid, rtol=1e-10, plate_drag=model.plate_drag)
    solver.solve(conductivity, velocity)
    column = solver.pressure.reshape(grid.ny, grid.nx)[:, 0]
    k = conductivity.reshape(grid.ny, grid.nx)[30, 0]
    grad = np.diff(column)[22:37] / grid.dy
    np.testing.assert_allclose(grad, (1 / k - model.plate_drag) * u, rtol=1e-8)
    share = model.plate_drag * k
    assert 5e-3 < share < 2e-2  # the effect tested is ~1e6 times the tolerance
    assert np.abs(solver.flux_divergence()).max() <= 1e-10 * solver.residual_scale() * 1.01
    # the clear cells around the layer carry no flow: the pressure is flat there
    assert np.ptp(column[:18]) < 1e-9 * np.ptp(column)


def test_a_grain_in_the_gap_feels_the_stokes_drag_of_its_mean_flow():
    """A grain at rest in a clear gap's Poiseuille flow (mean speed b^2 |grad P| / (12 mu))
    feels the pressure force plus the Stokes drag of that speed, V |grad P| (1 + 1.5 (b/d)^2)
    (= 74.5 V |grad P|), within 1 % (the model's correction, 1.5 (b/d)^2 s3 / (1 - s3) with
    the grain's solid fraction s3 ~ 7e-5 in its cells, is 0.5 %)."""
    cell = 20 * D
    grid = PressureGrid(5, 8, cell, cell)
    # a cell corner: the grain spreads over four cells
    dem = _glass_grain((2.5 * cell, 4.0 * cell), Box(grid.width, grid.height), dt=1e-6)
    model = _model()
    dp = 2.0
    solver = IncompressibleSolver(
        grid,
        rtol=1e-12,
        dirichlet=DirichletFaces.on_walls(grid, bottom=dp, top=0.0),
        plate_drag=model.plate_drag,
    )
    coupling = FluidCoupling(dem, model, grid, interval=1, solver=solver)
    coupling.solver.solve(coupling._conductivity_now, coupling.velocity)
    coupling._apply_seepage_force()
    volume = np.pi * D**3 / 6
    grad = dp / grid.height
    expected = volume * grad * (1 + 1.5 * (GAP / D) ** 2)  # upwards
    assert dem.external_force[0, 1] == pytest.approx(expected, rel=0.01)
    assert abs(dem.external_force[0, 0]) < 1e-6 * expected


@pytest.mark.parametrize("cell_d, band", [(2.0, (1.5, 2.0)), (4.0, (1.0, 1.2))])
def test_a_grain_settling_in_the_gap_drags_less_fluid_along(cell_d, band):
    """One glass grain settling in water between plates 7 d apart: the plates hold back the
    fluid its cells would carry along, so it falls at 1.1-1.7 times the Stokes velocity
    (measured 1.73 with cells of 2 d, 1.10 with 4 d) where the 2D cell's grain falls at
    3.9 and 3.0 times it (test_coupling); the band is checked so that a change is seen."""
    d, rho_g, rho_f = D, 2500.0, 1000.0
    width = height = 80 * d
    dem = _glass_grain((0.5 * width + 0.3 * d, 0.9 * height), Box(width, height), dt=5e-6)
    grid = PressureGrid.for_box(width, height, cell_d * d)
    coupling = FluidCoupling(dem, _model(), grid)
    u_stokes = (rho_g - rho_f) * 9.81 * d * d / (18 * MU)
    tau = rho_g * d * d / (18 * MU)  # Stokes relaxation time [s]
    coupling.advance_to(25 * tau)
    v_start, t_start = dem.vel[0, 1], dem.time
    speeds = []
    while dem.time < t_start + 3 * grid.dy / abs(v_start):  # three cell crossings
        coupling.advance(20)
        speeds.append(-dem.vel[0, 1])
    assert band[0] < np.mean(speeds) / u_stokes < band[1]


def test_closed_hele_shaw_cell_conserves_gas_mass():
    """A pack falling in air between the plates (their friction on the grains and on the
    gas): sum(Phi P dA) is constant to 1e-10 relative at every solve."""
    cfg = load_config(
        {
            "domain": {"width_d": 30, "height_d": 40, "pack_height_d": 15},
            "plates": {"friction": 0.3, "gap_flow": True},
            "run": {"seed": 1},
            "numerics": {"threads": 1},
        }
    )
    dem, _ = prepare_pack(cfg)
    coupling = coupling_from_config(cfg, dem)
    assert coupling.model.plate_drag == pytest.approx(12 * 1.8e-5 / (7 * 140e-6) ** 2)
    m0 = coupling.solver.mass()
    worst = 0.0
    spread = []
    while dem.time < 0.02:
        coupling.advance(500)
        worst = max(worst, abs(coupling.solver.mass() - m0) / m0)
        spread.append(np.ptp(coupling.solver.pressure))
        assert np.isfinite(dem.pos).all()
    assert worst < 1e-10
    assert coupling.n_solves > 50
    assert max(spread) > 1.0  # [Pa]: the grains did drive a pressure field


def test_the_hele_shaw_mapping_fills_its_gap():
    """The hele_shaw monolayer's s3 = (2/3) s2 d / b follows the plates' gap when the gap
    flow is on; a gap of 2 d or more (not a monolayer) is refused in one line."""
    assert porosity_from_area_fraction(0.6, "hele_shaw", layer=1 / 1.5) == pytest.approx(
        1 - 0.4 / 1.5, rel=1e-15
    )
    cfg = load_config(
        {
            "fluid": {"porosity_mapping": "hele_shaw"},
            "plates": {"gap_flow": True, "gap_d": 1.2},
        }
    )
    model = fluid_from_config(cfg)
    assert model.layer == pytest.approx(1 / 1.2)
    assert model.porosity(np.array([0.6]))[0] == pytest.approx(1 - 0.4 / 1.2, rel=1e-15)
    with pytest.raises(ConfigError, match=r"plates.gap_d = 7: the hele_shaw porosity mapping"):
        load_config({"fluid": {"porosity_mapping": "hele_shaw"}, "plates": {"gap_flow": True}})
    # without the gap flow the mapping is the monolayer of a gap one diameter wide
    plain = fluid_from_config(load_config({"fluid": {"porosity_mapping": "hele_shaw"}}))
    assert plain.layer == 1.0 and plain.plate_drag == 0.0
