"""Spectra and the synthetic interfaces they are validated on."""

import numpy as np
import pytest
import xarray as xr

from granular_rt import testing
from granular_rt.analysis.spectra import AnalysisError, hann_window, power_spectrum, spectra_dataset


def _slope(k, s, kmin, kmax):
    m = (k > kmin) & (k < kmax)
    return np.polyfit(np.log(k[m]), np.log(s[m]), 1)[0]


def test_parseval_holds_periodic_and_windowed():
    rng = np.random.default_rng(0)
    y = rng.normal(size=(7, 300)) + 3.0
    dx = 0.25
    k, s = power_spectrum(y, dx, periodic=True)
    dk = k[1] - k[0]
    np.testing.assert_allclose((s * dk).sum(axis=1), y.var(axis=1), rtol=1e-12)
    k, s = power_spectrum(y, dx, periodic=False)  # odd and even lengths alike
    w = hann_window(300)
    windowed = ((y - y.mean(axis=1, keepdims=True)) * w) ** 2
    np.testing.assert_allclose((s * dk).sum(axis=1), windowed.mean(axis=1), rtol=1e-12)
    _, s_odd = power_spectrum(y[:, :299], dx, periodic=True)
    k_odd = 2 * np.pi * np.fft.rfftfreq(299, dx)
    np.testing.assert_allclose(
        (s_odd * (k_odd[1] - k_odd[0])).sum(axis=1), y[:, :299].var(axis=1), rtol=1e-12
    )


def test_white_noise_gives_the_flat_level_with_the_window():
    """mean(w^2) = 1: a white profile of variance sigma^2 reads S = sigma^2 dx / pi."""
    rng = np.random.default_rng(1)
    sigma, dx = 0.3, 2e-4
    k, s = power_spectrum(rng.normal(0, sigma, (2000, 256)), dx, periodic=False)
    level = s[:, 2:-1].mean()
    assert level == pytest.approx(sigma**2 * dx / np.pi, rel=0.02)


def test_fractional_brownian_needs_the_window():
    """Non-periodic fBm (H = 0.75): the Hann window reads zeta 0.75 +- 0.05; without it the
    end-to-end jump adds k^-2 power and the slope reads ~0.5 (PHYSICS_NOTES pitfall 1)."""
    rng = np.random.default_rng(2)
    ds = testing.fractional_brownian(rng, 1024, 0.75, n_profiles=60)[0]
    p = ds.density_profile.values
    k, s = power_spectrum(p, 1.0, periodic=False)
    zeta = -_slope(k, s.mean(axis=0), 0.02, 1.0) / 2 - 0.5
    assert zeta == pytest.approx(0.75, abs=0.05)
    k, s = power_spectrum(p, 1.0, periodic=True)  # (wrongly) treated as periodic
    assert -_slope(k, s.mean(axis=0), 0.02, 1.0) / 2 - 0.5 < 0.6


def test_edwards_wilkinson_width_follows_the_exact_mode_variances():
    rng = np.random.default_rng(3)
    length, times, nu, noise = 256, np.array([1.0, 10.0, 100.0, 1e4]), 1.0, 2.0
    runs = testing.edwards_wilkinson(rng, length, times, n_replicates=60, nu=nu, noise=noise)
    w2 = np.mean([ds.density_profile.values.var(axis=1) for ds in runs], axis=0)
    m = np.arange(1, length)
    lam = nu * (2 - 2 * np.cos(2 * np.pi * m / length))
    exact = np.array(
        [np.sum(noise * (1 - np.exp(-2 * lam * t)) / (2 * lam)) / length for t in times]
    )
    np.testing.assert_allclose(w2, exact, rtol=0.06)
    # saturated lattice width: (noise / (2 nu)) (L^2 - 1) / (12 L) (2 lambda = 4 sin^2 sum)
    assert w2[-1] == pytest.approx(noise / (2 * nu) * (length**2 - 1) / (12 * length), rel=0.06)


def test_family_vicsek_surrogate_has_its_spectrum():
    rng = np.random.default_rng(4)
    d, times = 140e-6, [0.02, 0.2]
    runs = testing.family_vicsek_surrogate(
        rng, [d], times, n_points=512, n_replicates=40, periodic=True
    )
    sp = spectra_dataset(runs)
    k = sp.k.values[1:]
    for i, t in enumerate(times):
        ratio = sp.power.isel(time=i).values[1:] / testing.fv_spectrum(
            k, t, d, zeta=0.75, z=1.0, tau=0.01
        )
        assert ratio.mean() == pytest.approx(1.0, abs=0.03)
    assert sp.attrs["grain_diameter"] == d and sp.attrs["n_replicates"] == 40


def test_single_step_keeps_its_constraint_and_roughens():
    rng = np.random.default_rng(5)
    ds = testing.single_step(rng, 256, [1, 10, 100], n_replicates=2)[0]
    h = ds.density_profile.values
    assert np.all(np.abs(np.diff(h, axis=1)) == 1)
    assert np.all(np.diff(h.var(axis=1)) > 0)


def _pair(**changes):
    rng = np.random.default_rng(6)
    a, b = testing.edwards_wilkinson(rng, 64, [1.0, 2.0], n_replicates=2)
    for value in changes.values():
        b = value(b)
    return [a, b]


def test_replicates_are_averaged_at_the_times_each_has():
    a, b = _pair()
    sp = spectra_dataset([a, b.isel(time=[1])])
    assert list(sp.time.values) == [1.0, 2.0] and sp.attrs["times_in_all_replicates"] == 1
    assert sp["n_alive"].values.tolist() == [1, 2]
    assert np.isnan(sp["replicate_power"].values[1, 0]).all()
    # the mean is over the replicates that have the time
    k, s = power_spectrum(a["density_profile"].values, 1.0, True)
    np.testing.assert_allclose(sp["power"].values[0], s[0], rtol=1e-12)


@pytest.mark.parametrize(
    "change, message",
    [
        (dict(d=lambda b: b.assign_attrs(grain_diameter=2.0)), "replicates must share d"),
        (dict(x=lambda b: b.assign_coords(x=b.x * 2)), "must share the x grid"),
        (dict(t=lambda b: b.assign_coords(time=[3.0, 4.0])), "have no time in common"),
        (dict(nan=lambda b: b.where(b.x != b.x[3])), "not finite at time index 0, x index 3"),
        (dict(order=lambda b: b.assign_coords(time=[2.0, 1.0])), "time is not increasing"),
        (dict(var=lambda b: b.rename(density_profile="rho")), "no variable density_profile"),
        (
            dict(attr=lambda b: xr.Dataset(b.data_vars, coords=b.coords)),
            "no attribute grain_diameter",
        ),
    ],
)
def test_bad_replicates_are_refused(change, message):
    with pytest.raises(AnalysisError, match=message):
        spectra_dataset(_pair(**change), names=["a.nc", "b.nc"])
