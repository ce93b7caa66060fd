"""2D -> 3D solid-fraction mapping and permeability closures (docs/design.md, section 3).

The 2D area fraction s2 of the disks is mapped to a 3D solid fraction s3, the porosity is
Phi = 1 - s3, clipped to [PHI_MIN, phi_max], and the permeability kappa(Phi) [m2] follows from
a closure. Between the plates of a Hele-Shaw cell a gap b apart the plates' friction on the
pore fluid adds to the grains' (``docs/fluid.md``, "The fluid in a Hele-Shaw gap"):

    1 / kappa_e = 1 / kappa(Phi) + 12 / (Phi b^2)        (the plate resistance r = 12 / b^2)

so that a clear gap has the Hele-Shaw permeability b^2 / 12. Each rule is written once, as a
scalar numba function; the public functions act elementwise on numpy arrays, and
:func:`porosity_and_conductivity` applies mapping and closure to a whole grid in one compiled
pass (the coupling calls it at every solve).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..config.choices import CLOSURES, MAPPINGS

__all__ = [
    "MAPPINGS",
    "CLOSURES",
    "PHI_MIN",
    "porosity_from_area_fraction",
    "permeability",
    "carman_kozeny",
    "stokes_permeability",
    "porosity_and_conductivity",
    "conductivity",
    "rule_codes",
    "GAP_FLOW_PHI_MAX",
]

#: the smallest porosity the mapping may return (a 2D fraction above ~1.1, reachable only
#: by overlapping deposits, would give a non-physical Phi <= 0)
PHI_MIN = 0.05

#: the porosity cap with the fluid in a Hele-Shaw gap: the plates bound a clear cell's
#: conductivity (b^2 / 12), so the cap need only keep 1 - Phi > 0; the grains' resistance it
#: leaves in a clear cell, 18 (1 - Phi) / d^2, is 1.5e-9 (b / d)^2 of the plates'
GAP_FLOW_PHI_MAX = 1.0 - 1e-9

# The mapping codes (MAPPINGS, granular_rt.config.choices) of the compiled rule
# :func:`_solid_fraction_3d`: equivalent_3d: s3 = 0.8574 s2^1.5, which maps the 2D hexagonal
# packing (0.9069) onto 3D fcc (0.7405); hele_shaw: s3 = (2/3) s2 (d / b), a monolayer of
# spheres between plates a gap b apart (b = d unless the gap flow gives another). The
# closure codes (CLOSURES): :func:`_permeability`.


@njit(inline="always", cache=True)
def _solid_fraction_3d(s2, mapping, layer):
    """s3 of s2 by the ``mapping`` code; ``layer`` = d / b, the monolayer's share of the gap
    (hele_shaw only)."""
    s2 = max(s2, 0.0)
    if mapping == 0:
        return 0.8574 * s2 * math.sqrt(s2)
    if mapping == 1:
        return (2.0 / 3.0) * s2 * layer
    return math.nan  # (an unknown code: the solve refuses the non-finite porosity)


@njit(inline="always", cache=True)
def _porosity(s2, mapping, layer, phi_max):
    return min(max(1.0 - _solid_fraction_3d(s2, mapping, layer), PHI_MIN), phi_max)


@njit(inline="always", cache=True)
def _carman_kozeny(phi, d):
    solid = 1.0 - phi
    return (d * d / 180.0) * (phi * phi * phi) / (solid * solid)


@njit(inline="always", cache=True)
def _stokes(phi, d):
    return d * d * phi / (18.0 * (1.0 - phi))


@njit(inline="always", cache=True)
def _permeability(phi, d, closure):
    """carman_kozeny_stokes: min(Carman-Kozeny, Stokes), Carman-Kozeny in packs and the
    single-grain Stokes drag when dilute (where Carman-Kozeny would make the drag per grain
    vanish); carman_kozeny: Carman-Kozeny alone."""
    ck = _carman_kozeny(phi, d)
    if closure == 0:
        return min(ck, _stokes(phi, d))
    if closure == 1:
        return ck
    return math.nan  # (an unknown code: the solve refuses the non-finite permeability)


@njit(inline="always", cache=True)
def _conductivity(phi, d, closure, viscosity, plate_resistance):
    """kappa / mu [m2/(Pa s)]; with a plate resistance r = 12 / b^2 > 0 [1/m2] the Hele-Shaw
    combination kappa_e = 1 / (1 / kappa + r / Phi)."""
    kappa = _permeability(phi, d, closure)
    if plate_resistance > 0.0:
        kappa = 1.0 / (1.0 / kappa + plate_resistance / phi)
    return kappa / viscosity


@njit(cache=True)
def _porosity_array(s2, mapping, layer, phi_max, out):
    for c in range(s2.size):
        out[c] = _porosity(s2[c], mapping, layer, phi_max)


@njit(cache=True)
def _conductivity_array(phi, d, closure, viscosity, plate_resistance, out):
    for c in range(phi.size):
        out[c] = _conductivity(phi[c], d, closure, viscosity, plate_resistance)


@njit(cache=True)
def _permeability_array(phi, d, closure, out):
    for c in range(phi.size):
        out[c] = _permeability(phi[c], d, closure)


@njit(cache=True)
def _stokes_array(phi, d, out):
    for c in range(phi.size):
        out[c] = _stokes(phi[c], d)


@njit(cache=True)
def porosity_and_conductivity(
    s2, mapping, layer, phi_max, d, closure, viscosity, plate_resistance, phi, conductivity
):
    """One pass over the cells: Phi from s2 (``mapping`` code, monolayer share ``layer`` =
    d / b, cap phi_max) and kappa(Phi) / mu [m2/(Pa s)] (``closure`` code, grains of diameter
    d [m], viscosity [Pa s], plate resistance 12 / b^2 [1/m2], 0 without plates), written into
    ``phi`` and ``conductivity``."""
    for c in range(s2.size):
        p = _porosity(s2[c], mapping, layer, phi_max)
        phi[c] = p
        conductivity[c] = _conductivity(p, d, closure, viscosity, plate_resistance)


def _code(table, name, what):
    try:
        return table[name]
    except KeyError:
        raise ValueError(f"{what} {name!r}: must be one of {list(table)}") from None


def rule_codes(mapping: str, closure: str) -> tuple[int, int]:
    """The compiled codes of a mapping and a closure name (ValueError naming the choices)."""
    return (
        _code(MAPPINGS, mapping, "porosity mapping"),
        _code(CLOSURES, closure, "permeability closure"),
    )


def _elementwise(kernel, x, *args):
    """kernel(flat x, *args, flat out) over an array or scalar, keeping x's shape."""
    a = np.asarray(x, dtype=np.float64)
    out = np.empty(a.shape)
    kernel(np.ascontiguousarray(a).reshape(-1), *args, out.reshape(-1))
    return out[()] if out.ndim == 0 else out


def porosity_from_area_fraction(
    s2, mapping: str = "equivalent_3d", phi_max: float = 0.99, layer: float = 1.0
):
    """Porosity Phi = 1 - s3(s2), clipped to [PHI_MIN, phi_max] (``layer`` = d / b: the
    share of the gap a hele_shaw monolayer fills)."""
    code = _code(MAPPINGS, mapping, "porosity mapping")
    return _elementwise(_porosity_array, s2, code, float(layer), float(phi_max))


def carman_kozeny(phi, d):
    """Carman-Kozeny permeability d^2 Phi^3 / (180 (1 - Phi)^2) [m2]."""
    return _elementwise(_permeability_array, phi, float(d), CLOSURES["carman_kozeny"])


def stokes_permeability(phi, d):
    """d^2 Phi / (18 (1 - Phi)) [m2]: the seepage force -V grad P / (1 - Phi) of a grain
    then equals the Stokes drag 3 pi mu d (u - v) on its velocity u relative to the fluid's v."""
    return _elementwise(_stokes_array, phi, float(d))


def conductivity(
    phi, d, viscosity, closure: str = "carman_kozeny_stokes", plate_resistance: float = 0.0
):
    """kappa(Phi) / mu [m2/(Pa s)]; with ``plate_resistance`` = 12 / b^2 [1/m2] the
    permeability of a Hele-Shaw gap's pore fluid, 1 / (1 / kappa + 12 / (Phi b^2))."""
    code = _code(CLOSURES, closure, "permeability closure")
    return _elementwise(
        _conductivity_array, phi, float(d), code, float(viscosity), float(plate_resistance)
    )


def permeability(phi, d, closure: str = "carman_kozeny_stokes"):
    """Permeability kappa(Phi) [m2] for grains of diameter d [m] by the named closure."""
    code = _code(CLOSURES, closure, "permeability closure")
    return _elementwise(_permeability_array, phi, float(d), code)
