"""Synthetic interfaces with known exponents, for validating the analysis (and yours).

Every generator takes a numpy ``Generator`` and returns profile datasets in the schema of
``profiles.nc`` (docs/design.md, section 5): one ``xarray.Dataset`` per replicate with
``density_profile(time, x)``, coordinates ``time`` [s] and ``x`` [m], and the attributes
``grain_diameter`` [m] and ``periodic`` (1 or 0). Lattice models use a lattice spacing of one
grain diameter and one time unit per second unless told otherwise.

- :func:`edwards_wilkinson`: 1+1 EW, every Fourier mode advanced exactly (Ornstein-Uhlenbeck):
  zeta = 1/2, z = 2, beta = 1/4.
- :func:`single_step`: the single-step growth model (KPZ class), random-sequential updates in
  real space: zeta = 1/2, z = 3/2, beta = 1/3.
- :func:`fractional_brownian`: fractional Brownian profiles of Hurst exponent H (exact,
  Davies-Harte), not periodic.
- :func:`family_vicsek_surrogate`: Gaussian profiles whose spectrum is
  S(k, t) = C (dk)^-(1+2 zeta) g(dk (t/tau)^(1/z)) for given grain sizes in metres and times in
  seconds (beta = zeta / z): the end-to-end test for the paper's exponents. The scaling
  function g is monotonic (a flat spectrum below the crossover, as the paper's) or, with
  ``low_k_exponent`` m > 0, peaked: S ~ k^m below the crossover, as in spectra whose long
  wavelengths are suppressed (our fingers' spectra peak at the finger scale).
- :func:`with_grain_noise`: white noise at the grain-noise floor of
  :func:`granular_rt.analysis.spectra.grain_noise_floor`, as a band of grains adds it.
- :func:`with_front`: a detachment front for such profiles, with a band that fills and a
  front that breaks through at given times, after which the profiles are noise: the living
  window's test (docs/analysis.md).
- :func:`banded_fields`: a ``fields.nc``-like solid fraction with a pack down to given front
  heights and a known sine in the band under each front: the front and profile tests'.
"""

from .fields import banded_fields, with_front, with_grain_noise
from .interfaces import (
    edwards_wilkinson,
    family_vicsek_surrogate,
    fractional_brownian,
    fv_spectrum,
    profile_dataset,
    single_step,
)

__all__ = [
    "banded_fields",
    "edwards_wilkinson",
    "single_step",
    "fractional_brownian",
    "family_vicsek_surrogate",
    "profile_dataset",
    "fv_spectrum",
    "with_front",
    "with_grain_noise",
]
