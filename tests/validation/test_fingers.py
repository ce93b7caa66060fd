"""Finger wavelength and front rise in units of d (the paper's size invariance), on
profiles of known wavelength."""

import numpy as np
import pytest

from granular_rt.analysis.fingers import (
    finger_wavelength,
    front_rise,
    invariance_spread,
    size_invariance,
)
from granular_rt.analysis.spectra import AnalysisError, spectra_dataset
from granular_rt.testing import profile_dataset


def fingers(
    rng, d, wavelength_d, width_d=200, times=(0.01, 0.02, 0.03), rise_d=(0, 2, 5), noise=0.02
):
    """Profiles of sinusoidal fingers (solid fraction 0.4 +- 0.3) on an x grid of cells of
    d, with a front that rises by rise_d grain diameters."""
    x = (np.arange(width_d) + 0.5) * d
    phase = rng.uniform(0, 2 * np.pi, len(times))[:, None]
    rho = 0.4 + 0.3 * np.sin(2 * np.pi * x / (wavelength_d * d) + phase)
    rho = rho + noise * rng.standard_normal(rho.shape)
    ds = profile_dataset(rho, times, d, d, periodic=False)
    ds["front_height"] = ("time", 0.01 + np.asarray(rise_d, dtype=float) * d)
    return ds


@pytest.mark.parametrize("wavelength_d", [10.0, 20.0, 25.0])
def test_the_wavelength_of_sinusoidal_fingers_is_recovered(wavelength_d):
    """Within 2 %: the Hann window spreads the peak symmetrically over the neighbouring
    modes, and the noise (2 % of the amplitude) adds ~0.1 % of the power up to the cut."""
    rng = np.random.default_rng(1)
    sp = spectra_dataset([fingers(rng, 140e-6, wavelength_d), fingers(rng, 140e-6, wavelength_d)])
    lam = finger_wavelength(sp).values / 140e-6
    np.testing.assert_allclose(lam, wavelength_d, rtol=0.02)


def test_the_front_rise_is_the_replicate_mean_above_the_first_height():
    rng = np.random.default_rng(2)
    a = fingers(rng, 1e-4, 20, rise_d=(0, 2, 5))
    b = fingers(rng, 1e-4, 20, rise_d=(1, 2, 9))  # starts 1 d higher, rises 8 d
    sp = spectra_dataset([a, b])
    np.testing.assert_allclose(front_rise(sp).values / 1e-4, [0, 1.5, 6.5], atol=1e-9)
    # and the replicate-averaged variance is the mean of the replicates' variances
    va, vb = (ds.density_profile.values.var(axis=1) for ds in (a, b))
    np.testing.assert_allclose(sp.variance.values, (va + vb) / 2, rtol=1e-12)


def test_sizes_with_the_same_pattern_in_units_of_d_are_invariant():
    rng = np.random.default_rng(3)
    sizes = [80e-6, 140e-6, 570e-6]
    same = [spectra_dataset([fingers(rng, d, 20), fingers(rng, d, 20)]) for d in sizes]
    inv = size_invariance(same, names=["80", "140", "570"])
    assert inv.wavelength_d.shape == (3, 3)
    assert np.all(invariance_spread(inv.wavelength_d.values) < 0.03)
    np.testing.assert_allclose(inv.front_rise_d.values, [[0, 2, 5]] * 3, atol=1e-9)
    # a size whose fingers are 1.5 times wider in units of d shows a spread of ~0.4
    other = spectra_dataset([fingers(rng, 210e-6, 30), fingers(rng, 210e-6, 30)])
    spread = invariance_spread(size_invariance(same + [other]).wavelength_d.values)
    assert np.all((spread > 0.35) & (spread < 0.55))


def test_runs_whose_records_fall_a_step_apart_share_their_times():
    """Runs of different d have different time steps: their records at 'the same' time differ
    by a fraction of a step, and still count as one time."""
    rng = np.random.default_rng(5)
    a = spectra_dataset(
        [
            fingers(rng, 80e-6, 20, times=(0.0, 0.005, 0.01)),
            fingers(rng, 80e-6, 20, times=(0.0, 0.005, 0.01)),
        ]
    )
    b = spectra_dataset(
        [
            fingers(rng, 570e-6, 20, times=(0.0, 0.0050003, 0.0099998)),
            fingers(rng, 570e-6, 20, times=(0.0, 0.0050003, 0.0099998)),
        ]
    )
    inv = size_invariance([a, b])
    assert inv.sizes["time"] == 3


def test_spectra_without_a_front_are_refused():
    rng = np.random.default_rng(4)
    two = [fingers(rng, 1e-4, 20).drop_vars("front_height") for _ in range(2)]
    with pytest.raises(AnalysisError, match="no variable front_height"):
        front_rise(spectra_dataset(two), "air_140.nc")
