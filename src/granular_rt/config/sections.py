"""The run configuration's sections: frozen dataclasses in SI units, each field with its
unit, doc, YAML key and range (:func:`param`); the home of every run default."""

from __future__ import annotations

from dataclasses import dataclass, field

from .choices import CLOSURES, FORCE_MEASURES, MAPPINGS, PREDICTORS

__all__ = [
    "param",
    "AIR",
    "Grains",
    "Fluid",
    "Domain",
    "Contact",
    "Plates",
    "Numerics",
    "Packing",
    "Output",
    "Run",
    "Config",
]


def param(
    default,
    unit: str,
    doc: str,
    *,
    key: str | None = None,
    scale: float = 1.0,
    gt=None,
    ge=None,
    lt=None,
    le=None,
    choices=None,
    optional: bool = False,
):
    """A dataclass field with its unit, doc, YAML key, SI scale factor and allowed range.

    The default and the bounds are given in the units of the YAML key (e.g. um for
    ``diameter_um``); the field holds the SI value.
    """
    meta = dict(
        unit=unit,
        doc=doc,
        key=key,
        scale=scale,
        gt=gt,
        ge=ge,
        lt=lt,
        le=le,
        choices=choices,
        optional=optional,
    )
    if isinstance(default, float):
        default = default * scale
    return field(default=default, metadata=meta)


# air at 20 C and 1 atm: the default fluid, and the air of the workflow's sweeps
AIR = {"name": "air", "density": 1.2, "viscosity_mPa_s": 0.018, "compressible": True}


@dataclass(frozen=True)
class Grains:
    """The grains: 2D disks carrying the mass and volume of spheres."""

    diameter: float = param(
        140.0, "um", "mean grain diameter d", key="diameter_um", scale=1e-6, gt=0.0, le=1e5
    )
    density: float = param(1050.0, "kg/m3", "grain material density rho_g", gt=0.0, le=3e4)
    polydispersity: float = param(
        0.1,
        "1",
        "half-width p of the uniform diameter distribution [d(1-p), d(1+p)]",
        ge=0.0,
        lt=0.5,
    )


@dataclass(frozen=True)
class Fluid:
    """The interstitial fluid (its flow is solved by granular_rt.fluid)."""

    name: str = param(AIR["name"], "-", "label written into output files")
    density: float = param(
        AIR["density"], "kg/m3", "fluid density rho_f (buoyancy)", gt=0.0, le=3e4
    )
    viscosity: float = param(
        AIR["viscosity_mPa_s"],
        "mPa s",
        "dynamic viscosity mu",
        key="viscosity_mPa_s",
        scale=1e-3,
        gt=0.0,
        le=1e6,
    )
    compressible: bool = param(
        AIR["compressible"], "-", "ideal gas (true) or incompressible liquid (false)"
    )
    porosity_mapping: str = param(
        "equivalent_3d",
        "-",
        "2D -> 3D solid fraction rule: "
        "equivalent_3d (s3 = 0.8574 s2^1.5) or hele_shaw "
        "(s3 = 2 s2 / 3)",
        choices=tuple(MAPPINGS),
    )
    permeability_closure: str = param(
        "carman_kozeny_stokes",
        "-",
        "permeability: "
        "carman_kozeny_stokes (Carman-Kozeny, Stokes drag when "
        "dilute) or carman_kozeny",
        choices=tuple(CLOSURES),
    )
    porosity_max: float = param(
        0.99,
        "1",
        "porosity cap Phi_max of the pressure equation (with plates.gap_flow 1 - 1e-9: the "
        "plates bound a clear cell's permeability)",
        gt=0.5,
        lt=1.0,
    )
    pressure_initial: float = param(
        101325.0, "Pa", "initial absolute gas pressure P0 (compressible only)", gt=0.0, le=1e9
    )


@dataclass(frozen=True)
class Domain:
    """The closed cell, lengths in mean grain diameters."""

    width_d: float = param(400.0, "d", "cell width W", ge=4.0, le=1e5)
    height_d: float = param(490.0, "d", "cell height H", ge=4.0, le=1e5)
    pack_height_d: float = param(250.0, "d", "height of the settled pack h_p", gt=0.0, le=1e5)
    periodic_x: bool = param(False, "-", "periodic boundaries in x instead of side walls")


@dataclass(frozen=True)
class Contact:
    """Linear spring-dashpot contacts with a Cundall-Strack tangential spring."""

    restitution: float = param(
        0.5, "1", "normal restitution coefficient e (grain-grain)", gt=0.0, le=1.0
    )
    friction: float = param(
        0.5, "1", "Coulomb friction coefficient mu_c (grain-grain)", ge=0.0, le=10.0
    )
    wall_restitution: float | None = param(
        None,
        "1",
        "grain-wall restitution (null: same as grain-grain)",
        gt=0.0,
        le=1.0,
        optional=True,
    )
    wall_friction: float | None = param(
        None, "1", "grain-wall friction (null: same as grain-grain)", ge=0.0, le=10.0, optional=True
    )
    normal_stiffness: float | None = param(
        None,
        "N/m",
        "normal stiffness k_n (null: derived from overlap_target)",
        gt=0.0,
        le=1e12,
        optional=True,
    )
    overlap_target: float = param(
        0.005,
        "d",
        "target maximal overlap under the pack's weight, used to derive k_n",
        gt=0.0,
        le=0.05,
    )
    impact_overlap: float = param(
        0.04,
        "d",
        "undamped peak overlap of the largest grain hitting the floor at impact_speed, also "
        "used to derive k_n (the stiffer of the two wins; runs' largest overlaps measure 0.76 "
        "of it at e = 0.5)",
        gt=0.0,
        le=0.05,
    )
    impact_speed: float | None = param(
        None,
        "m/s",
        "impact speed for impact_overlap (null: "
        "free fall across the clear gap, sqrt(2 g (H - h_p)))",
        ge=0.0,
        le=1e3,
        optional=True,
    )
    tangential_stiffness_ratio: float = param(
        2.0 / 7.0, "1", "k_t / k_n (2/7 matches the normal and tangential periods)", gt=0.0, le=1.0
    )


@dataclass(frozen=True)
class Plates:
    """The two plates of a Hele-Shaw cell: the grains' friction on them (off at
    ``friction: 0``, a 2D cell), bounded by the in-plane stress redirected onto the plates
    (``docs/dem.md``, "The plates of a Hele-Shaw cell"), and their friction on the pore fluid
    (``gap_flow``, ``docs/fluid.md``, "The fluid in a Hele-Shaw gap")."""

    friction: float = param(
        0.0,
        "1",
        "grain-plate friction coefficient mu_p (0: no plate friction)",
        ge=0.0,
        le=2.0,
    )
    redirection: float = param(
        0.5,
        "1",
        "Janssen coefficient K: plate-normal stress / in-plane mean stress",
        gt=0.0,
        le=2.0,
    )
    gap_d: float = param(7.0, "d", "plate gap b (1 mm at 140 um is 7.1 d)", ge=1.0, le=1000.0)
    gap_flow: bool = param(
        False,
        "-",
        "the plates hold the pore fluid back: permeability 1 / (1 / kappa + 12 / (Phi b^2)), "
        "b^2 / 12 in a clear gap (false: a 2D cell's fluid)",
    )


@dataclass(frozen=True)
class Numerics:
    """Time stepping, neighbour search and the run's guards."""

    dt: float | None = param(
        None, "s", "DEM time step (null: t_c / steps_per_contact)", gt=0.0, le=1.0, optional=True
    )
    steps_per_contact: int = param(
        16,
        "1",
        "time steps per contact duration t_c when dt is derived (restitution within 0.7 %, "
        "contact time within 0.4 %)",
        ge=10,
        le=10000,
    )
    skin: float = param(0.3, "d", "Verlet-list skin", gt=0.0, le=2.0)
    max_overlap: float = param(
        0.08,
        "d",
        "guard: stop if any overlap exceeds this (2.2 times the largest the runs measure)",
        gt=0.0,
        le=0.5,
    )
    max_steps: int = param(
        10**9,
        "1",
        "a run of more DEM steps (t_end / dt) is refused as a "
        "likely mistake (the paper's costliest runs take 8e5; raise it to "
        "run longer)",
        ge=1,
        le=10**15,
    )
    pressure_cell: float = param(2.0, "d", "pressure-grid cell size Delta", ge=1.0, le=100.0)
    coupling_interval: int | None = param(
        None,
        "1",
        "DEM steps per fluid solve (null: chosen from the grains' speed and drag time)",
        ge=1,
        le=100000,
        optional=True,
    )
    coupling_max_travel: float = param(
        0.05,
        "d",
        "automatic coupling interval: largest grain travel between fluid solves",
        gt=0.0,
        le=0.5,
    )
    coupling_max_force_change: float | None = param(
        None,
        "1",
        "automatic coupling interval: largest change of the seepage force between "
        "fluid solves (with the trend predictor: departure from its trend), RMS over the "
        "grains in units of their buoyant weight (null: 0.03 in a gas, 0.003 in a liquid "
        "with the trend; 0.01 and 0.003 holding the force; docs/fluid.md)",
        gt=0.0,
        le=1.0,
        optional=True,
    )
    coupling_predictor: str = param(
        "trend",
        "-",
        "seepage force between fluid solves: 'hold' it, or follow its 'trend' "
        "(per-grain rate over the last interval; docs/fluid.md)",
        choices=PREDICTORS,
    )
    coupling_force_measure: str = param(
        "grains",
        "-",
        "what the force-change bound's RMS runs over: the 'grains' (cells weighted by their "
        "grain volume) or the occupied 'cells' alike (a few dilute cells then set the "
        "interval; docs/fluid.md)",
        choices=FORCE_MEASURES,
    )
    pressure_tolerance: float | None = param(
        None,
        "1",
        "relative residual of each pressure solve (null: the force-change bound / 300, "
        "1e-4 in a gas and 1e-5 in a liquid by default, where the seepage force's error is "
        "<= 5 % of that bound; docs/fluid.md)",
        gt=0.0,
        le=1e-3,
        optional=True,
    )
    threads: int | None = param(
        None,
        "1",
        "numba threads (null: all cores); results are reproducible for a fixed thread count",
        ge=1,
        le=1024,
        optional=True,
    )


@dataclass(frozen=True)
class Packing:
    """Preparation of the initial pack (docs/design.md, section 4)."""

    settle_tolerance: float = param(
        1e-6,
        "1",
        "settling ends when the kinetic energy per grain falls below this times m g d",
        gt=0.0,
        le=1.0,
    )
    settle_max_time: float = param(
        0.2, "s", "settling gives up (with an error) after this simulated time", gt=0.0, le=100.0
    )
    settle_damping: float = param(
        1.0,
        "1",
        "background damping during settling, as a "
        "fraction of the critical damping of the pack's slowest "
        "compression mode",
        ge=0.0,
        le=5.0,
    )


@dataclass(frozen=True)
class Output:
    """What a run writes, and how often (docs/design.md, section 5)."""

    field_interval: float = param(
        0.005, "s", "simulated time between records of fields.nc", gt=0.0, le=1e4
    )
    analysis_cell: float = param(
        1.0, "d", "cell of the solid-fraction grid of fields.nc", ge=0.25, le=100.0
    )
    grains_interval: float | None = param(
        None,
        "s",
        "simulated time between grain snapshots in grains.nc (null: no grains.nc)",
        gt=0.0,
        le=1e4,
        optional=True,
    )
    checkpoint_interval: float = param(
        300.0, "s", "wall time between checkpoints (and one at the end)", gt=0.0, le=1e6
    )


@dataclass(frozen=True)
class Run:
    """What to run and for how long."""

    seed: int = param(
        0, "1", "random seed: fixes the pack, seeds are replicates", ge=0, le=2**63 - 1
    )
    t_end: float = param(0.25, "s", "simulated time after release", gt=0.0, le=1e4)
    gravity: float = param(9.81, "m/s2", "gravitational acceleration g", gt=0.0, le=1e4)


@dataclass(frozen=True)
class Config:
    """The full run configuration (SI units inside)."""

    grains: Grains = field(default_factory=Grains)
    fluid: Fluid = field(default_factory=Fluid)
    domain: Domain = field(default_factory=Domain)
    contact: Contact = field(default_factory=Contact)
    plates: Plates = field(default_factory=Plates)
    numerics: Numerics = field(default_factory=Numerics)
    packing: Packing = field(default_factory=Packing)
    output: Output = field(default_factory=Output)
    run: Run = field(default_factory=Run)
