"""The DEM model: grain state, neighbour list and the step loop with its guards.

``DEM.step(n)`` advances n velocity-Verlet steps. Everything heavy happens in the numba
kernels of :mod:`forces`, :mod:`neighbors` and :mod:`integrate`, run step after step by
:func:`stepping.advance`; this class owns the arrays, rebuilds the Verlet list when the
kernels ask for it (:class:`~.verlet_list.VerletListUpkeep`) and turns their flags into
:class:`DEMError`.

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
from .neighbors import CellGrid
from .parameters import ContactLaw
from .plates import PlateFriction
from .stepping import STOP_BAD_STATE, STOP_OVERLAP, STOP_REBUILD, advance, drift, step_forces
from .verlet_list import VerletListUpkeep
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


class DEM(VerletListUpkeep):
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
            "_spill _chunk_overlap _chunk_overlap_grain _chunk_wall_force plate_hist peaks "
            "_drift_ref"
        ).split()
    )
    #: declared state that checkpoints written before it existed do not hold (restored as
    #: built: the plates' springs are zero without plate friction, the peaks zero; any
    #: common drift gives valid bounds, so the list's tests stay exact)
    CHECKPOINT_STATE_ADDED = ("plate_hist", "peaks", "_drift_ref")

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
        # the grains' common drift since the list's build [m], their mean drift velocity
        # [m/s] and the steps since it was taken: the rebuild test and the speed bounds are
        # taken about them (stepping.drift); how far the drift may go towards each wall [m]
        self._drift_ref = np.zeros(5)
        self._wall_room = np.full(4, np.inf)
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
        """Kick, drift and body forces; returns (a grain is bad, rebuild due, the bound on
        the squared speeds that pairs need, :func:`stepping.drift`)."""
        elapsed = self.time + dt - self.external_time
        return drift(bundles.of(self), elapsed, dt, kick_factor)

    def _contact_forces(self, spring_dt: float, speed2: float) -> float:
        """Contact and wall forces (:func:`stepping.step_forces`); tangential springs
        advance by v_t * spring_dt; speed2 [m2/s2] bounds the squared speed of the grains
        about their common velocity. Returns the largest overlap [m]."""
        return step_forces(speed2, self.dt, spring_dt, bundles.of(self))

    def _advance(self, n_steps: int, kick_factor: float) -> tuple[int, float, int, float]:
        """Up to n_steps steps in compiled code (:func:`stepping.advance`)."""
        return advance(
            n_steps, kick_factor, self.time, self.dt, self.max_overlap_allowed, bundles.of(self)
        )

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
        self._contact_forces(0.0, self._kick_drift(0.0, 0.0)[2])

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
                law.wall_k_n,
                law.wall_k_t,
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
