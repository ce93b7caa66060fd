"""Darcy-scale pore fluid: deposition of grains on the pressure grid, 2D -> 3D porosity,
permeability closures, and the compressible (Crank-Nicolson) and incompressible (multigrid)
pressure solvers. The coupling to the grains is :mod:`granular_rt.coupling`."""

from ..errors import FluidError
from .closures import CLOSURES, MAPPINGS, permeability, porosity_from_area_fraction
from .compressible import ATMOSPHERE, CompressibleSolver
from .deposition import GrainDeposit, deposit
from .grid import PressureGrid
from .incompressible import IncompressibleSolver
from .linear import SolveFailed
from .solver import CellState, PressureSolver

__all__ = [
    "ATMOSPHERE",
    "CLOSURES",
    "MAPPINGS",
    "CellState",
    "CompressibleSolver",
    "FluidError",
    "GrainDeposit",
    "IncompressibleSolver",
    "PressureGrid",
    "PressureSolver",
    "SolveFailed",
    "deposit",
    "permeability",
    "porosity_from_area_fraction",
]
