"""The upkeep of the DEM's Verlet list: its builds (with each pair's tangential spring carried
over and the grains re-sorted for locality), its split into the threads' chunks, and the
arrays that follow from it, again after a checkpoint is restored. Mixed into
:class:`~.engine.DEM`, whose arrays it works on.
"""

from __future__ import annotations

import numpy as np

from .neighbors import (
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

__all__ = ["VerletListUpkeep"]


class VerletListUpkeep:
    """The Verlet list's methods of :class:`~.engine.DEM` (they use its grains, box, law,
    skin, chunk count and cell grid)."""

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
        self._drift_ref[:2] = 0.0  # the common drift counts from the build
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
                self.pos,
                self.radius,
                self.nbr_start,
                self.nbr_j,
                self.box.width,
                self.box.periodic_x,
            )
            if self.n_chunks > 1
            else None
        )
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
            self._wall_room,
        )
        self.wall_grains = np.flatnonzero(mask)
        self._wall_mask = mask[self.wall_grains]
        self._wall_lo = np.searchsorted(self.wall_grains, self.chunk_lo)
        return mask
