"""The arguments of the DEM's compiled step, bundled (numba typed named tuples).

:func:`of` builds them from a :class:`~granular_rt.dem.DEM`'s arrays of the moment (a list
rebuild or a re-sort replaces the arrays); the contact law is the DEM's
:class:`~granular_rt.dem.ContactLaw` itself. The kernels take the bundles and read each
quantity under its field's name. A new parameter is a field here, its value in the builder
here, and its use in the kernel that needs it.

numba's parallel loops lose the writes made through a named tuple's field inside their body
(numba issues 7135 and 10338, open): the parallel kernels (``forces.compute_forces``,
``integrate.kick_drift``) take their output arrays out of the bundles before the loop, and
every other write goes through a compiled function the loop calls, where a bundle's
arrays are written as any others.
"""

from __future__ import annotations

from collections import namedtuple

__all__ = ["Grains", "BodyForces", "VerletList", "Cell", "ChunkOutputs", "Plates", "Bundles", "of"]

#: per-grain arrays: state (N, 2) / (N,), predicted velocities, forces, properties, and the
#: external force [N] with its velocity coefficient [kg/s] and rate [N/s]
Grains = namedtuple(
    "Grains",
    "pos vel omega vel_pred omega_pred force torque radius inv_mass inv_inertia mass inertia "
    "buoyant_mass external_force external_drag external_force_rate",
)
#: the body forces: the time the external force was set at [s], whether it is, gravity
#: [m/s2] and the background damping rate [1/s]
BodyForces = namedtuple(
    "BodyForces", "external_time has_external_force gravity_x gravity_y drag_rate"
)
#: the Verlet list (CSR, pairs j > i), its springs, build positions and half skin [m], its
#: companions (owners, pair damping, wall lists), the chunks, and the pairs within reach:
#: ``active`` and per chunk ``kept`` (how many), refreshed by a sweep when ``sweep`` =
#: (the reach they were kept with [m], the largest travel since [m], a sweep due, the
#: sweeps so far) says so, kept with the step's reach plus ``sweep_margin`` [m]
#: (:mod:`granular_rt.dem.stepping`); the common drift since the build [m] and velocity
#: [m/s] that the rebuild test and the speed bounds are taken about, and the steps since
#: that velocity was taken (``drift_ref``, (5,)),
#: and how far that drift may go towards each wall (``wall_room`` [m], (4,))
VerletList = namedtuple(
    "VerletList",
    "nbr_start nbr_owner nbr_j hist pair_damp active kept sweep sweep_margin wall_hist "
    "wall_grains wall_mask wall_lo chunk_lo spill cross_k pos_build drift_ref wall_room "
    "half_skin",
)
#: the box [m]; periodic in x or with side walls
Cell = namedtuple("Cell", "width height periodic")
#: the plates' friction (granular_rt.dem.plates): whether it acts, mu_p, K / b [1/m], the
#: plates' velocity [m/s], the springs to the plates [m] (N, 2) and the per-grain normal
#: load [N] (N,)
Plates = namedtuple("Plates", "enabled friction load_per_radius velocity_x velocity_y hist load")
#: what each chunk reports per step: whether a grain moved half a skin about the common
#: drift, a bad grain and its kind, the largest squared predicted
#: and drift speeds relative to the common velocity, the largest overlap and its grain,
#: the force on each wall, the largest approach speed of the contacts closing (grain-grain,
#: grain-wall); and ``peaks``, the step loop's running maxima of the last three since they
#: were taken (:meth:`granular_rt.dem.DEM.take_peaks`)
ChunkOutputs = namedtuple(
    "ChunkOutputs",
    "rebuild bad_grain bad_kind speed2 drift2 overlap overlap_grain wall_force onset peaks",
)
#: all of a step's bundles (the contact law is the DEM's ``law``)
Bundles = namedtuple("Bundles", "grains body verlet_list law cell out plates")


def _fields(cls, source, names: dict | None = None):
    """``cls`` with each field read from ``source`` under its own name, or the one
    ``names`` gives it there (the DEM keeps some as private attributes)."""
    names = names or {}
    return cls(*(getattr(source, names.get(f, f)) for f in cls._fields))


def of(dem) -> Bundles:
    """The bundles of ``dem``'s arrays and settings of the moment."""
    p = dem.plates
    u = p.velocity if p else (0.0, 0.0)
    private = {
        f: f"_{f}"
        for f in (
            "pair_damp",
            "active",
            "sweep",
            "wall_mask",
            "wall_lo",
            "spill",
            "drift_ref",
            "wall_room",
        )
    } | {"kept": "_chunk_kept", "cross_k": "_cross_k"}
    return Bundles(
        grains=_fields(Grains, dem),
        body=BodyForces(
            dem.external_time,
            dem.has_external_force,
            dem.gravity[0],
            dem.gravity[1],
            dem.drag_rate,
        ),
        verlet_list=VerletList(
            **{f: getattr(dem, private.get(f, f)) for f in VerletList._fields[:-1]},
            half_skin=0.5 * dem.skin,
        ),
        law=dem.law,
        cell=Cell(dem.box.width, dem.box.height, dem.box.periodic_x),
        out=_fields(ChunkOutputs, dem, {f: f"_chunk_{f}" for f in ChunkOutputs._fields[:-1]}),
        plates=Plates(
            p is not None,
            p.friction if p else 0.0,
            p.load_per_radius if p else 0.0,
            float(u[0]),
            float(u[1]),
            dem.plate_hist,
            dem._plate_load,
        ),
    )
