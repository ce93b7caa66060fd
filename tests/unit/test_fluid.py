"""Unit tests of the fluid pieces: grid, deposition, closures, linear solvers, errors."""

import numpy as np
import pytest
import scipy.sparse.linalg as spla

from granular_rt.config import ConfigError, load_config
from granular_rt.coupling import FluidCoupling
from granular_rt.dem import DEM, Box, ContactLaw
from granular_rt.fluid import (
    CompressibleSolver,
    FluidError,
    PressureGrid,
    deposit,
    permeability,
    porosity_from_area_fraction,
)
from granular_rt.fluid.closures import carman_kozeny, stokes_permeability
from granular_rt.fluid.deposition import interpolate
from granular_rt.fluid.linear import SolveFailed
from granular_rt.fluid.model import FluidModel
from granular_rt.fluid.multigrid import GeometricMultigrid
from granular_rt.fluid.operators import FaceMatrix

D = 140e-6


def test_grid_tiles_the_box_and_counts_faces():
    g = PressureGrid.for_box(0.01, 0.006, 2.1e-3)
    assert g.nx * g.dx == pytest.approx(0.01) and g.ny * g.dy == pytest.approx(0.006)
    assert g.face_lo.size == g.ny * (g.nx - 1) + (g.ny - 1) * g.nx
    gp = PressureGrid.for_box(0.01, 0.006, 2.1e-3, periodic_x=True)
    assert gp.face_lo.size == gp.ny * gp.nx + (gp.ny - 1) * gp.nx


@pytest.mark.parametrize("periodic", [False, True])
def test_deposition_conserves_area_volume_and_momentum(periodic):
    rng = np.random.default_rng(0)
    g = PressureGrid(13, 9, 2 * D, 2 * D, periodic_x=periodic)
    n = 500
    pos = np.c_[rng.uniform(0, g.width, n), rng.uniform(0, g.height, n)]
    vel = rng.normal(size=(n, 2))
    diam = D * rng.uniform(0.9, 1.1, n)
    dep = deposit(g, pos, vel, diam)
    vol = np.pi * diam**3 / 6
    assert dep.grain_area.sum() == pytest.approx(np.sum(np.pi * diam**2 / 4), rel=1e-12)
    assert dep.grain_volume.sum() == pytest.approx(vol.sum(), rel=1e-12)
    momentum = (dep.velocity * dep.grain_volume[:, None]).sum(axis=0)
    np.testing.assert_allclose(momentum, (vol[:, None] * vel).sum(axis=0), rtol=1e-10)
    # interpolation of a linear field is exact away from walls (bilinear weights)
    inner = (
        (pos[:, 0] > g.dx)
        & (pos[:, 0] < g.width - g.dx)
        & (pos[:, 1] > g.dy)
        & (pos[:, 1] < g.height - g.dy)
    )
    x, y = np.meshgrid(g.x, g.y)
    field = (3.0 * x + 2.0 * y).ravel()
    got = interpolate(g, field, pos[inner])
    np.testing.assert_allclose(got, 3.0 * pos[inner, 0] + 2.0 * pos[inner, 1], rtol=1e-12)


@pytest.mark.parametrize("chunks", [[0, 250, 500], [0, 1, 77, 300, 499, 500], [0, 0, 500, 500]])
def test_a_deposit_in_chunks_is_the_serial_deposit_to_rounding(chunks):
    """The threaded deposit (per-chunk sums added in chunk order) against the serial one:
    the same sums in another order, so equal to a few ulps; and the same chunks twice give
    the same bits."""
    from granular_rt.fluid import GrainDeposit

    rng = np.random.default_rng(1)
    g = PressureGrid(13, 9, 2 * D, 2 * D, periodic_x=True)
    n = 500
    pos = np.c_[rng.uniform(0, g.width, n), rng.uniform(0, g.height, n)]
    vel = rng.normal(size=(n, 2))
    diam = D * rng.uniform(0.9, 1.1, n)
    serial = deposit(g, pos, vel, diam)
    lo = np.array(chunks, dtype=np.int64)
    a = GrainDeposit(g).update(pos, vel, diam, lo)
    b = GrainDeposit(g).update(pos, vel, diam, lo)
    for name in ("grain_area", "grain_volume", "area_fraction", "velocity"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
        np.testing.assert_allclose(getattr(a, name), getattr(serial, name), rtol=1e-13, atol=0)


def test_the_seepage_gather_is_the_same_bits_in_any_chunks():
    """Each grain's seepage force is its own: any chunking gives the same bits."""
    from granular_rt.seepage import N_FIELDS, seepage_force

    rng = np.random.default_rng(2)
    g = PressureGrid(13, 9, 2 * D, 2 * D)
    n = 400
    pos = np.c_[rng.uniform(0, g.width, n), rng.uniform(0, g.height, n)]
    vel = rng.normal(size=(n, 2))
    diam = D * rng.uniform(0.9, 1.1, n)
    inv_mass = 1.0 / (1050 * np.pi * diam**3 / 6)
    fields = rng.normal(size=(g.n_cells, N_FIELDS))
    results = []
    for chunks in ([0, n], [0, 1, 150, 399, n], [0, 200, 200, n]):
        out, drag, rate = np.empty((n, 2)), np.empty(n), np.empty((n, 2))
        lo = np.array(chunks, dtype=np.int64)
        args = (pos, vel, diam, inv_mass, g.nx, g.ny, g.dx, g.dy, False, fields, True)
        fastest = seepage_force(*args, out, drag, rate, lo)
        results.append((fastest, out, drag, rate))
    for fastest, out, drag, rate in results[1:]:
        assert fastest == results[0][0]
        for x, y in zip((out, drag, rate), results[0][1:], strict=True):
            np.testing.assert_array_equal(x, y)
    assert results[0][0] == pytest.approx(np.max(results[0][2] * inv_mass))


def test_mappings_and_closures_values():
    # the mapping sends 2D hexagonal packing onto fcc
    assert 1 - porosity_from_area_fraction(np.pi / (2 * np.sqrt(3))) == pytest.approx(
        0.7405, abs=2e-4
    )
    assert porosity_from_area_fraction(0.6, "hele_shaw") == pytest.approx(0.6)
    assert porosity_from_area_fraction(0.0) == pytest.approx(0.99)  # the cap
    phi = 0.36
    assert carman_kozeny(phi, 140e-6) == pytest.approx(1.2e-11, rel=0.05)  # PHYSICS_NOTES
    # CK drag per grain falls below Stokes drag above Phi ~ 0.92 (PHYSICS_NOTES)
    grid_phi = np.linspace(0.5, 0.98, 4801)
    cross = grid_phi[np.argmax(carman_kozeny(grid_phi, 1.0) > stokes_permeability(grid_phi, 1.0))]
    assert cross == pytest.approx(0.92, abs=0.01)
    both = permeability(grid_phi, 1.0)
    assert np.all(both <= carman_kozeny(grid_phi, 1.0) + 1e-15)
    with pytest.raises(ValueError, match="must be one of"):
        permeability(0.5, 1.0, "ergun")


@pytest.mark.parametrize("mapping", ["equivalent_3d", "hele_shaw"])
@pytest.mark.parametrize("closure", ["carman_kozeny_stokes", "carman_kozeny"])
def test_compiled_closures_equal_their_closed_forms(mapping, closure):
    """The compiled rules against the formulas written out in numpy, over s2 from below 0
    (a rounding-negative deposit) to past close packing, and the coupling's one-pass Phi and
    kappa / mu against the two public functions (exactly: the same operations)."""
    s2 = np.linspace(-0.01, 1.2, 1211).reshape(7, 173)
    s2c = np.maximum(s2, 0.0)
    s3 = 0.8574 * s2c * np.sqrt(s2c) if mapping == "equivalent_3d" else 2.0 / 3.0 * s2c
    phi_ref = np.clip(1.0 - s3, 0.05, 0.97)
    phi = porosity_from_area_fraction(s2, mapping, phi_max=0.97)
    assert phi.shape == s2.shape
    np.testing.assert_allclose(phi, phi_ref, rtol=1e-15, atol=0)
    ck = D**2 * phi_ref**3 / (180 * (1 - phi_ref) ** 2)
    stokes = D**2 * phi_ref / (18 * (1 - phi_ref))
    kappa_ref = np.minimum(ck, stokes) if closure == "carman_kozeny_stokes" else ck
    np.testing.assert_allclose(permeability(phi, D, closure), kappa_ref, rtol=1e-14)
    mu = 0.9e-3
    model = FluidModel(
        viscosity=mu,
        compressible=False,
        grain_diameter=D,
        mapping=mapping,
        closure=closure,
        phi_max=0.97,
    )
    phi_one, cond_one = model.porosity_and_conductivity(s2.ravel())
    np.testing.assert_array_equal(phi_one, model.porosity(s2.ravel()))
    np.testing.assert_array_equal(cond_one, model.permeability(phi_one) / mu)
    assert np.ndim(porosity_from_area_fraction(0.5)) == 0  # scalars stay scalars
    bad = FluidModel(viscosity=mu, compressible=False, grain_diameter=D, mapping="cubic")
    with pytest.raises(ValueError, match="porosity mapping 'cubic': must be one of"):
        bad.porosity_and_conductivity(s2.ravel())


@pytest.mark.parametrize("periodic", [False, True])
def test_cell_gradient_is_exact_for_linear_and_periodic_fields(periodic):
    """The cell-centred gradient: exact for a linear field in the interior, half the face
    gradient on a wall cell (the wall face carries zero gradient), and exact for a periodic
    field's wrap (a sine sampled on the grid: the centred difference sin(k h) / h)."""
    from granular_rt.fluid.operators import cell_gradient

    g = PressureGrid(12, 9, 2 * D, 3 * D, periodic_x=periodic)
    x, y = np.meshgrid(g.x, g.y)
    k = 2 * np.pi / g.width
    p = (np.sin(k * x) if periodic else 5.0 * x) + 7.0 * y
    out = np.zeros((g.n_cells, 2))
    cell_gradient(p.ravel(), g.nx, g.ny, g.dx, g.dy, g.periodic_x, out)
    gx, gy = out[:, 0].reshape(g.ny, g.nx), out[:, 1].reshape(g.ny, g.nx)
    np.testing.assert_allclose(gy[1:-1], 7.0, rtol=1e-12)
    np.testing.assert_allclose(gy[[0, -1]], 3.5, rtol=1e-12)
    if periodic:
        np.testing.assert_allclose(gx, np.cos(k * x) * np.sin(k * g.dx) / g.dx, atol=1e-9 * k)
    else:
        np.testing.assert_allclose(gx[:, 1:-1], 5.0, rtol=1e-12)
        np.testing.assert_allclose(gx[:, [0, -1]], 2.5, rtol=1e-12)


@pytest.mark.parametrize("periodic", [False, True])
@pytest.mark.parametrize("shape", [(17, 11), (64, 48), (5, 3)])
def test_multigrid_matches_a_direct_solve(periodic, shape):
    nx, ny = shape
    if periodic and nx < 3:
        pytest.skip("periodic grids need nx >= 3")
    rng = np.random.default_rng(nx * ny)
    g = PressureGrid(nx, ny, 1.0, 1.0, periodic_x=periodic)
    t = 10.0 ** rng.uniform(-4, 0, g.face_lo.size)  # contrast 1e4
    d = rng.uniform(0.0, 0.01, g.n_cells)
    b = rng.normal(size=g.n_cells)
    A = FaceMatrix(g).assemble(d, t)
    x, it, rel = GeometricMultigrid(g, rtol=1e-10).solve(d, t, b)
    np.testing.assert_allclose(x, spla.spsolve(A.tocsc(), b), rtol=1e-6, atol=1e-8)
    assert rel <= 1e-10
    # pure Neumann (singular): the zero-mean solution
    b0 = b - b.mean()
    x0, _, _ = GeometricMultigrid(g, rtol=1e-10).solve(np.zeros(g.n_cells), t, b0, pin=True)
    assert abs(x0.mean()) < 1e-12 * np.abs(x0).max()
    assert np.linalg.norm(
        FaceMatrix(g).assemble(np.zeros(g.n_cells), t) @ x0 - b0
    ) < 1e-8 * np.linalg.norm(b0)


@pytest.mark.parametrize("periodic", [False, True])
@pytest.mark.parametrize("shape", [(17, 11), (64, 48), (3, 2), (200, 243)])
def test_the_threaded_smoother_is_the_one_pass_sweep_bit_for_bit(periodic, shape):
    """One colour at a time with the rows shared among threads, forward and reverse, on odd
    and even grids (an odd periodic row meets itself in one colour): the same bits as the
    one-pass sweep, and so the same solve, with one thread or two."""
    import numba

    from granular_rt.fluid import multigrid
    from granular_rt.fluid.mg_levels import gs_colours, gs_sweep

    nx, ny = shape
    rng = np.random.default_rng(nx + ny)
    pad = nx + 2
    n = nx * ny + 2 * pad
    te, tn = np.zeros(n), np.zeros(n)
    te[pad : pad + nx * ny] = 10.0 ** rng.uniform(-4, 0, nx * ny)
    tn[pad : pad + nx * (ny - 1)] = 10.0 ** rng.uniform(-4, 0, nx * (ny - 1))
    if not periodic:
        te[pad + nx - 1 : pad + nx * ny : nx] = 0.0  # no face beyond a row's last cell
    dinv = np.zeros(n)
    dinv[pad : pad + nx * ny] = 1.0 / rng.uniform(1.0, 4.0, nx * ny)
    b, x0 = rng.normal(size=n), rng.normal(size=n)
    previous = numba.get_num_threads()
    try:
        for threads in (1, 2):
            numba.set_num_threads(threads)
            for reverse in (False, True):
                one, colours = x0.copy(), x0.copy()
                gs_sweep(nx, ny, periodic, pad, dinv, te, tn, one, b, reverse)
                gs_colours(nx, ny, periodic, pad, dinv, te, tn, colours, b, reverse)
                np.testing.assert_array_equal(colours, one)
        g = PressureGrid(nx, ny, 1.0, 1.0, periodic_x=periodic)
        t = 10.0 ** rng.uniform(-4, 0, g.face_lo.size)
        d = rng.uniform(0.0, 0.01, g.n_cells)
        rhs = rng.normal(size=g.n_cells)
        solves = []
        for threads, threaded_cells in ((1, 1), (2, 1), (2, 10**9)):
            numba.set_num_threads(threads)
            multigrid.THREADED_CELLS, saved = threaded_cells, multigrid.THREADED_CELLS
            try:
                solver = GeometricMultigrid(g, rtol=1e-10)
                solves.append((solver.threaded_levels(), solver.solve(d, t, rhs)))
            finally:
                multigrid.THREADED_CELLS = saved
        assert [levels > 0 for levels, _ in solves] == [False, True, False]
        for _, (x, it, rel) in solves[1:]:
            np.testing.assert_array_equal(x, solves[0][1][0])
            assert (it, rel) == solves[0][1][1:]
    finally:
        numba.set_num_threads(previous)


@pytest.mark.parametrize("periodic", [False, True])
def test_pure_neumann_warm_start_from_the_answer_needs_no_iteration(periodic):
    """The zero-mean solution returned by a pinned solve is the answer: fed back as the warm
    start of the same system it must converge at once. (The pinned system's own solution has
    x[0] = 0; without the gauge shift the warm start left a residual of ~t_mean x0[0] in cell
    0, several times |b|, and a warm-started solve cost as much as a cold one.)"""
    rng = np.random.default_rng(7)
    g = PressureGrid(40, 30, 1.0, 1.0, periodic_x=periodic)
    t = 10.0 ** rng.uniform(-4, 0, g.face_lo.size)
    b = rng.normal(size=g.n_cells)
    b -= b.mean()
    solver = GeometricMultigrid(g, rtol=1e-8)
    zero = np.zeros(g.n_cells)
    x, it_cold, _ = solver.solve(zero, t, b, pin=True)
    assert it_cold >= 5
    x_warm, it_warm, rel = solver.solve(zero, t, b, x0=x, pin=True)
    assert it_warm == 0 and rel <= 1e-8
    np.testing.assert_allclose(x_warm, x, rtol=0, atol=1e-12 * np.abs(x).max())
    # a slightly changed right-hand side: far fewer iterations than from zero
    b2 = b + 1e-3 * rng.normal(size=g.n_cells)
    b2 -= b2.mean()
    _, it_near, _ = solver.solve(zero, t, b2, x0=x, pin=True)
    assert it_near <= it_cold - 3


def test_multigrid_reports_non_convergence():
    g = PressureGrid(32, 32, 1.0, 1.0)
    rng = np.random.default_rng(1)
    t = 10.0 ** rng.uniform(-4, 0, g.face_lo.size)
    solver = GeometricMultigrid(g, rtol=1e-14, maxiter=2)
    with pytest.raises(SolveFailed, match="no convergence after 2 iterations"):
        solver.solve(np.zeros(g.n_cells), t, rng.normal(size=g.n_cells), pin=True)


def test_negative_pressure_is_an_error_naming_the_cell():
    g = PressureGrid(8, 8, D, D)
    phi = np.full(g.n_cells, 0.4)
    solver = CompressibleSolver(g, phi, 1e3)
    vel = np.zeros((g.n_cells, 2))
    vel[27:29, 1] = -1e6  # an absurd compression in a few cells
    with pytest.raises(FluidError, match=r"absolute pressure .* in cell \d+ \(i=\d+, j=\d+\)"):
        solver.step(1e-3, phi, np.full(g.n_cells, 1e-12 / 1.8e-5), vel)


def _dem(n=20):
    box = Box(0.01, 0.01)
    rng = np.random.default_rng(2)
    k = int(np.ceil(np.sqrt(n)))  # a jittered lattice 4-5 d apart: no contacts
    i, j = np.divmod(np.arange(n), k)
    pos = np.c_[
        (0.1 + 0.8 * (i + 0.5 + 0.1 * rng.uniform(-1, 1, n)) / k) * box.width,
        (0.1 + 0.8 * (j + 0.5 + 0.1 * rng.uniform(-1, 1, n)) / k) * box.height,
    ]
    law = ContactLaw.from_targets(
        k_n=10.0,
        restitution=0.5,
        friction=0.5,
        wall_restitution=0.5,
        wall_friction=0.5,
        tangential_stiffness_ratio=2 / 7,
    )
    return DEM(
        pos,
        np.zeros((n, 2)),
        np.zeros(n),
        np.full(n, 1e-4),
        grain_density=2500,
        fluid_density=1000,
        box=box,
        law=law,
        dt=1e-6,
        gravity=(0, -9.81),
        skin=3e-5,
        max_overlap=5e-6,
        threads=1,
    )


def test_coupling_rejects_a_grid_that_is_not_the_box():
    dem = _dem()
    model = FluidModel(viscosity=1e-3, compressible=False, grain_diameter=1e-4)
    with pytest.raises(ValueError, match="does not cover the DEM box"):
        FluidCoupling(dem, model, PressureGrid(10, 10, 2e-4, 2e-4))
    with pytest.raises(ValueError, match="coupling interval 0"):
        FluidCoupling(dem, model, PressureGrid(50, 50, 2e-4, 2e-4), interval=0)


def test_seepage_force_balances_the_grid_force_cell_by_cell():
    """Total seepage force on the grains = -sum_c V_c grad P_c / (1 - Phi_c) (momentum)."""
    dem = _dem(200)
    model = FluidModel(viscosity=1e-3, compressible=False, grain_diameter=1e-4)
    grid = PressureGrid(25, 25, 4e-4, 4e-4)
    dem.vel[:] = np.random.default_rng(5).normal(0, 0.01, dem.vel.shape)
    coupling = FluidCoupling(dem, model, grid, interval=1)
    coupling.solve(dem.dt)
    grad = coupling.pressure_gradient()
    on_grid = -(coupling.deposit.grain_volume / (1 - coupling.porosity))[:, None] * grad
    at_solve = dem.external_force - dem.external_drag[:, None] * dem.vel
    np.testing.assert_allclose(at_solve.sum(axis=0), on_grid.sum(axis=0), rtol=1e-10)
    assert np.abs(at_solve).max() > 0
    # the linearised drag of a dilute grain (Stokes closure) is 3 pi mu d / Phi: the Stokes
    # drag on the slip, with the cell's total volume flux held (slip = (u - q) / Phi)
    dilute = coupling.porosity[coupling.deposit.grain_volume > 0].min() > 0.93
    assert dilute
    inv_phi = interpolate(grid, 1.0 / coupling.porosity, dem.pos)
    np.testing.assert_allclose(dem.external_drag, 3 * np.pi * 1e-3 * 1e-4 * inv_phi, rtol=1e-12)


def test_the_force_change_bound_defaults_by_predictor_and_fluid():
    """The measured accuracy (docs/fluid.md): following the trend, 0.03 in a gas and 0.003
    in a liquid; holding the force, 0.01 and 0.003; a value set is kept."""
    grid = PressureGrid(25, 25, 4e-4, 4e-4)
    for predictor, compressible, expected in (
        ("trend", True, 0.03),
        ("trend", False, 0.003),
        ("hold", True, 0.01),
        ("hold", False, 0.003),
    ):
        model = FluidModel(viscosity=1e-3, compressible=compressible, grain_diameter=1e-4)
        coupling = FluidCoupling(_dem(50), model, grid, predictor=predictor)
        assert coupling.controller.max_force_change == expected
        assert (
            FluidCoupling(
                _dem(50), model, grid, predictor=predictor, max_force_change=0.02
            ).controller.max_force_change
            == 0.02
        )
    assert FluidCoupling(_dem(50), model, grid).predictor.mode == "trend"


def test_the_pressure_tolerance_follows_the_force_change_bound():
    """By default the solves stop at a relative residual of the force-change bound / 300
    (docs/fluid.md: the seepage force's error is then <= 5 % of that bound): 1e-4 in a gas
    and 1e-5 in a liquid with the trend; a bound or a tolerance set moves or overrides it;
    the solvers get it, and the coupling's description says it."""
    grid = PressureGrid(25, 25, 4e-4, 4e-4)
    for compressible, expected in ((True, 1e-4), (False, 1e-5)):
        model = FluidModel(viscosity=1e-3, compressible=compressible, grain_diameter=1e-4)
        coupling = FluidCoupling(_dem(50), model, grid)
        assert coupling.rtol == pytest.approx(expected, rel=1e-12)
        assert coupling.solver.linear.rtol == coupling.rtol
        assert f"relative residual of {expected:.2g}" in coupling.describe()
        looser = FluidCoupling(_dem(50), model, grid, max_force_change=0.03)
        assert looser.rtol == pytest.approx(1e-4, rel=1e-12)
        assert FluidCoupling(_dem(50), model, grid, rtol=1e-9).solver.linear.rtol == 1e-9
    cfg = load_config({"numerics": {"pressure_tolerance": 1e-7}})
    assert cfg.numerics.pressure_tolerance == 1e-7
    assert load_config({}).numerics.pressure_tolerance is None


def test_automatic_interval_is_reported_and_bounded():
    dem = _dem(200)
    model = FluidModel(viscosity=1e-3, compressible=False, grain_diameter=1e-4)
    coupling = FluidCoupling(
        dem, model, PressureGrid(25, 25, 4e-4, 4e-4), max_interval=50, predictor="hold"
    )
    assert coupling.interval_reason == "maximum"  # grains at rest, no history yet
    assert coupling.interval == 50
    dem.vel[:, 1] = -0.5  # fast grains: the travel bound holds
    control = coupling.controller
    control.last_interval = 10**6
    control.max_force_change = 1e9  # (not the force change)
    coupling.solve(dem.dt)
    assert coupling.interval_reason == "grain travel"
    # the fastest grain (0.5 m/s) travels at most max_travel d (d = 1e-4 m) between solves
    assert control.max_travel == 0.05  # the default
    assert coupling.interval == int(0.05 * 1e-4 / (0.5 * dem.dt))
    control.max_force_change = 0.01
    # a steady force field lets the interval double, a changing one shrinks it
    dem.vel[:] = 0.0
    control.last_interval = 10
    coupling.solve(dem.dt)
    control.last_interval = 10
    coupling.solve(dem.dt)
    assert coupling.interval_reason == "force change"
    assert control.force_change < control.max_force_change
    assert coupling.interval == 20


@pytest.mark.parametrize(
    "bad, match",
    [
        ({"numerics": {"pressure_cell": 0.5}}, r"numerics.pressure_cell = 0.5: must be >= 1"),
        (
            {"fluid": {"porosity_mapping": "cubic"}},
            r"fluid.porosity_mapping = 'cubic': must be one",
        ),
        ({"fluid": {"permeability_closure": "ergun"}}, "fluid.permeability_closure"),
        ({"fluid": {"porosity_max": 1.0}}, r"fluid.porosity_max = 1.0: must be > 0.5 and < 1"),
        ({"fluid": {"pressure_initial": -1.0}}, "fluid.pressure_initial = -1.0: must be > 0"),
        ({"numerics": {"coupling_interval": 0}}, "numerics.coupling_interval = 0: must be >= 1"),
        ({"numerics": {"pressure_tolerance": 0.1}}, "numerics.pressure_tolerance"),
        (
            {"domain": {"width_d": 5, "periodic_x": True}, "numerics": {"pressure_cell": 2.5}},
            "needs at least 3 pressure cells",
        ),
    ],
)
def test_bad_fluid_config_is_refused(bad, match):
    with pytest.raises(ConfigError, match=match):
        load_config(bad)


def test_a_failed_solve_in_a_coupled_run_names_step_residual_and_cell():
    dem = _dem(200)
    dem.vel[:] = np.random.default_rng(4).normal(0, 0.01, dem.vel.shape)
    model = FluidModel(viscosity=1e-3, compressible=False, grain_diameter=1e-4)
    coupling = FluidCoupling(dem, model, PressureGrid(25, 25, 4e-4, 4e-4), interval=3)
    coupling.solver.linear.maxiter = 1
    with pytest.raises(
        FluidError,
        match=r"fluid solve at DEM step 3 \(t = 3e-06 s\): no "
        r"convergence after 1 iterations: relative residual "
        r"\S+ > 1e-05 \(largest in cell \d+\)",
    ):
        coupling.advance(3)


def test_the_trend_predictor_follows_the_seepage_force_between_solves():
    """With ``predictor="trend"`` the pressure part of each grain's seepage force (the force
    at the solve less its self-drag, -V_i sum w g_c) moves on at the rate it changed over
    the last interval, P(t) = P_n + (P_n - P_n-1) (t - t_n) / (t_n - t_n-1); "hold" keeps
    it. (The grains stay put here, so the field's trend at a grain is the grain's.)"""
    model = FluidModel(viscosity=1e-3, compressible=False, grain_diameter=1e-4)
    rng = np.random.default_rng(2)
    for predictor in ("hold", "trend"):
        dem = _dem(200)
        dem.vel[:] = rng.normal(0, 0.01, dem.vel.shape)
        coupling = FluidCoupling(
            dem, model, PressureGrid(25, 25, 4e-4, 4e-4), interval=5, predictor=predictor
        )
        first = dem.external_force - dem.external_drag[:, None] * dem.vel
        dem.vel[:] = rng.normal(0, 0.01, dem.vel.shape)  # the flow changes
        dem.time += 5 * dem.dt
        coupling.solve(5 * dem.dt)
        second = dem.external_force - dem.external_drag[:, None] * dem.vel
        assert np.abs(second - first).max() > 1e-3 * np.abs(first).max()
        expected_rate = (second - first) / (5 * dem.dt) if predictor == "trend" else 0.0
        np.testing.assert_allclose(
            dem.external_force_rate,
            expected_rate,
            rtol=1e-9,
            atol=1e-9 * np.abs(second - first).max() / dem.dt,
        )
        assert dem.external_time == dem.time
        # the DEM applies it: the force evaluated 3 steps after the solve has moved on by
        # 3 dt times the rate (positions and velocities unchanged, so contacts cancel)
        dem._evaluate_forces()
        at_solve = dem.force.copy()
        dem.time += 3 * dem.dt
        dem._evaluate_forces()
        moved = dem.force - at_solve
        np.testing.assert_allclose(
            moved,
            np.broadcast_to(3 * dem.dt * expected_rate, moved.shape),
            rtol=1e-6,
            atol=1e-12 * np.abs(at_solve).max(),
        )


def test_the_force_change_is_measured_over_the_grains():
    """The force-change measure is the RMS over the grains (cells weighted by their grain
    volume) of the departure of g = grad P / (1 - Phi) from the last solve's: a cell with
    a grain's worth of volume counts nine times less than one with nine, and empty cells
    not at all, so a few dilute cells do not set the interval."""
    from granular_rt.seepage import N_FIELDS, force_densities

    nx, ny, dx = 4, 1, 1e-3
    pressure = np.array([0.0, 1.0, 3.0, 6.0])  # cell-centred grad x: 0.5, 1.5, 2.5, 1.5 kPa/m
    porosity = np.full(4, 0.5)
    grain_volume = np.array([1.0, 9.0, 0.0, 0.0]) * 1e-12
    fields = np.zeros((4, N_FIELDS))
    args = (pressure, nx, ny, dx, dx, False, porosity, np.ones(4), np.zeros((4, 2)), 0.0, False)
    rms = force_densities(*args, fields, 1e-5, grain_volume, True, False, True)
    g = np.array([500.0, 1500.0, 2500.0, 1500.0]) / 0.5  # departure from zero
    expected = np.sqrt((1 * g[0] ** 2 + 9 * g[1] ** 2) / 10)
    np.testing.assert_allclose(rms, expected, rtol=1e-12)
    np.testing.assert_allclose(fields[:, 0], g, rtol=1e-12)
    # measured again with the same pressure: no change
    assert force_densities(*args, fields, 1e-5, grain_volume, True, False, True) == 0.0
    # over the occupied cells alike (what older runs resume with)
    fields[:] = 0.0
    rms = force_densities(*args, fields, 1e-5, grain_volume, True, False, False)
    np.testing.assert_allclose(rms, np.sqrt((g[0] ** 2 + g[1] ** 2) / 2), rtol=1e-12)


def test_with_the_trend_a_steadily_changing_force_counts_as_no_change():
    """The trend predictor's force-change bound measures the departure from the trend: grain
    velocities growing linearly in time (the grains held in place) change the pressure
    linearly, which the trend predicts exactly; holding the force sees the full change."""
    model = FluidModel(viscosity=1e-3, compressible=False, grain_diameter=1e-4)
    change = {}
    for predictor in ("hold", "trend"):
        dem = _dem(200)
        coupling = FluidCoupling(
            dem,
            model,
            PressureGrid(25, 25, 4e-4, 4e-4),
            interval=None,
            predictor=predictor,
            max_interval=50,
        )
        for step in (1, 2, 3):
            dem.vel[:, 1] = -0.01 * step
            coupling.solve(10 * dem.dt)
        change[predictor] = coupling.controller.force_change
    assert change["hold"] > 1e-3
    assert change["trend"] < 1e-6 * change["hold"]


def test_an_unknown_predictor_is_refused():
    model = FluidModel(viscosity=1e-3, compressible=False, grain_diameter=1e-4)
    with pytest.raises(ValueError, match="coupling predictor 'linear'"):
        FluidCoupling(_dem(50), model, PressureGrid(25, 25, 4e-4, 4e-4), predictor="linear")
    with pytest.raises(ConfigError, match="numerics.coupling_predictor = 'linear'"):
        load_config({"numerics": {"coupling_predictor": "linear"}})


def test_a_new_fluid_is_a_pressure_solver_subclass():
    """The coupling calls a solver's advance(dt, old, new, conductivity_of) only: a fluid of
    its own (here one whose pressure rises uniformly by 1 Pa per solve) gets the grains'
    state at the last solve and the new one, and its pressure is the coupling's."""
    from granular_rt.fluid import CellState, PressureSolver

    class Rising(PressureSolver):
        compressible = False
        CHECKPOINT_STATE = ("pressure",)

        def __init__(self, n_cells):
            self.pressure = np.zeros(n_cells)
            self.calls = []

        def advance(self, dt, old, new, conductivity_of):
            assert isinstance(old, CellState) and isinstance(new, CellState)
            self.calls.append((dt, old.porosity.copy(), new.porosity.copy()))
            self.pressure = self.pressure + 1.0

    grid = PressureGrid(25, 25, 4e-4, 4e-4)
    model = FluidModel(viscosity=1e-3, compressible=False, grain_diameter=1e-4)
    fluid = Rising(grid.n_cells)
    coupling = FluidCoupling(_dem(50), model, grid, interval=5, solver=fluid)
    coupling.advance(20)
    assert coupling.n_solves == 4 and len(fluid.calls) == 4
    assert all(dt == pytest.approx(5 * coupling.dem.dt) for dt, _, _ in fluid.calls)
    # each solve starts from the state the one before ended with
    for (_, _, new), (_, old, _) in zip(fluid.calls[:-1], fluid.calls[1:], strict=True):
        np.testing.assert_array_equal(old, new)
    np.testing.assert_array_equal(coupling.pressure, np.full((25, 25), 4.0))
