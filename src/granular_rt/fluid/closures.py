"""2D -> 3D solid-fraction mapping and permeability closures (DESIGN section 3).

The 2D area fraction s2 of the disks is mapped to a 3D solid fraction s3, the porosity is
Phi = 1 - s3, clipped to [PHI_MIN, phi_max], and the permeability kappa(Phi) [m2] follows from
a closure. All functions act elementwise on numpy arrays.
"""

from __future__ import annotations

import numpy as np

__all__ = ["MAPPINGS", "CLOSURES", "PHI_MIN", "porosity_from_area_fraction", "permeability",
           "carman_kozeny", "stokes_permeability"]

#: the smallest porosity the mapping may return (a 2D fraction above ~1.1, reachable only
#: by overlapping deposits, would give a non-physical Phi <= 0)
PHI_MIN = 0.05


def _equivalent_3d(s2):
    """s3 = 0.8574 s2^1.5: maps the 2D hexagonal packing (0.9069) onto 3D fcc (0.7405)."""
    s2 = np.maximum(s2, 0.0)
    return 0.8574 * s2 * np.sqrt(s2)


def _hele_shaw(s2):
    """s3 = (2/3) s2: a monolayer of spheres between plates one diameter apart."""
    return (2.0 / 3.0) * np.maximum(s2, 0.0)


MAPPINGS = {"equivalent_3d": _equivalent_3d, "hele_shaw": _hele_shaw}


def porosity_from_area_fraction(s2, mapping: str = "equivalent_3d", phi_max: float = 0.99):
    """Porosity Phi = 1 - s3(s2), clipped to [PHI_MIN, phi_max]."""
    try:
        rule = MAPPINGS[mapping]
    except KeyError:
        raise ValueError(f"porosity mapping {mapping!r}: must be one of {list(MAPPINGS)}") \
            from None
    return np.clip(1.0 - rule(np.asarray(s2, dtype=np.float64)), PHI_MIN, phi_max)


def carman_kozeny(phi, d):
    """Carman-Kozeny permeability d^2 Phi^3 / (180 (1 - Phi)^2) [m2]."""
    phi = np.asarray(phi, dtype=np.float64)
    solid = 1.0 - phi
    return (d * d / 180.0) * (phi * phi * phi) / (solid * solid)


def stokes_permeability(phi, d):
    """d^2 Phi / (18 (1 - Phi)) [m2]: the seepage force -V grad P / (1 - Phi) of a grain
    then equals the Stokes drag 3 pi mu d (u - v) on its velocity u relative to the fluid's v."""
    phi = np.asarray(phi, dtype=np.float64)
    return d * d * phi / (18.0 * (1.0 - phi))


def _carman_kozeny_stokes(phi, d):
    """min(Carman-Kozeny, Stokes): Carman-Kozeny in packs, single-grain Stokes drag when
    dilute (where Carman-Kozeny would make the drag per grain vanish)."""
    return np.minimum(carman_kozeny(phi, d), stokes_permeability(phi, d))


CLOSURES = {"carman_kozeny_stokes": _carman_kozeny_stokes, "carman_kozeny": carman_kozeny}


def permeability(phi, d, closure: str = "carman_kozeny_stokes"):
    """Permeability kappa(Phi) [m2] for grains of diameter d [m] by the named closure."""
    try:
        rule = CLOSURES[closure]
    except KeyError:
        raise ValueError(f"permeability closure {closure!r}: must be one of "
                         f"{list(CLOSURES)}") from None
    return rule(phi, d)
