"""Interfaces with known exponents, as profile datasets (the generators of
:mod:`granular_rt.testing`: Edwards-Wilkinson, single-step, fractional Brownian profiles and
the Family-Vicsek surrogate)."""

from __future__ import annotations

import numpy as np
import xarray as xr
from numba import njit

from ..cf import time_coord

__all__ = [
    "edwards_wilkinson",
    "single_step",
    "fractional_brownian",
    "family_vicsek_surrogate",
    "profile_dataset",
    "fv_spectrum",
]


def profile_dataset(
    profiles: np.ndarray, times, dx: float, grain_diameter: float, periodic: bool, **attrs
) -> xr.Dataset:
    """A profiles.nc-schema dataset from an array (time, x)."""
    profiles = np.asarray(profiles, dtype=np.float64)
    n = profiles.shape[-1]
    ds = xr.Dataset(
        {
            "density_profile": (
                ("time", "x"),
                profiles,
                {"units": "1", "long_name": "profile under the front"},
            )
        },
        coords={
            "time": time_coord(times, "time"),
            "x": (
                "x",
                (np.arange(n) + 0.5) * dx,
                {"units": "m", "long_name": "horizontal position"},
            ),
        },
        attrs={"grain_diameter": float(grain_diameter), "periodic": int(periodic), **attrs},
    )
    return ds


# -- Edwards-Wilkinson ------------------------------------------------------------------------


def edwards_wilkinson(
    rng: np.random.Generator,
    length: int,
    times,
    *,
    n_replicates: int = 1,
    nu: float = 1.0,
    noise: float = 1.0,
    grain_diameter: float = 1.0,
    lattice: bool = True,
) -> list[xr.Dataset]:
    """dh/dt = nu lap(h) + eta on a periodic lattice of ``length`` sites, from h = 0 at t = 0.

    <eta(x,t) eta(x',t')> = noise delta delta; the lattice Laplacian's modes decay at
    lambda_m = nu (2 - 2 cos(2 pi m / L)) (``lattice``; else at the continuum's nu k_m^2, an
    exact Family-Vicsek interface up to the Nyquist wavenumber: the lattice's slower decay
    at short wavelengths, 9 % at 6 sites, bends its spectra there), and each is advanced over
    the gaps between the requested times by its exact Ornstein-Uhlenbeck transition (no time
    step error). Saturated width: w^2 = noise (L^2 - 1) / (24 nu L) per the continuum; for the
    lattice see the tests.
    """
    times = np.asarray(times, dtype=np.float64)
    if np.any(np.diff(times) <= 0) or times[0] < 0:
        raise ValueError("times must be increasing and >= 0")
    m = np.arange(length // 2 + 1)
    k = 2.0 * np.pi * m / length
    lam = nu * (2.0 - 2.0 * np.cos(k)) if lattice else nu * k * k
    real_only = (m == 0) | ((length % 2 == 0) & (m == length // 2))
    out = []
    for _ in range(n_replicates):
        hk = np.zeros(m.size, dtype=np.complex128)
        t_prev = 0.0
        rows = []
        for t in times:
            dt = t - t_prev
            decay = np.exp(-lam * dt)
            with np.errstate(divide="ignore", invalid="ignore"):
                var = np.where(
                    lam > 0, noise * length * (1 - decay**2) / (2 * lam), noise * length * dt
                )
            xi = rng.standard_normal(m.size) + 1j * rng.standard_normal(m.size)
            xi[~real_only] /= np.sqrt(2.0)
            xi[real_only] = xi[real_only].real
            hk = hk * decay + np.sqrt(var) * xi
            rows.append(np.fft.irfft(hk, n=length))
            t_prev = t
        out.append(
            profile_dataset(
                np.array(rows),
                times,
                grain_diameter,
                grain_diameter,
                True,
                model="edwards_wilkinson",
            )
        )
    return out


# -- single-step model (KPZ) ---------------------------------------------------------------


@njit(cache=True)
def _single_step_sweeps(h, n_sweeps, seed):
    np.random.seed(seed)
    n = h.size
    for _ in range(n_sweeps * n):
        i = np.random.randint(n)
        left = h[i - 1] if i > 0 else h[n - 1]
        right = h[i + 1] if i < n - 1 else h[0]
        if h[i] < left and h[i] < right:
            h[i] += 2


def single_step(
    rng: np.random.Generator,
    length: int,
    times,
    *,
    n_replicates: int = 1,
    grain_diameter: float = 1.0,
) -> list[xr.Dataset]:
    """The single-step model on a periodic lattice (length even), from the flat zig-zag start;
    one time unit = ``length`` random-sequential update attempts; ``times`` are integers."""
    if length % 2:
        raise ValueError("the single-step model needs an even length")
    times = np.asarray(times)
    if np.any(np.diff(times) <= 0) or times[0] < 0 or np.any(times != np.round(times)):
        raise ValueError("times must be increasing non-negative integers (sweeps)")
    out = []
    for _ in range(n_replicates):
        h = (np.arange(length) % 2).astype(np.int64)
        t_prev = 0
        rows = []
        for t in times.astype(np.int64):
            _single_step_sweeps(h, int(t - t_prev), int(rng.integers(2**31 - 1)))
            rows.append(h.astype(np.float64))
            t_prev = t
        out.append(
            profile_dataset(
                np.array(rows),
                times.astype(np.float64),
                grain_diameter,
                grain_diameter,
                True,
                model="single_step",
            )
        )
    return out


# -- fractional Brownian profiles -----------------------------------------------------------


def _fgn(rng, n, hurst, size):
    """Fractional Gaussian noise, exact (Davies-Harte circulant embedding)."""
    k = np.arange(n + 1, dtype=np.float64)
    h2 = 2.0 * hurst
    gamma = 0.5 * (np.abs(k + 1) ** h2 - 2 * np.abs(k) ** h2 + np.abs(k - 1) ** h2)
    row = np.concatenate([gamma, gamma[-2:0:-1]])
    eig = np.fft.fft(row).real
    if np.any(eig < -1e-10 * eig.max()):
        raise ValueError(f"Davies-Harte embedding not valid for H = {hurst}")
    eig = np.clip(eig, 0.0, None)
    m = row.size
    z = rng.standard_normal((size, m)) + 1j * rng.standard_normal((size, m))
    w = np.fft.fft(np.sqrt(eig / m) * z, axis=1)
    return w[:, :n].real


def fractional_brownian(
    rng: np.random.Generator,
    length: int,
    hurst: float,
    *,
    n_profiles: int = 10,
    n_replicates: int = 1,
    dx: float = 1.0,
    grain_diameter: float = 1.0,
    amplitude: float = 1.0,
) -> list[xr.Dataset]:
    """``n_profiles`` independent fBm profiles per replicate (as ``time`` = 0, 1, ...), not
    periodic: their spectrum is ~ k^-(1+2H) and a non-windowed FFT sees the end-to-end jump."""
    out = []
    for _ in range(n_replicates):
        inc = _fgn(rng, length, hurst, n_profiles)
        prof = amplitude * np.cumsum(inc, axis=1)
        out.append(
            profile_dataset(
                prof,
                np.arange(n_profiles, dtype=np.float64),
                dx,
                grain_diameter,
                False,
                model="fractional_brownian",
                hurst=hurst,
            )
        )
    return out


# -- Family-Vicsek surrogate ---------------------------------------------------------------


def fv_spectrum(
    k,
    t,
    d,
    *,
    zeta,
    z,
    tau,
    amplitude=1e-6,
    low_k_exponent=0.0,
    spectral_zeta=None,
    peak_height=1.0,
):
    """S(k, t) = C (dk)^-(1+2 zeta) g(u), u = d k (t / tau)^(1/z), with
    g(u) = u^(a+m) / (1 + u^(a+m)), a = 1 + 2 zeta, m = ``low_k_exponent``: above the crossover
    (u >> 1) S ~ k^-(1+2 zeta); below it S is flat (m = 0) or rises as k^m (m > 0, a peak at
    u = (m / a)^(1 / (a + m))). With ``peak_height`` P > 1, g is multiplied by
    1 + (P - 1) exp(-(ln u)^2 / (2 x 0.5^2)): a scaling function that rises to P / 2 times
    its large-u value at the crossover and falls back within a factor ~4 in u (still
    Family-Vicsek: kappa(X) < 0 on the falling flank, 0 beyond). With ``spectral_zeta``
    zeta_s, g is multiplied by (1 + u^2)^(zeta - zeta_s): anomalous scaling,
    S ~ k^-(1+2 zeta_s) t^(2 (zeta - zeta_s) / z) above the crossover (Ramasco, Lopez and
    Rodriguez, PRL 84, 2199, 2000)."""
    a = 1.0 + 2.0 * zeta
    b = a + low_k_exponent
    u = d * np.asarray(k) * (np.asarray(t) / tau) ** (1.0 / z)
    dk = d * np.asarray(k)
    g = u**b / (1.0 + u**b)
    if peak_height != 1.0:
        g = g * (1.0 + (peak_height - 1.0) * np.exp(-(np.log(u) ** 2) / (2 * PEAK_WIDTH**2)))
    if spectral_zeta is not None:
        g = g * (1.0 + u * u) ** (zeta - spectral_zeta)
    return amplitude * d * dk ** (-a) * g


PEAK_WIDTH = 0.5  # the scaling function's peak: its standard deviation in ln u


def family_vicsek_surrogate(
    rng: np.random.Generator,
    diameters,
    times,
    *,
    n_points: int = 512,
    zeta: float = 0.75,
    z: float = 1.0,
    tau: float = 0.01,
    n_replicates: int = 4,
    periodic: bool = False,
    amplitude: float = 1e-6,
    low_k_exponent: float = 0.0,
    spectral_zeta: float | None = None,
    peak_height: float = 1.0,
) -> list[xr.Dataset]:
    """Gaussian profiles with the Family-Vicsek spectrum of :func:`fv_spectrum`, ``n_points``
    cells of one grain diameter, for each grain size [m] (several sizes collapse in units of d:
    the same tau for all), independent at each time [s]. Not periodic (the default) means cut
    from a profile four times longer. ``low_k_exponent``, ``spectral_zeta``, ``peak_height``:
    see :func:`fv_spectrum`."""
    times = np.asarray(times, dtype=np.float64)
    out = []
    for d in np.atleast_1d(diameters):
        d = float(d)
        n_big = n_points if periodic else 4 * n_points
        k = 2 * np.pi * np.fft.rfftfreq(n_big, d=d)
        for _ in range(n_replicates):
            rows = []
            for t in times:
                s = np.zeros(k.size)
                s[1:] = fv_spectrum(
                    k[1:],
                    t,
                    d,
                    zeta=zeta,
                    z=z,
                    tau=tau,
                    amplitude=amplitude,
                    low_k_exponent=low_k_exponent,
                    spectral_zeta=spectral_zeta,
                    peak_height=peak_height,
                )
                # one-sided S with sum S dk = variance: |F_m|^2 = S 2 pi N / (c_m dx)
                c = np.full(k.size, 2.0)
                c[0] = 1.0
                if n_big % 2 == 0:
                    c[-1] = 1.0
                mag2 = s * 2 * np.pi * n_big / (c * d)
                xi = rng.standard_normal(k.size) + 1j * rng.standard_normal(k.size)
                xi /= np.sqrt(2.0)
                xi[0] = 0.0
                if n_big % 2 == 0:
                    xi[-1] = xi[-1].real * np.sqrt(2.0)
                prof = np.fft.irfft(np.sqrt(mag2) * xi, n=n_big)  # E|fft(prof)_m|^2 = mag2
                rows.append(prof[:n_points] if not periodic else prof)
            out.append(
                profile_dataset(
                    np.array(rows) + 0.5,
                    times,
                    d,
                    d,
                    periodic,
                    model="family_vicsek_surrogate",
                    zeta=zeta,
                    z=z,
                    tau=tau,
                    low_k_exponent=low_k_exponent,
                    peak_height=peak_height,
                    **({} if spectral_zeta is None else {"spectral_zeta": spectral_zeta}),
                )
            )
    return out
