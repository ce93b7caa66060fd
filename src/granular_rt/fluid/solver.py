"""The interface of a pore fluid's pressure solver: what the coupling calls at each solve.

A fluid model is a subclass of :class:`PressureSolver`: it keeps ``pressure`` per cell [Pa],
declares the attributes that evolve (``CHECKPOINT_STATE``, :mod:`granular_rt.state`) and
brings the pressure from the grains' state at the last solve to the new one in
:meth:`PressureSolver.advance` (and, once, to the grains' first state in
:meth:`PressureSolver.start`). The coupling deposits the grains, computes each cell's
porosity, conductivity kappa / mu and grain velocity (:class:`CellState`) and applies the
seepage force from the pressure it gets back.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections import namedtuple

__all__ = ["PressureSolver", "CellState"]

#: the grains as the grid sees them at one solve: porosity [1], conductivity kappa / mu
#: [m2/(Pa s)] per cell, and the volume-weighted grain velocity (n_cells, 2) [m/s]
CellState = namedtuple("CellState", "porosity conductivity velocity")


class PressureSolver(ABC):
    """A pore fluid's pressure on the grid (module docstring)."""

    compressible: bool
    CHECKPOINT_STATE: tuple[str, ...]

    def start(self, conductivity, velocity) -> None:
        """The pressure at t = 0 from the grains' first state: kappa / mu per cell
        [m2/(Pa s)] and the grain velocity (n_cells, 2) [m/s]. By default the pressure it
        was made with stays (a gas at rest at its initial pressure)."""
        return None

    @abstractmethod
    def advance(self, dt: float, old: CellState, new: CellState, conductivity_of) -> None:
        """Bring the pressure from the grains' state ``old`` to ``new``, ``dt`` [s] after the
        last solve; ``conductivity_of(porosity)`` gives kappa / mu of any porosity field
        (a scheme that needs it between the two states). Raises FluidError or SolveFailed."""

    def mass(self, porosity=None) -> float:
        """The fluid's mass per unit depth over its reference density, sum(Phi P A) [Pa m2]
        for a gas; NaN where it is not tracked."""
        return math.nan
