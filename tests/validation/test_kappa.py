"""kappa as a function of the scaled wavenumber X tells a peaked Family-Vicsek scaling
function from intrinsic anomalous scaling (granular_rt.analysis.kappa), and the grain-noise
floor is estimated and subtracted (granular_rt.analysis.spectra.grain_noise_floor)."""

import numpy as np
import pytest

from granular_rt import testing
from granular_rt.analysis.binning import binned_group
from granular_rt.analysis.kappa import X_EDGES, X_VERDICT, kappa_by_x
from granular_rt.analysis.scaling import fit_group
from granular_rt.analysis.spectra import grain_noise_floor, power_spectrum, spectra_dataset

SIZES = (80e-6, 210e-6, 570e-6)  # [m]
TIMES = np.geomspace(0.02, 1.0, 16)  # [s]


def _group(seed, noise=None, **surrogate):
    rng = np.random.default_rng(seed)
    group = []
    for d in SIZES:
        reps = testing.family_vicsek_surrogate(
            rng, [d], TIMES, n_points=1024, n_replicates=8, low_k_exponent=2.0, **surrogate
        )
        if noise is not None:
            reps = [testing.with_grain_noise(r, rng, **noise) for r in reps]
        group.append(spectra_dataset(reps))
    return group


def _bands(profile):
    m = (profile.edges[:-1] >= X_VERDICT) & np.isfinite(profile.value)
    return profile.edges[:-1][m], profile.value[m], profile.error[m]


@pytest.fixture(scope="module")
def peaked():
    # the scaling function rises to 3 times its large-X value at the crossover
    return fit_group(_group(21, peak_height=6.0), n_boot=20).kappa_x


@pytest.fixture(scope="module")
def anomalous():
    # global zeta 0.5, zeta_s 1.0, z 1: kappa = 2 (zeta - zeta_s) / z = -1
    return fit_group(_group(22, zeta=0.5, spectral_zeta=1.0), n_boot=20).kappa_x


def test_a_peaked_scaling_function_has_kappa_zero_at_large_x(peaked):
    tail, err = peaked.tail()
    # measured: the tail 0.0 +- 0.05; -0.9 on the flank at X 3-6
    assert tail == pytest.approx(0.0, abs=0.1) and err < 0.1
    lo, v, e = _bands(peaked)
    assert v[0] + 2 * e[0] < 0  # the falling flank just above the crossover
    assert peaked.verdict == "Family-Vicsek with a peaked scaling function", peaked.reason


def test_intrinsic_anomalous_scaling_has_one_kappa_at_every_x(anomalous):
    lo, v, e = _bands(anomalous)
    assert lo.size >= 4
    # measured: -0.88 .. -1.05 in bands from X 3 to 192
    np.testing.assert_allclose(v, -1.0, atol=0.15)
    assert anomalous.verdict == "intrinsic anomalous", anomalous.reason


def test_grain_noise_floor_of_grains_at_random():
    """Grains dropped at random (Poisson) centres in a band give white noise at the floor
    the formula gives with no packing (pack_solid_fraction 0): each disk's area counted in
    the column of its centre, columns of 0.5 d."""
    rng = np.random.default_rng(3)
    d, h, n_cols, phi = 140e-6, 10.0, 512, 0.3
    dx = 0.5 * d
    area = np.pi * d * d / 4
    lam = phi * n_cols * dx * h * d / area  # grains in the band
    rows = []
    for _ in range(200):
        n = rng.poisson(lam)
        cols = rng.integers(0, n_cols, n)
        rows.append(np.bincount(cols, minlength=n_cols) * area / (dx * h * d))
    ds = testing.profile_dataset(
        np.array(rows), np.arange(200.0), dx, d, True, band_height_d=h, pack_solid_fraction=0.0
    )
    _, s = power_spectrum(ds["density_profile"].values, dx, True)
    floor = grain_noise_floor(ds)
    ratio = s[:, 1:-1].mean() / floor.mean()
    assert ratio == pytest.approx(1.0, abs=0.02)  # measured: 1.00


def test_the_floor_is_subtracted():
    """The anomalous surrogate with white noise at its estimated floor, read at the true z
    and tau: subtracted, kappa comes back; left in, the noise's flat spectrum pulls kappa
    towards zero at high k."""
    group = _group(23, noise=dict(band_d=10.0), zeta=0.5, spectral_zeta=1.0, amplitude=0.05)
    curves = binned_group(group)
    above = X_EDGES[:-1] >= X_VERDICT
    subtracted = kappa_by_x(curves, 1.0, 0.01)[0][above]
    for c in curves:
        c.noise_floor = 0.0
    raw = kappa_by_x(curves, 1.0, 0.01)[0][above]
    # measured: -1.02 (-0.81 .. -1.25 in three bands) subtracted, -0.43 left in
    assert np.nanmean(subtracted) == pytest.approx(-1.0, abs=0.15)
    assert np.nanmean(raw) > -0.7


def test_the_verdict_reads_each_band_and_its_error():
    """The verdict's rules on profiles built by hand (bands X 1.5-3, 3-6, ..., 24-48): a
    kappa within 2 errors of zero is Family-Vicsek only where its error is small; an
    uncertain one is undecided, and so is one that varies and stays below zero."""
    from granular_rt.analysis.kappa import X_EDGES, KappaProfile, verdict

    def profile(values, errors):
        n = len(X_EDGES) - 1
        v = np.full(n, np.nan)
        e = np.full(n, np.nan)
        v[: len(values)], e[: len(errors)] = values, errors
        return KappaProfile(X_EDGES, np.sqrt(X_EDGES[:-1] * X_EDGES[1:]), v, stat=e)

    # the crossover's band (X 1.5-3) is not read
    assert verdict(profile([0.9, 0.05, -0.04, 0.02], [0.1] * 4))[0] == "Family-Vicsek"
    got, why = verdict(profile([0.0, -1.5, -2.0, -1.0], [0.1, 1.7, 2.6, 1.2]))
    assert got == "undecided" and "too uncertain" in why
    assert verdict(profile([0.0, -1.0, -1.1, -0.9], [0.1] * 4))[0] == "intrinsic anomalous"
    got, why = verdict(profile([0.0, -1.5, -0.6, -0.05], [0.1, 0.1, 0.1, 0.1]))
    assert got == "Family-Vicsek with a peaked scaling function", why
    got, why = verdict(profile([0.0, -1.5, -0.6, -0.9], [0.1, 0.1, 0.1, 0.1]))
    assert got == "undecided" and "varies with X" in why
