"""Power spectra of profiles (docs/design.md, section 7).

Convention (tested): for a profile rho_j, j = 0..N-1, spacing dx, the mean is removed, a Hann
window w_j = (1 - cos(2 pi j / N)) / 2 scaled so that mean(w^2) = 1 is applied unless the
profile is periodic, and with F_m = sum_j w_j (rho_j - mean) exp(-2 pi i j m / N)

    S(k_m) = c_m |F_m|^2 dx / (2 pi N),   k_m = 2 pi m / (N dx),  m = 0 .. N/2,

c_m = 1 for m = 0 and the Nyquist wavenumber (N even), 2 otherwise: a one-sided spectrum in
[density^2 m / rad] whose sum S(k_m) dk over m equals the variance of the windowed profile
(Parseval), i.e. the variance of the profile itself when periodic.
"""

from __future__ import annotations

import warnings

import numpy as np
import xarray as xr

from ..cf import time_coord
from ..errors import AnalysisError
from ..provenance import file_attrs

__all__ = [
    "AnalysisError",
    "power_spectrum",
    "hann_window",
    "spectra_dataset",
    "runs_in",
    "grain_noise_floor",
    "hard_disk_compressibility",
]


def hann_window(n: int) -> np.ndarray:
    """The periodic Hann window, scaled to mean(w^2) = 1."""
    w = 0.5 * (1.0 - np.cos(2.0 * np.pi * np.arange(n) / n))
    return w / np.sqrt(np.mean(w * w))


def power_spectrum(profiles, dx: float, periodic: bool):
    """(k [rad/m], S) of profiles (..., N) by the convention of the module docstring."""
    y = np.asarray(profiles, dtype=np.float64)
    n = y.shape[-1]
    y = y - y.mean(axis=-1, keepdims=True)
    if not periodic:
        y = y * hann_window(n)
    f = np.fft.rfft(y, axis=-1)
    c = np.full(f.shape[-1], 2.0)
    c[0] = 1.0
    if n % 2 == 0:
        c[-1] = 1.0
    s = c * np.abs(f) ** 2 * dx / (2.0 * np.pi * n)
    k = 2.0 * np.pi * np.fft.rfftfreq(n, d=dx)
    return k, s


def check_one_kind(
    datasets: list[xr.Dataset], names: list[str], variable: str, same_fluid: bool = True
) -> None:
    """Refuse the same data twice (``variable`` equal in two of them: one run given twice)
    and, with ``same_fluid`` (replicates of one point), datasets of different fluids
    (``fluid``, ``viscosity`` where they say them). The points of a group may differ in
    fluid: a group of the liquids' viscosities at one clock is a question of its own."""
    ref = datasets[0].attrs
    for ds, name in zip(datasets[1:] if same_fluid else [], names[1:], strict=False):
        for key in ("fluid", "viscosity"):
            a, b = ref.get(key), ds.attrs.get(key)
            if a is None or b is None:
                continue
            same = np.isclose(float(a), float(b), rtol=1e-9) if key == "viscosity" else a == b
            if not same:
                raise AnalysisError(
                    f"{name}: {key} {b} differs from {names[0]}'s {a}: the runs analysed "
                    "together must share the fluid"
                )
    for i, (ds, name) in enumerate(zip(datasets, names, strict=True)):
        for other, other_name in zip(datasets[:i], names[:i], strict=False):
            x, y = ds[variable], other[variable]
            if x.shape == y.shape and np.array_equal(x.values, y.values, equal_nan=True):
                raise AnalysisError(
                    f"{name}: the same {variable} as {other_name} (one run given twice?); "
                    "replicates must be different runs"
                )


def check_profiles(ds: xr.Dataset, name: str) -> None:
    if "density_profile" not in ds:
        raise AnalysisError(
            f"{name}: no variable density_profile (a profiles.nc file has density_profile(time, x))"
        )
    if "grain_diameter" not in ds.attrs:
        raise AnalysisError(f"{name}: no attribute grain_diameter [m]")
    p = ds["density_profile"]
    if p.dims != ("time", "x"):
        raise AnalysisError(f"{name}: density_profile has dimensions {p.dims}, expected (time, x)")
    if not np.all(np.isfinite(p.values)):
        bad = np.argwhere(~np.isfinite(p.values))[0]
        raise AnalysisError(
            f"{name}: density_profile is not finite at time index {bad[0]}, x index {bad[1]}"
        )
    t = ds["time"].values
    if t.size > 1 and np.any(np.diff(t) <= 0):
        i = int(np.argmax(np.diff(t) <= 0))
        raise AnalysisError(
            f"{name}: time is not increasing (index {i + 1}: {t[i + 1]:g} after {t[i]:g} s)"
        )
    x = ds["x"].values
    if x.size < 8:
        raise AnalysisError(f"{name}: only {x.size} points along x (at least 8 needed)")
    if not np.allclose(np.diff(x), x[1] - x[0], rtol=1e-6):
        raise AnalysisError(f"{name}: x is not evenly spaced")


def hard_disk_compressibility(phi: float) -> float:
    """S(k -> 0) of a fluid of hard disks at area fraction ``phi`` (scaled-particle theory:
    (1 - phi)^3 / (1 + phi)): 1 for grains at random, 0.0038 at a settled pack's 0.81."""
    return (1.0 - phi) ** 3 / (1.0 + phi)


def grain_noise_floor(ds: xr.Dataset) -> np.ndarray | None:
    """The grain-noise floor S_g(t) [m] of a profiles.nc's spectra (per time; None where the
    file has no band height, pack solid fraction or grain diameter, as synthetic interfaces).

    Grains at random (Poisson) places in a band of height h give a column of width dx a
    solid-fraction variance phi <a^2> / (<a> h dx), phi the band's mean solid fraction and a
    a grain's disk area (diameters uniform in d (1 -+ p), p the run's polydispersity:
    <a^2> / <a> = (pi / 4) d^2 (1 + 2 p^2 + p^4 / 5) / (1 + p^2 / 3)): white noise of
    S = phi <a^2> / (<a> pi h) in this module's one-sided convention, whatever dx. Grains
    packed as in the pack are anticorrelated, which lowers that by the packing's structure
    factor at k -> 0; the band's solid is the pack's, fallen in fingers, so

        S_g = phi <a^2> / (<a> pi h) x (1 - phi_p)^3 / (1 + phi_p),

    phi_p the pack's solid fraction (hard disks, :func:`hard_disk_compressibility`). In the
    settled pack of the experiment's cell (phi_p 0.81) bands of 5-20 d inside it have
    0.004-0.008 of the random (Poisson) level at d k < 1, against the formula's 0.0038
    (docs/analysis.md). Grains dispersed between the fingers would raise the floor towards
    the Poisson level, 1 / 0.0038 times higher."""
    for key in ("band_height_d", "grain_diameter", "pack_solid_fraction"):
        if key not in ds.attrs:
            return None
    d = float(ds.attrs["grain_diameter"])
    h = float(ds.attrs["band_height_d"]) * d
    p = 0.0
    if "config_json" in ds.attrs:
        import json

        try:
            p = float(json.loads(ds.attrs["config_json"])["grains"]["polydispersity"])
        except (ValueError, KeyError, TypeError):
            p = 0.0
    a2_over_a = 0.25 * np.pi * d * d * (1 + 2 * p * p + p**4 / 5) / (1 + p * p / 3)
    phi = ds["density_profile"].values.mean(axis=-1)
    structure = hard_disk_compressibility(float(ds.attrs["pack_solid_fraction"]))
    return phi * a2_over_a / (np.pi * h) * structure


def _segments(ds: xr.Dataset, n: int) -> list[xr.Dataset]:
    """n equal, non-overlapping segments along x of one profile series (not periodic)."""
    size = ds.sizes["x"] // n
    out = []
    for i in range(n):
        seg = ds.isel(x=slice(i * size, (i + 1) * size))
        out.append(seg.assign_coords(x=ds.x.values[:size]).assign_attrs(periodic=0))
    return out


def _union_times(series: list[np.ndarray]) -> np.ndarray:
    """The sorted union of several records' times, times within 1e-9 (relative) one."""
    t = np.sort(np.concatenate(series))
    keep = np.ones(t.size, bool)
    keep[1:] = ~np.isclose(t[1:], t[:-1], rtol=1e-9, atol=1e-12)
    return t[keep]


def runs_in(spectra: xr.Dataset) -> int:
    """The runs a spectra file's replicates come from: one where they are segments of a
    single run's profile (``samples``), else one per replicate (so a selection of its
    replicates, as ``grt seeds`` makes, counts its own)."""
    samples = str(spectra.attrs.get("samples", "replicates"))
    return 1 if "segments" in samples else int(spectra.sizes["replicate"])


def spectra_dataset(
    profiles: list[xr.Dataset],
    names=None,
    segments: int = 4,
    periodic: bool | None = None,
    living: bool = True,
) -> xr.Dataset:
    """The spectra of profile datasets that share d and x (the replicates of one point), at
    every time some replicate has a profile: ``replicate_power`` each replicate's (NaN at the
    times it has none), ``power`` their mean. ``replicate_alive`` marks the times the fits
    use: with ``living`` (the default) each replicate's living front only
    (:func:`granular_rt.analysis.lifetime.living_window`: from its band's filling to its
    front's end), without it every time it has.
    A single replicate is cut into ``segments`` segments along x (each at least 64 points;
    windowed as non-periodic), which then serve as the samples of the bootstrap (and are
    averaged into the spectrum, at their coarser k spacing).
    ``periodic``: whether the profiles are periodic in x (no window) or not (the Hann
    window); None takes the profiles' ``periodic`` attribute. The choice is recorded."""
    from .lifetime import living_window

    if not profiles:
        raise AnalysisError("no profiles given")
    names = names or [f"profiles #{i + 1}" for i in range(len(profiles))]
    for ds, name in zip(profiles, names, strict=True):
        check_profiles(ds, name)
    check_one_kind(profiles, names, "density_profile")
    windows = [living_window(ds, name) for ds, name in zip(profiles, names, strict=True)]
    samples_are = "replicates"
    declared = bool(int(profiles[0].attrs.get("periodic", 0)))
    if periodic is None:
        periodic, periodic_from = declared, "the profiles' periodic attribute"
    else:
        periodic = bool(periodic)
        periodic_from = "given" + (
            "" if periodic == declared else f" (the profiles' attribute says {int(declared)})"
        )
    if len(profiles) == 1 and segments > 1 and profiles[0].sizes["x"] // segments >= 64:
        profiles = _segments(profiles[0], segments)
        names = [f"{names[0]} segment {i + 1}" for i in range(segments)]
        windows = windows * segments
        samples_are = f"{segments} segments of the single replicate's profile"
        periodic, periodic_from = False, "segments of one replicate are not periodic"
    ref, ref_name = profiles[0], names[0]
    d = float(ref.attrs["grain_diameter"])
    for ds, name in zip(profiles[1:], names[1:], strict=True):
        d2 = float(ds.attrs["grain_diameter"])
        if not np.isclose(d2, d, rtol=1e-9):
            raise AnalysisError(
                f"{name}: grain_diameter {d2:g} m differs from {ref_name}'s "
                f"{d:g} m: replicates must share d"
            )
        if ds.sizes["x"] != ref.sizes["x"] or not np.allclose(ds.x, ref.x, rtol=1e-9):
            raise AnalysisError(
                f"{name}: its x grid differs from {ref_name}'s: replicates must share the x grid"
            )
    # every time at which a replicate has a profile (profiles drop the times without a front)
    times = _union_times([ds.time.values for ds in profiles])
    common = ref.time.values
    for ds in profiles[1:]:
        t = ds.time.values
        common = common[np.isclose(common[:, None], t[None, :], rtol=1e-9, atol=1e-12).any(axis=1)]
    if common.size < 1:  # (the records of one point's runs share their times)
        raise AnalysisError(f"the replicates {', '.join(names)} have no time in common")
    dx = float(ref.x[1] - ref.x[0])
    n, nt = len(profiles), times.size
    nk = ref.sizes["x"] // 2 + 1
    samples = np.full((n, nt, nk), np.nan)
    variances = np.full((n, nt), np.nan)
    fronts = np.full((n, nt), np.nan)
    floors = np.full((n, nt), np.nan)
    alive = np.zeros((n, nt), dtype=bool)
    for r, (ds, w) in enumerate(zip(profiles, windows, strict=True)):
        t = ds.time.values
        idx = np.argmin(np.abs(times[:, None] - t[None, :]), axis=0)
        _, s = power_spectrum(ds["density_profile"].values, dx, periodic)
        samples[r, idx] = s
        variances[r, idx] = ds["density_profile"].values.var(axis=-1)
        if "front_height" in ds:
            fronts[r, idx] = ds["front_height"].values
        floor = grain_noise_floor(ds)
        if floor is not None:
            floors[r, idx] = floor
        alive[r, idx] = (t >= w.start * (1 - 1e-9)) & (t <= w.end * (1 + 1e-9)) if living else True
    k = 2.0 * np.pi * np.fft.rfftfreq(ref.sizes["x"], d=dx)
    n_alive = alive.sum(axis=0)
    with warnings.catch_warnings():  # (a time no replicate has: none, by construction)
        warnings.simplefilter("ignore", RuntimeWarning)
        power = np.nanmean(samples, axis=0)
        variance = np.nanmean(variances, axis=0)
        front_mean = np.nanmean(fronts, axis=0)
    out = xr.Dataset(
        {
            "power": (
                ("time", "k"),
                power,
                {
                    "units": "m",
                    "long_name": "one-sided power spectrum of the profile "
                    "(density^2 m per rad), averaged over the replicates that have one; "
                    "sum(power dk) = windowed variance",
                },
            ),
            "variance": (
                ("time",),
                variance,
                {
                    "units": "1",
                    "long_name": "variance sigma^2 of the profile along x, "
                    "averaged over the replicates that have one",
                },
            ),
            "replicate_power": (
                ("replicate", "time", "k"),
                samples.astype(np.float32),
                {
                    "units": "m",
                    "long_name": "power spectrum of each replicate (for bootstrap errors); "
                    "NaN where the replicate has no profile",
                },
            ),
            "replicate_variance": (
                ("replicate", "time"),
                variances,
                {"units": "1", "long_name": "variance of each replicate's profile"},
            ),
            "replicate_alive": (
                ("replicate", "time"),
                alive.astype(np.int8),
                {
                    "units": "1",
                    "long_name": "1 where the fits use the replicate's profile (its living front)",
                },
            ),
            "n_alive": (
                ("time",),
                n_alive.astype(np.int32),
                {"units": "1", "long_name": "replicates the fits use at each time"},
            ),
        },
        coords={
            "time": time_coord(times),
            "k": ("k", k, {"units": "rad/m", "long_name": "wavenumber"}),
        },
        attrs={
            "grain_diameter": d,
            "n_replicates": n,
            "samples": samples_are,
            "periodic": int(periodic),
            "periodic_from": periodic_from,
            "window": "none (periodic)" if periodic else "Hann, mean(w^2) = 1",
            "length": float(ref.sizes["x"] * dx),
            "times_in_all_replicates": int(np.isfinite(variances).all(axis=0).sum()),
            "living": (
                "the fits use each replicate from its band's filling to its front's end"
                if living
                else "the fits use every time of every replicate"
            ),
            # incomplete if any replicate's profiles come from an incomplete run
            "complete": min(int(ds.attrs.get("complete", 1)) for ds in profiles),
            **file_attrs(
                "power spectra of density profiles (granular-rt)",
                ref.attrs,
                f"spectra of {n} replicate(s)",
            ),
        },
    )
    for key in ("band_height_d", "cell_d", "front_threshold", "fluid", "viscosity"):
        if key in ref.attrs:  # (what the profiles measured: a dependence's label; the fluid)
            out.attrs[key] = ref.attrs[key]
    if np.isfinite(floors[np.isfinite(variances)]).all():
        out["replicate_noise_floor"] = (
            ("replicate", "time"),
            floors,
            {
                "units": "m",
                "long_name": "grain-noise floor of each replicate's spectrum (white; "
                "spectra.grain_noise_floor: an upper bound in dense bands)",
            },
        )
    if living:
        out["replicate_living_start"] = (
            ("replicate",),
            np.array([w.start for w in windows]),
            {"units": "s", "long_name": "when the replicate's band under the front filled"},
        )
        out["replicate_living_end"] = (
            ("replicate",),
            np.array([w.end for w in windows]),
            {"units": "s", "long_name": "the last time of the replicate's front"},
        )
        out.attrs["replicate_front_ends"] = "; ".join(w.reason for w in windows)
    if all("front_height" in ds for ds in profiles):
        out["replicate_front_height"] = (
            ("replicate", "time"),
            fronts,
            {"units": "m", "long_name": "detachment front height of each replicate's profiles"},
        )
        out["front_height"] = (
            ("time",),
            front_mean,
            {
                "units": "m",
                "long_name": "detachment front height, averaged over the replicates that have one",
            },
        )
    return out
