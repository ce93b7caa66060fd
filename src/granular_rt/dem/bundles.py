"""The arguments of the DEM's compiled step, bundled (numba typed named tuples).

The functions below build them from a :class:`~granular_rt.dem.DEM`'s arrays of the
moment (a list rebuild or a re-sort replaces the arrays) and its contact law;
:mod:`~granular_rt.dem.stepping` unpacks them into the kernels. A new parameter is a field
here, its value in the builder here, and its use in the kernel that needs it.
"""

from __future__ import annotations

from collections import namedtuple

__all__ = [
    "Grains", "BodyForces", "VerletList", "ContactParams", "Cell", "ChunkOutputs", "Plates",
    "grains", "body_forces", "verlet_list", "contact_params", "cell", "chunk_outputs",
    "plates",
]  # fmt: skip

#: per-grain arrays: state (N, 2) / (N,), predicted velocities, forces, properties, and the
#: external force [N] with its velocity coefficient [kg/s] and rate [N/s]
Grains = namedtuple(
    "Grains",
    "pos vel omega vel_pred omega_pred force torque radius inv_mass inv_inertia mass inertia "
    "buoyant_mass ext_force ext_drag ext_rate",
)
#: the body forces: the time the external force was set at [s], whether it is, gravity
#: [m/s2] and the background damping rate [1/s]
BodyForces = namedtuple("BodyForces", "ext_time has_external gx gy drag_rate")
#: the Verlet list (CSR, pairs j > i), its springs, build positions and half skin [m], its
#: companions (owners, pair damping, wall lists), the chunks, and the pairs within reach:
#: ``active`` and per chunk ``kept`` (how many), refreshed by a sweep when ``sweep`` =
#: (the reach they were kept with [m], the largest travel since [m], a sweep due, the
#: sweeps so far) says so,
#: kept with the step's reach plus ``sweep_margin`` [m] (:mod:`granular_rt.dem.stepping`)
VerletList = namedtuple(
    "VerletList",
    "nbr_start nbr_owner nbr_j hist pair_damp active kept sweep sweep_margin wall_hist "
    "wall_grains wall_mask wall_lo chunk_lo spill cross_k pos_build half_skin",
)
#: the contact law: grain-grain k_n, k_t [N/m], tangential damping ratio, friction, and the
#: wall's stiffnesses, damping [kg/s] and friction
ContactParams = namedtuple("ContactParams", "k_n k_t gt_ratio mu k_n_w k_t_w damp_w mu_w")
#: the box [m]; periodic in x or with side walls
Cell = namedtuple("Cell", "width height periodic")
#: the plates' friction (granular_rt.dem.plates): whether it acts, mu_p, K / b [1/m], the
#: plates' velocity [m/s], the springs to the plates [m] (N, 2) and the per-grain normal
#: load [N] (N,)
Plates = namedtuple("Plates", "enabled friction load_per_radius ux uy hist load")
#: what each chunk reports per step: a rebuild due, a bad grain and its kind, the largest
#: squared predicted and drift speeds, the largest overlap and its grain, the force on each
#: wall, the largest approach speed of the contacts closing (grain-grain, grain-wall); and
#: ``peaks``, the step loop's running maxima of the last three since they were taken
#: (:meth:`granular_rt.dem.DEM.take_peaks`)
ChunkOutputs = namedtuple(
    "ChunkOutputs",
    "rebuild bad_grain bad_kind speed2 drift2 overlap overlap_grain wall_force onset peaks",
)


def grains(dem) -> Grains:
    return Grains(
        dem.pos, dem.vel, dem.omega, dem.vel_pred, dem.omega_pred, dem.force, dem.torque,
        dem.radius, dem.inv_mass, dem.inv_inertia, dem.mass, dem.inertia, dem.buoyant_mass,
        dem.external_force, dem.external_drag, dem.external_force_rate,
    )  # fmt: skip


def body_forces(dem) -> BodyForces:
    return BodyForces(dem.external_time, dem.has_external_force, dem.gravity[0],
                      dem.gravity[1], dem.drag_rate)  # fmt: skip


def verlet_list(dem) -> VerletList:
    return VerletList(
        dem.nbr_start, dem.nbr_owner, dem.nbr_j, dem.hist, dem._pair_damp, dem._active,
        dem._chunk_kept, dem._sweep, dem.sweep_margin, dem.wall_hist, dem.wall_grains,
        dem._wall_mask, dem._wall_lo, dem.chunk_lo, dem._spill, dem._cross_k, dem.pos_build,
        0.5 * dem.skin,
    )  # fmt: skip


def contact_params(law) -> ContactParams:
    return ContactParams(law.k_n, law.k_t, law.tangential_damping_ratio, law.friction,
                         law.k_n_wall, law.k_t_wall, law.damp_wall,
                         law.friction_wall)  # fmt: skip


def cell(dem) -> Cell:
    return Cell(dem.box.width, dem.box.height, dem.box.periodic_x)


def chunk_outputs(dem) -> ChunkOutputs:
    return ChunkOutputs(
        dem._chunk_rebuild, dem._chunk_bad_grain, dem._chunk_bad_kind, dem._chunk_speed2,
        dem._chunk_drift2, dem._chunk_overlap, dem._chunk_overlap_grain, dem._chunk_wall_force,
        dem._chunk_onset, dem.peaks,
    )  # fmt: skip


def plates(dem) -> Plates:
    p = dem.plates
    u = p.velocity if p else (0.0, 0.0)
    return Plates(
        p is not None, p.friction if p else 0.0, p.load_per_radius if p else 0.0,
        float(u[0]), float(u[1]), dem.plate_hist, dem._plate_load,
    )  # fmt: skip
