"""2D discrete-element engine (numba): disks with sphere mass, spring-dashpot contacts."""

from .engine import DEM, Box, DEMError, sphere_inertia, sphere_mass
from .parameters import (
    ContactLaw,
    contact_time,
    damping_ratio,
    stiffness_for_impact,
    stiffness_for_overlap,
)
from .plates import PlateFriction

__all__ = [
    "DEM",
    "Box",
    "DEMError",
    "ContactLaw",
    "PlateFriction",
    "contact_time",
    "damping_ratio",
    "stiffness_for_impact",
    "stiffness_for_overlap",
    "sphere_mass",
    "sphere_inertia",
]
