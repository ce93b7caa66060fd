"""The pore fluid and its Darcy-scale closures as one object (:class:`FluidModel`): what the
coupling asks of the fluid between the grains' deposit and the pressure solve."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..config.sections import Fluid
from .closures import (
    conductivity,
    permeability,
    porosity_and_conductivity,
    porosity_from_area_fraction,
    rule_codes,
)

__all__ = ["FluidModel"]

_FLUID = Fluid()  # the config's defaults


@dataclass(frozen=True)
class FluidModel:
    """The fluid and its Darcy-scale closures.

    viscosity [Pa s]; compressible: ideal gas (absolute pressure) or incompressible liquid;
    grain_diameter: the d in the permeability [m]; mapping / closure: names from
    :data:`granular_rt.fluid.MAPPINGS` / :data:`~granular_rt.fluid.CLOSURES`; phi_max: porosity
    cap [1]; p_initial: initial absolute pressure of a gas [Pa]; density: rho_f [kg/m3] (the
    gas mass diagnostic); gap: the plate gap b of a Hele-Shaw cell whose plates hold the pore
    fluid back [m] (inf: a 2D cell without them). The defaults are the config's
    (:class:`granular_rt.config.Fluid`).
    """

    viscosity: float
    compressible: bool
    grain_diameter: float
    mapping: str = _FLUID.porosity_mapping
    closure: str = _FLUID.permeability_closure
    phi_max: float = _FLUID.porosity_max
    p_initial: float = _FLUID.pressure_initial
    density: float = _FLUID.density
    gap: float = math.inf

    @property
    def plate_resistance(self) -> float:
        """12 / b^2 [1/m2]: the plates' share of the pore fluid's resistance (0: no plates)."""
        return 12.0 / self.gap**2 if math.isfinite(self.gap) else 0.0

    @property
    def plate_drag(self) -> float:
        """12 mu / b^2 [Pa s/m2]: the plates' friction per unit volume and speed on fluid
        moving with the grains (0: no plates)."""
        return self.viscosity * self.plate_resistance

    @property
    def layer(self) -> float:
        """d / b, the share of the gap a ``hele_shaw`` monolayer fills (1 without the gap)."""
        return self.grain_diameter / self.gap if math.isfinite(self.gap) else 1.0

    def porosity(self, area_fraction):
        return porosity_from_area_fraction(area_fraction, self.mapping, self.phi_max, self.layer)

    def porosity_and_conductivity(self, area_fraction):
        """Phi and kappa / mu [m2/(Pa s)] per cell in one compiled pass (what
        :meth:`porosity` and :meth:`permeability` / viscosity give)."""
        s2 = np.ascontiguousarray(area_fraction, dtype=np.float64)
        phi = np.empty_like(s2)
        conductivity = np.empty_like(s2)
        mapping, closure = rule_codes(self.mapping, self.closure)
        porosity_and_conductivity(
            s2,
            mapping,
            self.layer,
            self.phi_max,
            self.grain_diameter,
            closure,
            self.viscosity,
            self.plate_resistance,
            phi,
            conductivity,
        )
        return phi, conductivity

    def permeability(self, porosity):
        """The grains' permeability kappa(Phi) [m2] (without the plates')."""
        return permeability(porosity, self.grain_diameter, self.closure)

    def conductivity(self, porosity):
        """kappa_e / mu [m2/(Pa s)] of the pore fluid, the plates' resistance included."""
        return conductivity(
            porosity, self.grain_diameter, self.viscosity, self.closure, self.plate_resistance
        )
