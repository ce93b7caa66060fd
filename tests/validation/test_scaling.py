"""The scaling analysis recovers known exponents (issue 5 acceptance), on the project's own
synthetic interfaces, with its automatic windows."""

import numpy as np
import pytest

from granular_rt import testing
from granular_rt.analysis.scaling import binned_group, collapse_quality, fit_group
from granular_rt.analysis.spectra import AnalysisError, spectra_dataset

SIZES = (80e-6, 210e-6, 570e-6)  # [m]
TIMES = np.geomspace(0.02, 1.0, 12)  # [s]


@pytest.fixture(scope="module")
def ew():
    rng = np.random.default_rng(11)
    runs = testing.edwards_wilkinson(rng, 1024, np.geomspace(10, 3000, 12), n_replicates=10)
    return fit_group([spectra_dataset(runs)], n_boot=20)


@pytest.fixture(scope="module")
def kpz():
    # beta's spread over seeds at this size (2048 sites, 20 replicates, t = 50..800 in the
    # automatic window): 0.292, 0.317, 0.318, 0.325 for seeds 12, 0, 1, 2 (errors 0.01-0.015)
    rng = np.random.default_rng(0)
    times = np.unique(np.geomspace(50, 8000, 12).astype(int))
    runs = testing.single_step(rng, 2048, times, n_replicates=20)
    return fit_group([spectra_dataset(runs)], n_boot=20)


def _surrogate_group(seed, periodic=False, n_points=1024, n_replicates=6):
    rng = np.random.default_rng(seed)
    return [spectra_dataset(testing.family_vicsek_surrogate(
        rng, [d], TIMES, n_points=n_points, n_replicates=n_replicates, periodic=periodic))
        for d in SIZES]


@pytest.fixture(scope="module")
def surrogate():
    group = _surrogate_group(13)
    return group, fit_group(group, n_boot=20)


def test_edwards_wilkinson(ew):
    assert ew.zeta == pytest.approx(0.50, abs=0.05)
    assert ew.z == pytest.approx(2.0, abs=0.15)
    assert ew.beta == pytest.approx(0.25, abs=0.03)
    assert ew.zeta_hdc == pytest.approx(0.50, abs=0.05)  # the second estimator agrees


def test_kpz_single_step(kpz):
    assert kpz.zeta == pytest.approx(0.50, abs=0.05)
    assert kpz.z == pytest.approx(1.50, abs=0.15)
    assert kpz.beta == pytest.approx(1 / 3, abs=0.04)


def test_surrogate_with_the_papers_exponents_three_sizes_non_periodic(surrogate):
    _, r = surrogate
    assert r.zeta == pytest.approx(0.75, abs=0.05)
    assert r.z == pytest.approx(1.0, abs=0.1)
    assert r.beta == pytest.approx(0.75, abs=0.05)
    assert r.tau == pytest.approx(0.01, rel=0.1)  # the crossover normalisation recovers tau
    assert r.n_runs == 18 and r.n_boot == 20
    assert r.zeta_err > 0 and r.z_err > 0 and r.beta_err > 0
    # the height-difference correlation, fitted for 3 cells <= l <= xi(t) / 4 with
    # xi = 2 pi / k_c, agrees
    assert r.zeta_hdc == pytest.approx(0.75, abs=0.08)


def test_surrogate_periodic():
    r = fit_group(_surrogate_group(14, periodic=True), n_boot=0)
    assert r.zeta == pytest.approx(0.75, abs=0.05)
    assert r.z == pytest.approx(1.0, abs=0.1)
    assert r.beta == pytest.approx(0.75, abs=0.05)


def test_collapse_quality_separates_right_from_wrong_exponents(surrogate):
    group, r = surrogate
    curves = binned_group(group)
    best = collapse_quality(curves, r.zeta, r.z)
    assert best == pytest.approx(r.collapse_quality, rel=1e-9)
    assert best < 2.0  # within the statistical errors, roughly
    for zeta, z in ((0.75, 1.3), (0.75, 0.75), (0.5, 1.0), (1.0, 1.0), (0.5, 2.0)):
        assert collapse_quality(curves, zeta, z) > 2 * best, (zeta, z)


def test_bootstrap_errors_cover_the_truth_in_most_repetitions():
    hits = {"zeta": 0, "z": 0, "beta": 0}
    n = 6
    for seed in range(n):
        r = fit_group(_surrogate_group(100 + seed, n_points=512, n_replicates=4), n_boot=15)
        for key, truth in (("zeta", 0.75), ("z", 1.0), ("beta", 0.75)):
            hits[key] += abs(getattr(r, key) - truth) <= 2 * getattr(r, f"{key}_err")
    # measured with 8 seeds: zeta 7/8, z 7/8, beta 6/8 within two errors
    assert hits["zeta"] >= 4 and hits["z"] >= 4 and hits["beta"] >= 3, hits


def test_a_group_with_one_time_or_bad_spectra_is_refused():
    group = _surrogate_group(15, n_points=256, n_replicates=2)
    with pytest.raises(AnalysisError, match="time\\(s\\) after t = 0; a collapse needs >= 2"):
        fit_group([group[0].isel(time=[0])], n_boot=0)
    with pytest.raises(AnalysisError, match="no variable replicate_power"):
        fit_group([group[0].drop_vars("replicate_power")], n_boot=0)
    bad = group[0].copy(deep=True)
    bad["replicate_power"][0, 0, 3] = np.nan
    with pytest.raises(AnalysisError, match="not finite"):
        fit_group([bad], n_boot=0, names=["b.nc"])
    with pytest.raises(AnalysisError, match="time is not increasing"):
        fit_group([group[0].assign_coords(time=group[0].time.values[::-1])], n_boot=0)


def test_one_replicate_is_bootstrapped_over_profile_segments():
    rng = np.random.default_rng(3)
    group = [spectra_dataset(testing.family_vicsek_surrogate(
        rng, [d], TIMES, n_points=2048, n_replicates=1)) for d in SIZES]
    assert group[0].attrs["samples"] == "4 segments of the single replicate's profile"
    assert group[0].sizes["replicate"] == 4
    r = fit_group(group, n_boot=20)
    assert r.extras["zeta_stat_err"] > 0  # a bootstrap error, not only the systematic one
    # measured: zeta 0.710 +- 0.024, z 0.974 +- 0.029, beta 0.772 +- 0.023
    for key, truth in (("zeta", 0.75), ("z", 1.0), ("beta", 0.75)):
        assert abs(getattr(r, key) - truth) <= 3 * getattr(r, f"{key}_err"), key


def test_the_local_exponent_of_a_power_law_is_its_zeta():
    """The figure's fourth panel: -(dlnS/dlnk + 1)/2 over 3 bins is zeta exactly for S ~
    k^-(1+2 zeta), and shows the crossover of a Family-Vicsek spectrum (flat, -1/2, below
    k_c)."""
    from granular_rt.plotting.scaling import local_zeta

    dk = np.geomspace(0.01, 1.0, 17)
    for zeta in (0.5, 0.75):
        k, z_eff = local_zeta(dk, 3.0 * dk ** -(1 + 2 * zeta))
        np.testing.assert_allclose(z_eff, zeta, atol=1e-12)
        assert k.size == dk.size - 2
    # flat below k_c = 0.1, k^-2.5 above: the local exponent goes from -1/2 to 0.75
    _, z_eff = local_zeta(dk, 1.0 / (1.0 + (dk / 0.1) ** 2.5))
    assert abs(z_eff[0] + 0.5) < 0.02 and abs(z_eff[-1] - 0.75) < 0.02


def test_time_window_takes_records_a_dem_step_off_their_nominal_time():
    """Runs record at the DEM step nearest each nominal time (0.10000005 s for 0.1 s): the
    window [0, 0.1] s must keep that record and drop the next one (0.105 s)."""
    import xarray as xr

    from granular_rt.analysis.scaling import restrict_times

    t = np.arange(0, 0.1201, 0.005) + 4.7e-8
    ds = xr.Dataset({"power": (("time", "k"), np.ones((t.size, 3)))},
                    coords={"time": t, "k": [0.0, 1.0, 2.0]})
    kept = restrict_times([ds], (0.0, 0.1))[0]["time"].values
    assert kept.size == 21
    assert abs(kept[-1] - 0.1) < 1e-6
