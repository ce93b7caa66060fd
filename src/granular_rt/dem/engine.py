"""The DEM model: grain state, neighbour list and the step loop with its guards.

``DEM.step(n)`` advances n velocity-Verlet steps. Everything heavy happens in the numba
kernels of :mod:`forces`, :mod:`neighbors` and :mod:`integrate`, run step after step by
:func:`stepping.advance`; this class owns the arrays, rebuilds the Verlet list when the
kernels ask for it and turns their flags into :class:`DEMError`.

Grains are split into ``n_chunks`` contiguous chunks (one per thread). For a fixed chunk
count the arithmetic is identical whatever the scheduling, so runs are bit-reproducible;
a different thread count changes the summation order of a few forces (last-bit
differences that chaotic granular dynamics amplify).
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from ..errors import DEMError
from . import bundles
from .integrate import BAD_NONFINITE, BAD_OUTSIDE, kick
from .neighbors import (
    CellGrid,
    balanced_chunks,
    bin_grains,
    build_neighbour_list,
    clear_far_wall_history,
    contacts_per_grain,
    crossing_entries,
    list_companions,
    locality_order,
    transfer_history,
)
from .parameters import ContactLaw
from .plates import PlateFriction
from .stepping import STOP_BAD_STATE, STOP_OVERLAP, STOP_REBUILD, advance, drift, step_forces
from .walls import elastic_energy

__all__ = ["Box", "DEM", "DEMError", "sphere_mass", "sphere_inertia"]

#: the margin of the kept pairs over the step's reach, per skin (docs/notes/dem-performance.md)
SWEEP_MARGIN_PER_SKIN = 0.1


@dataclass(frozen=True)
class Box:
    """The closed cell [0, width] x [0, height] [m]; side walls absent if periodic in x."""

    width: float
    height: float
    periodic_x: bool = False


def sphere_mass(diameter: np.ndarray, density: float) -> np.ndarray:
    """Mass [kg] of spheres of the given diameters [m]."""
    return density * np.pi * diameter**3 / 6.0


def sphere_inertia(mass: np.ndarray, diameter: np.ndarray) -> np.ndarray:
    """Moment of inertia [kg m^2] of solid spheres, I = m d^2 / 10."""
    return mass * diameter**2 / 10.0


class DEM:
    """2D disks with the mass and inertia of spheres in a box, velocity-Verlet stepping.

    Parameters
    ----------
    pos, vel : (N, 2) positions [m] and velocities [m/s]; omega : (N,) spins [rad/s].
    diameter : (N,) grain diameters [m]; grain_density, fluid_density [kg/m3].
    box : the cell; law : contact parameters; dt : time step [s].
    gravity : (gx, gy) [m/s2]; skin : Verlet skin [m]; max_overlap : guard [m].
    threads : numba threads and chunk count (None: numba's default).
    drag_rate : background damping rate [1/s] (preparation only; 0 for physics).
    plates : the friction of a Hele-Shaw cell's plates (None: a 2D cell without it;
    :mod:`granular_rt.dem.plates`).
    """

    #: what a checkpoint holds (granular_rt.state): the grains, the external force, the
    #: Verlet list with its springs and chunks, the last force evaluation's diagnostics, the
    #: counters. The rest follows from the configuration and from these
    #: (:meth:`derive_list_arrays`), or is scratch that every step overwrites.
    CHECKPOINT_STATE = tuple(
        (
            "pos vel omega diameter radius mass inertia inv_mass inv_inertia buoyant_mass "
            "external_force external_drag external_force_rate external_time has_external_force "
            "vel_pred omega_pred force torque wall_hist gravity grain_id time step_count "
            "n_rebuilds n_sorts lag _lag_sorted nbr_start nbr_j hist pos_build chunk_lo _cross_k "
            "_spill _chunk_overlap _chunk_overlap_grain _chunk_wall_force plate_hist peaks"
        ).split()
    )
    #: declared state that checkpoints written before it existed do not hold (restored as
    #: built: the plates' springs are zero without plate friction, the peaks zero)
    CHECKPOINT_STATE_ADDED = ("plate_hist", "peaks")

    def __init__(
        self,
        pos,
        vel,
        omega,
        diameter,
        *,
        grain_density,
        fluid_density,
        box: Box,
        law: ContactLaw,
        dt: float,
        gravity=(0.0, -9.81),
        skin: float,
        max_overlap: float,
        threads: int | None = None,
        drag_rate: float = 0.0,
        plates: PlateFriction | None = None,
    ):
        self.pos = np.ascontiguousarray(pos, dtype=np.float64).copy()
        n = self.pos.shape[0]
        self.vel = np.ascontiguousarray(vel, dtype=np.float64).reshape(n, 2).copy()
        self.omega = np.ascontiguousarray(omega, dtype=np.float64).reshape(n).copy()
        self.diameter = np.ascontiguousarray(diameter, dtype=np.float64).reshape(n).copy()
        self.radius = 0.5 * self.diameter
        self.mass = sphere_mass(self.diameter, grain_density)
        self.inertia = sphere_inertia(self.mass, self.diameter)
        self.inv_mass = 1.0 / self.mass
        self.inv_inertia = 1.0 / self.inertia
        self.buoyant_mass = self.mass * (1.0 - fluid_density / grain_density)
        self.external_force = np.zeros((n, 2))
        # velocity coefficient of the external force [kg/s]: F_ext - external_drag * v
        self.external_drag = np.zeros(n)
        # its rate of change [N/s]: the force applied at time t is external_force +
        # external_force_rate (t - external_time) (a coupling's trend between solves)
        self.external_force_rate = np.zeros((n, 2))
        self.external_time = 0.0
        # set True once external_force is filled (e.g. by the fluid coupling)
        self.has_external_force = False
        self.vel_pred = self.vel.copy()
        self.omega_pred = self.omega.copy()
        self.force = np.zeros((n, 2))
        self.torque = np.zeros(n)
        self.wall_hist = np.zeros((n, 4, 2))
        self.plates = plates
        self.plate_hist = np.zeros((n, 2))  # springs to the plates [m]
        self._plate_load = np.zeros(n)  # the normal load on the plates' bound [N]
        self.box = box
        self.law = law
        self.dt = float(dt)
        self.gravity = np.asarray(gravity, dtype=np.float64).copy()
        self.skin = float(skin)
        # the pairs within reach are kept with this margin [m] and swept again only when the
        # grains' travel since has used it up (stepping.sweep_due)
        self.sweep_margin = SWEEP_MARGIN_PER_SKIN * self.skin
        # (the reach they were kept with [m], the largest travel since [m], a sweep due,
        # the sweeps so far)
        self._sweep = np.array([0.0, 0.0, 1.0, 0.0])
        self.max_overlap_allowed = float(max_overlap)
        self.drag_rate = float(drag_rate)
        self.threads = int(threads) if threads else numba.get_num_threads()
        self.n_chunks = self.threads
        self.time = 0.0
        self.step_count = 0
        self.n_rebuilds = 0
        self.n_sorts = 0
        self.grain_id = np.arange(n, dtype=np.int64)
        self.lag = 0
        self._lag_sorted = None
        self.d_ref = float(np.mean(self.diameter)) if n else 1.0
        self._chunk_rebuild = np.zeros(self.n_chunks, dtype=np.int64)
        self._chunk_bad_grain = np.zeros(self.n_chunks, dtype=np.int64)
        self._chunk_bad_kind = np.zeros(self.n_chunks, dtype=np.int64)
        self._chunk_speed2 = np.zeros(self.n_chunks)
        self._chunk_drift2 = np.zeros(self.n_chunks)
        self._chunk_overlap = np.zeros(self.n_chunks)
        self._chunk_overlap_grain = np.zeros(self.n_chunks, dtype=np.int64)
        self._chunk_wall_force = np.zeros((self.n_chunks, 4, 2))
        self._chunk_onset = np.zeros((self.n_chunks, 2))
        # since the last take_peaks: the largest overlap [m], the largest approach speeds
        # [m/s] of closing grain-grain and grain-wall contacts
        self.peaks = np.zeros(3)
        cutoff = 2.0 * float(self.radius.max(initial=0.0)) + self.skin
        self.grid = CellGrid(box.width, box.height, cutoff, box.periodic_x)
        self._cell_start = np.zeros(self.grid.ncx * self.grid.ncy + 1, dtype=np.int64)
        self._cell_grains = np.zeros(n, dtype=np.int64)
        self.nbr_start = np.zeros(n + 1, dtype=np.int64)
        self.nbr_j = np.zeros(0, dtype=np.int32)
        self.hist = np.zeros((0, 2))
        self._check_state(self.pos, "initial state")
        self.rebuild()
        self._evaluate_forces()

    # -- neighbour list ------------------------------------------------------------------
    # per-grain arrays, renumbered together when grains are re-sorted for locality
    _PER_GRAIN = tuple(
        (
            "pos vel omega vel_pred omega_pred diameter radius mass inertia inv_mass inv_inertia "
            "buoyant_mass external_force external_drag external_force_rate force torque wall_hist "
            "plate_hist grain_id"
        ).split()
    )

    def rebuild(self) -> None:
        """Rebuild the Verlet list, carrying each pair's tangential spring over.

        Grains are renumbered row by row when the list shows that neighbours have drifted
        apart in memory (the largest index gap between partners more than doubled since the
        first build or the last sort): flowing grains would otherwise scatter the force
        loop's memory accesses. ``grain_id`` keeps each grain's original number; arrays
        indexed by grain (``external_force`` included) are renumbered with the grains.
        """
        g = self.grid
        n = self.n_grains
        old_index = np.arange(n, dtype=np.int64)
        resort = self._lag_sorted is not None and self.lag > 2 * self._lag_sorted + 64
        if resort:
            old_index = locality_order(self.pos, g.ncx, g.ncy, g.cw, g.ch)
            for name in self._PER_GRAIN:
                setattr(self, name, np.ascontiguousarray(getattr(self, name)[old_index]))
            self.n_sorts += 1
        bin_grains(self.pos, g.ncx, g.ncy, g.cw, g.ch, self._cell_start, self._cell_grains)
        nbr_start, nbr_j, counts = build_neighbour_list(
            self.pos,
            self.radius,
            self.skin,
            self.box.width,
            self.box.periodic_x,
            g,
            self._cell_start,
            self._cell_grains,
        )
        hist = np.empty((nbr_j.size, 2))
        transfer_history(self.nbr_start, self.nbr_j, self.hist, nbr_start, nbr_j, hist, old_index)
        self.nbr_start, self.nbr_j, self.hist = nbr_start, nbr_j, hist
        self.pos_build = self.pos.copy()
        self._balance_chunks()
        clear_far_wall_history(self.derive_list_arrays(), self.wall_hist)
        self.lag = int(np.max(nbr_j - self.nbr_owner)) if nbr_j.size else 0
        if self._lag_sorted is None or resort:
            self._lag_sorted = self.lag  # the reference: right after the first build or sort
        self._chunk_crossings()
        self.n_rebuilds += 1

    def _balance_chunks(self) -> None:
        """Cut the grains into this engine's chunks, balanced by the list's work."""
        contacts = (
            contacts_per_grain(
                self.pos, self.radius, self.nbr_start, self.nbr_j, self.box.width,
                self.box.periodic_x,
            )
            if self.n_chunks > 1
            else None
        )  # fmt: skip
        self.chunk_lo = balanced_chunks(self.nbr_start, self.n_chunks, contacts)

    def _chunk_crossings(self) -> None:
        """The list entries whose partner lies in a later chunk, and their reaction store
        (after :meth:`derive_list_arrays`, which gives the entries' owners)."""
        self._cross_k = crossing_entries(self.nbr_owner, self.nbr_j, self.chunk_lo)
        self._spill = np.zeros((self.nbr_j.size if self.n_chunks > 1 else 0, 3))

    def restored(self) -> int:
        """Make a restored state consistent with this engine's thread count: derive the
        list's arrays (:meth:`derive_list_arrays`) and, where the checkpoint was written with
        another number of chunks (another ``numerics.threads``, or null threads on a machine
        with another core count), split the list again into this engine's chunks, folding the
        last force evaluation's per-chunk diagnostics into the first. Between steps the
        chunk-crossing reactions are already added (``_spill`` is zero), so the grains' state
        is unchanged; the run continues as one that used this thread count from here.
        Returns the checkpoint's chunk count."""
        saved_chunks = self.chunk_lo.size - 1
        if saved_chunks != self.n_chunks:
            self._balance_chunks()
            worst = int(np.argmax(self._chunk_overlap)) if self._chunk_overlap.size else 0
            overlap = np.zeros(self.n_chunks)
            overlap_grain = np.zeros(self.n_chunks, dtype=np.int64)
            wall_force = np.zeros((self.n_chunks, 4, 2))
            if self._chunk_overlap.size:
                overlap[0] = self._chunk_overlap[worst]
                overlap_grain[0] = self._chunk_overlap_grain[worst]
                wall_force[0] = self._chunk_wall_force.sum(axis=0)
            self._chunk_overlap, self._chunk_overlap_grain = overlap, overlap_grain
            self._chunk_wall_force = wall_force
            self._chunk_onset = np.zeros((self.n_chunks, 2))
        self.derive_list_arrays()
        if saved_chunks != self.n_chunks:
            self._chunk_crossings()
        return saved_chunks

    def derive_list_arrays(self) -> np.ndarray:
        """The arrays that follow from the list, its build positions and the chunks: each
        entry's owner, the pairs' damping constants and the wall flags. Called by
        :meth:`rebuild`, and after a state is restored (a checkpoint written before these
        arrays existed holds the list without them). Returns the flags (N,) uint8, bit w
        set where a grain was within a skin of wall w (bottom, top, left, right) at the
        build (:func:`neighbors.list_companions`)."""
        m = self.nbr_j.size
        self.nbr_owner = np.empty(m, dtype=np.int32)
        self._active = np.empty(m, dtype=np.uint32)
        self._chunk_kept = np.zeros(self.n_chunks, dtype=np.int64)
        self._sweep_again()
        self._pair_damp = np.empty((m, 2))
        mask = np.empty(self.n_grains, dtype=np.uint8)
        list_companions(
            self.nbr_start,
            self.nbr_j,
            self.inv_mass,
            self.law.damp,
            self.dt,
            self.pos_build,
            self.radius,
            self.skin,
            self.box.width,
            self.box.height,
            self.box.periodic_x,
            self.nbr_owner,
            self._pair_damp,
            mask,
        )
        self.wall_grains = np.flatnonzero(mask)
        self._wall_mask = mask[self.wall_grains]
        self._wall_lo = np.searchsorted(self.wall_grains, self.chunk_lo)
        return mask

    # -- stepping ------------------------------------------------------------------------
    def set_external_force(self, fill):
        """Let ``fill(force, drag, rate)`` write, in place and in the grains' current order,
        the external force on each grain [N] (N, 2), its velocity coefficient [kg/s] (N,)
        (the force is F - drag v) and its rate of change [N/s] (N, 2); they apply from the
        current time on. Returns what ``fill`` returns."""
        out = fill(self.external_force, self.external_drag, self.external_force_rate)
        self.external_time = self.time
        self.has_external_force = True
        return out

    def _kick_drift(self, dt: float, kick_factor: float) -> tuple[bool, bool, float]:
        """Kick, drift and body forces; returns (a grain is bad, rebuild due, max speed^2)."""
        b = bundles
        elapsed = self.time + dt - self.external_time
        return drift(b.grains(self), b.body_forces(self), b.verlet_list(self), b.cell(self),
                     b.chunk_outputs(self), elapsed, dt, kick_factor)  # fmt: skip

    def _contact_forces(self, spring_dt: float, speed2: float) -> float:
        """Contact and wall forces (:func:`stepping.step_forces`); tangential springs
        advance by v_t * spring_dt; speed2 [m2/s2] bounds the grains' squared speed.
        Returns the largest overlap [m]."""
        b = bundles
        return step_forces(speed2, self.dt, spring_dt, b.grains(self), b.verlet_list(self),
                           b.contact_params(self.law), b.cell(self), b.chunk_outputs(self),
                           b.plates(self))  # fmt: skip

    def _advance(self, n_steps: int, kick_factor: float) -> tuple[int, float, int, float]:
        """Up to n_steps steps in compiled code (:func:`stepping.advance`)."""
        b = bundles
        return advance(n_steps, kick_factor, self.time, self.dt, self.max_overlap_allowed,
                       b.grains(self), b.body_forces(self), b.verlet_list(self),
                       b.contact_params(self.law), b.cell(self), b.chunk_outputs(self),
                       b.plates(self))  # fmt: skip

    def _sweep_again(self) -> None:
        """The pairs within reach are swept again before the next forces (after a list
        rebuild, or a state set from outside)."""
        self._sweep[2] = 1.0

    @property
    def n_sweeps(self) -> int:
        """Sweeps of the pairs within reach so far (at most one per force evaluation)."""
        return int(self._sweep[3])

    def _evaluate_forces(self) -> None:
        """Forces and torques at the current state, without advancing time or springs
        (after a change of gravity, external force or state from outside)."""
        self._sweep_again()
        speed2 = self._kick_drift(0.0, 0.0)[2]
        self._contact_forces(0.0, speed2)

    def set_plates(self, plates: PlateFriction | None) -> None:
        """Let the plates' friction act from now on (None: no more), springs from zero."""
        self.plates = plates
        self.plate_hist[:] = 0.0
        self._evaluate_forces()

    def set_gravity(self, gravity) -> None:
        """Change gravity (e.g. turn the cell over) and re-evaluate the forces."""
        self.gravity[:] = gravity
        self._evaluate_forces()

    def step(self, n_steps: int = 1) -> None:
        """Advance ``n_steps`` velocity-Verlet steps; raises DEMError if a guard trips."""
        if n_steps <= 0:
            return
        numba.set_num_threads(min(self.threads, numba.config.NUMBA_NUM_THREADS))
        done = 0
        kick_factor = 0.5  # the opening half kick; later steps fuse two half kicks
        while done < n_steps:
            steps, self.time, stop, speed2 = self._advance(n_steps - done, kick_factor)
            self.step_count += steps
            done += steps
            kick_factor = 1.0
            if stop == STOP_BAD_STATE:
                self._raise_bad_state()
            if stop == STOP_REBUILD:  # the step is drifted: rebuild, then its forces
                self.rebuild()
                if self._contact_forces(self.dt, speed2) > self.max_overlap_allowed:
                    stop = STOP_OVERLAP
            if stop == STOP_OVERLAP:
                self._raise_overlap()
        kick(
            self.vel,
            self.omega,
            self.force,
            self.torque,
            self.inv_mass,
            self.inv_inertia,
            0.5 * self.dt,
            self.chunk_lo,
        )

    # -- guards --------------------------------------------------------------------------
    def _where(self) -> str:
        return f"step {self.step_count} (t = {self.time:.6g} s)"

    def _raise_bad_state(self) -> None:
        c = int(np.argmax(self._chunk_bad_grain >= 0))
        i = int(self._chunk_bad_grain[c])
        x, y = self.pos[i]
        if self._chunk_bad_kind[c] == BAD_NONFINITE:
            raise DEMError(
                f"{self._where()}: grain {i} has a non-finite state: position "
                f"({x:.6g}, {y:.6g}) m, velocity ({self.vel[i, 0]:.6g}, "
                f"{self.vel[i, 1]:.6g}) m/s, spin {self.omega[i]:.6g} rad/s"
            )
        assert self._chunk_bad_kind[c] == BAD_OUTSIDE
        raise DEMError(
            f"{self._where()}: grain {i} left the box: position ({x:.6g}, "
            f"{y:.6g}) m, box [0, {self.box.width:.6g}] x [0, "
            f"{self.box.height:.6g}] m"
        )

    def _raise_overlap(self) -> None:
        c = int(np.argmax(self._chunk_overlap))
        i = int(self._chunk_overlap_grain[c])
        raise DEMError(
            f"{self._where()}: grain {i} has an overlap of "
            f"{self._chunk_overlap[c] / self.d_ref:.4g} d, above the allowed "
            f"{self.max_overlap_allowed / self.d_ref:.4g} d "
            "(numerics.max_overlap): the time step is too large or the contacts "
            "too soft for these impact speeds"
        )

    @staticmethod
    def _check_state(pos: np.ndarray, what: str) -> None:
        if not np.all(np.isfinite(pos)):
            i = int(np.argmax(~np.all(np.isfinite(pos), axis=1)))
            raise DEMError(f"{what}: grain {i} has a non-finite position {pos[i]}")

    # -- diagnostics ---------------------------------------------------------------------
    @property
    def n_grains(self) -> int:
        return self.pos.shape[0]

    def kinetic_energy(self) -> float:
        """Translational plus rotational kinetic energy [J]."""
        return float(
            0.5 * np.sum(self.mass * np.sum(self.vel**2, axis=1))
            + 0.5 * np.sum(self.inertia * self.omega**2)
        )

    def elastic_energy(self) -> float:
        """Energy stored in the contact springs [J]."""
        law = self.law
        return float(
            elastic_energy(
                self.pos,
                self.radius,
                self.nbr_start,
                self.nbr_j,
                self.hist,
                self.wall_hist,
                self.box.width,
                self.box.height,
                self.box.periodic_x,
                law.k_n,
                law.k_t,
                law.k_n_wall,
                law.k_t_wall,
            )
        )

    def wall_forces(self) -> np.ndarray:
        """Force the grains exert on each wall (bottom, top, left, right), (4, 2) [N]."""
        return self._chunk_wall_force.sum(axis=0)

    def max_overlap(self) -> float:
        """Largest overlap [m] at the last force evaluation."""
        return float(self._chunk_overlap.max())

    def take_peaks(self) -> tuple[float, float, float]:
        """The largest overlap [m] and the largest normal approach speeds [m/s] of the
        grain-grain and grain-wall contacts that closed, over every force evaluation since
        the last call (or the start); resets them."""
        overlap, pair, wall = (float(v) for v in self.peaks)
        self.peaks[:] = 0.0
        return overlap, pair, wall

    def contact_count(self) -> int:
        """Number of grain-grain pairs in contact."""
        i = np.repeat(np.arange(self.n_grains), np.diff(self.nbr_start))
        d = self.pos[self.nbr_j] - self.pos[i]
        if self.box.periodic_x:
            d[:, 0] -= self.box.width * np.rint(d[:, 0] / self.box.width)
        gap = np.hypot(d[:, 0], d[:, 1]) - self.radius[i] - self.radius[self.nbr_j]
        return int(np.count_nonzero(gap < 0.0))

    def memory_bytes(self) -> int:
        """Bytes held by the model's arrays."""
        return int(sum(a.nbytes for a in vars(self).values() if isinstance(a, np.ndarray)))
