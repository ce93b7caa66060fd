"""The exponent estimators recover known answers, with honest errors and verdicts.

Known-answer interfaces of granular_rt.testing, each at three grain sizes (lengths and the
lattice in units of d, the same times: they collapse in units of d) with replicates:
Edwards-Wilkinson (zeta 1/2, z 2, beta 1/4), the single-step model of the KPZ class (1/2,
3/2, 1/3) and Family-Vicsek surrogates with the paper's exponents (0.75, 1, 0.75), with a
monotonic and with a peaked scaling function."""

import math

import numpy as np
import pytest

from granular_rt import testing
from granular_rt.analysis import collapse as col
from granular_rt.analysis.binning import binned_group
from granular_rt.analysis.scaling import fit_group
from granular_rt.analysis.spectra import AnalysisError, spectra_dataset
from granular_rt.analysis.times import restrict_times

SIZES = (80e-6, 210e-6, 570e-6)  # [m]
TIMES = np.geomspace(0.02, 1.0, 12)  # [s]
FV = (0.75, 1.0, 0.75)


def _group(make, seed):
    rng = np.random.default_rng(seed)
    return [spectra_dataset(make(rng, d)) for d in SIZES]


def _fv_group(seed, low_k_exponent=0.0, periodic=False, n_points=1024, n_replicates=6):
    return _group(
        lambda rng, d: testing.family_vicsek_surrogate(
            rng,
            [d],
            TIMES,
            n_points=n_points,
            n_replicates=n_replicates,
            periodic=periodic,
            low_k_exponent=low_k_exponent,
        ),
        seed,
    )


def _shifted(truth):
    """Exponents 0.2 away from the truth, in zeta and in z (beta = zeta / z with them)."""
    zeta, z, _ = truth
    return {f"zeta{s:+.1f}": (zeta + s, z, (zeta + s) / z) for s in (-0.2, 0.2)} | {
        f"z{s:+.1f}": (zeta, z + s, zeta / (z + s)) for s in (-0.2, 0.2)
    }


@pytest.fixture(scope="module")
def ew():
    # the continuum's dispersion (exact Family-Vicsek): the lattice's bends the spectra near
    # the cut (testing.edwards_wilkinson)
    group = _group(
        lambda rng, d: testing.edwards_wilkinson(
            rng, 1024, np.geomspace(10, 3000, 12), n_replicates=8, grain_diameter=d, lattice=False
        ),
        11,
    )
    return fit_group(group, n_boot=40, references={"truth": (0.5, 2.0, 0.25)})


@pytest.fixture(scope="module")
def kpz():
    times = np.unique(np.geomspace(50, 8000, 12).astype(int))
    group = _group(
        lambda rng, d: testing.single_step(rng, 1024, times, n_replicates=8, grain_diameter=d), 0
    )
    return fit_group(group, n_boot=40, references={"truth": (0.5, 1.5, 1 / 3)})


@pytest.fixture(scope="module", params=[0.0, 2.0], ids=["monotonic", "peaked"])
def surrogate(request):
    group = _fv_group(13, low_k_exponent=request.param)
    refs = {"truth": FV} | _shifted(FV)
    return request.param, group, fit_group(group, n_boot=40, references=refs)


def _assert_close(r, truth, tol_z=0.1):
    zeta, z, beta = truth
    assert r.zeta.value == pytest.approx(zeta, abs=0.05)
    assert r.z.value == pytest.approx(z, abs=tol_z)
    assert r.beta.value == pytest.approx(beta, abs=0.05)
    for key in ("zeta", "z", "beta"):
        e = r.exponent(key)
        assert e.determined, (key, e.status)
        assert e.stat > 0 and e.sys > 0  # both parts measured, never +- 0


def _assert_truth_in_region(r, truth):
    zeta, z, _ = truth
    assert r.zeta.interval[0] <= zeta <= r.zeta.interval[1], r.zeta.interval
    assert r.z.interval[0] <= z <= r.z.interval[1], r.z.interval
    test = r.tests["truth"]
    assert test.p_collapse >= 0.05 and test.verdict.startswith("consistent"), test


def test_edwards_wilkinson(ew):
    # measured: zeta 0.49, z 1.97, beta 0.25
    _assert_close(ew, (0.5, 2.0, 0.25))
    _assert_truth_in_region(ew, (0.5, 2.0, 0.25))
    assert ew.zeta_s.value == pytest.approx(0.5, abs=0.05)
    assert ew.zeta_hdc.value == pytest.approx(0.5, abs=0.05)
    assert ew.plateau.found and ew.plateau.value == pytest.approx(0.5, abs=0.05)


def test_kpz_single_step(kpz):
    """The single-step model at t <= 8000 (L = 1024) still has its known corrections to
    scaling (an effective beta below 1/3 at early times): the estimates are within the
    issue's tolerances, and the truth within three total errors; its statistical precision
    (zeta +- 0.003) resolves the corrections, so the truth need not lie in the statistical
    region."""
    _assert_close(kpz, (0.5, 1.5, 1 / 3), tol_z=0.15)
    for key, truth in (("zeta", 0.5), ("z", 1.5), ("beta", 1 / 3)):
        e = kpz.exponent(key)
        assert abs(e.value - truth) <= 3 * e.error, (key, e.value, e.error)


def test_family_vicsek_surrogates(surrogate):
    _, _, r = surrogate
    _assert_close(r, FV)
    _assert_truth_in_region(r, FV)
    assert r.tau.value == pytest.approx(0.01, rel=0.15)  # the crossover at X = 1
    assert r.plateau.found and r.plateau.value == pytest.approx(0.75, abs=0.05)
    assert r.zeta_s.value == pytest.approx(0.75, abs=0.05)
    assert r.n_runs == 18 and r.n_boot == 40
    assert r.status == "ok"


def test_family_vicsek_keeps_its_high_k_branches_still(surrogate, ew, kpz):
    """kappa (S ~ t^kappa above 3 k_c) is 0 under Family-Vicsek scaling: measured 0.03, 0.02
    on the surrogates, 0.00 on Edwards-Wilkinson and the single-step model."""
    _, _, r = surrogate
    for res in (r, ew, kpz):
        assert abs(res.kappa.value) < 0.05, res.kappa
        assert res.zeta_s.value == pytest.approx(res.zeta.value, abs=0.05)


def test_anomalous_scaling_is_told_apart():
    """A surrogate with intrinsic anomalous scaling (global zeta 0.5, spectral zeta_s 1.0,
    z 1: the high-k branches fall as t^(2 (zeta - zeta_s) / z) = t^-1): the collapse gives
    the global zeta, the slope above k_c zeta_s, and kappa the branches' motion (measured:
    0.495, 0.985, -0.96)."""
    rng = np.random.default_rng(31)
    group = [
        spectra_dataset(
            testing.family_vicsek_surrogate(
                rng,
                [d],
                np.geomspace(0.02, 1.0, 16),
                n_points=1024,
                n_replicates=6,
                zeta=0.5,
                low_k_exponent=2.0,
                spectral_zeta=1.0,
            )
        )
        for d in SIZES
    ]
    r = fit_group(group, n_boot=20)
    assert r.zeta.value == pytest.approx(0.5, abs=0.05)
    assert r.z.value == pytest.approx(1.0, abs=0.1)
    assert r.zeta_s.value == pytest.approx(1.0, abs=0.05)
    assert r.kappa.value == pytest.approx(-1.0, abs=0.1)
    assert r.plateau.found and r.plateau.value == pytest.approx(1.0, abs=0.05)


def test_the_consistency_test_rejects_exponents_0_2_away(surrogate):
    _, _, r = surrogate
    for name in _shifted(FV):
        t = r.tests[name]
        assert t.verdict.startswith("inconsistent"), (name, t)
        assert t.p_collapse < 0.05 and t.rejected >= 0.9, (name, t)
        assert t.quality > 1.5 * t.quality_best, (name, t)


def test_a_fixed_window_misreads_a_peaked_spectrum_the_collapse_does_not():
    """On the peaked surrogate, a zeta window that reaches into the crossover reads its
    shape as zeta (the issue: 0.54-0.87 by the bump's height); the collapse, which assumes no
    shape of g, keeps the truth."""
    group = _fv_group(17, low_k_exponent=2.0, n_points=512, n_replicates=4)
    r = fit_group(group, n_boot=0, k_window=(0.02, 0.2))
    assert abs(r.zeta_s.value - 0.75) > 0.1  # measured: 0.61
    assert r.zeta.value == pytest.approx(0.75, abs=0.05)


def test_the_periodic_surrogate_unwindowed():
    r = fit_group(_fv_group(14, periodic=True, n_points=1024, n_replicates=4), n_boot=0)
    _assert_close_values(r, FV)


def _assert_close_values(r, truth):
    for key, v in zip(("zeta", "z", "beta"), truth, strict=True):
        assert r.exponent(key).value == pytest.approx(v, abs=0.05 if key != "z" else 0.1)


def test_bin_positions_are_the_mean_log_k_of_their_modes():
    """On an exact power law, bins at the mean log k of their modes (holding the mean log S)
    give its exponent; at the centres of their edges they read it too shallow (the issue:
    0.706 for 0.75 in cells 100-200 d wide)."""
    n = 150
    ds = spectra_dataset(
        testing.fractional_brownian(np.random.default_rng(0), n, 0.5, n_profiles=3, n_replicates=3)
    )
    k = ds["k"].values
    for zeta in (0.75, 1.0):
        s = np.zeros(k.size)
        s[1:] = k[1:] ** -(1 + 2 * zeta)
        ds["replicate_power"].values[:] = s
        c = binned_group([ds])[0]
        m = (c.dk >= 0.3) & (c.dk <= 1.05)
        assert m.sum() >= 4
        slope = np.polyfit(np.log(c.dk[m]), c.log_power[m], 1)[0]
        assert -(slope + 1) / 2 == pytest.approx(zeta, abs=1e-6)


def test_the_log_of_a_bin_mean_is_corrected_for_its_bias():
    """ln(mean of n exponential ordinates) is low by psi(n) - ln n on average (-0.13 for the
    n = 4 segments of one replicate): corrected, a white spectrum reads white in every bin,
    the sparse low-k ones too."""
    rng = np.random.default_rng(5)
    ds = spectra_dataset(testing.fractional_brownian(rng, 1024, 0.5, n_profiles=12))
    assert ds.sizes["replicate"] == 4
    ds["replicate_power"].values[:] = rng.exponential(1.0, ds["replicate_power"].shape)
    curves = binned_group([ds])
    low = np.mean([c.log_power[:3] for c in curves])  # bins of 1 or 2 modes
    assert low == pytest.approx(0.0, abs=0.05)  # uncorrected: -0.13


def test_a_collapse_at_a_bound_reports_nan_and_why():
    """Spectra that do not change in time collapse perfectly at any z only if S (dk)^(1+2
    zeta) is flat: zeta = -1/2 for white noise, below the search box: nan with the reason,
    never a number at the bound."""
    rng = np.random.default_rng(2)
    group = []
    for d in SIZES[:2]:
        runs = []
        for _ in range(3):
            prof = rng.standard_normal((TIMES.size, 256))
            runs.append(testing.profile_dataset(prof, TIMES, d, d, True))
        group.append(spectra_dataset(runs))
    r = fit_group(group, n_boot=10)
    assert math.isnan(r.zeta.value)
    assert "search bound zeta = 0" in r.zeta.status
    assert r.status in ("partial", "failed")
    assert "zeta:" in r.reasons()


def test_a_collapse_that_does_not_constrain_z_reports_nan():
    """Two times only a few percent apart: every z from the box collapses them as well, the
    region reaches the box's bounds, and z is reported as not constrained."""
    group = _fv_group(19, n_points=512, n_replicates=4)
    group = [ds.isel(time=[5, 6]).assign_coords(time=[0.1, 0.102]) for ds in group]
    r = fit_group(group, n_boot=30)
    assert math.isnan(r.z.value)
    assert "not constrained" in r.z.status or "search bound" in r.z.status


def test_collapse_quality_separates_right_from_wrong_exponents():
    """The quality rises away from the truth: z 25-30 % off by a factor 1.4-1.7, zeta 0.25 off
    by ~3 (measured on two seeds; whether a rise rejects is the bootstrap test's call)."""
    curves = binned_group(_fv_group(13, n_points=512, n_replicates=4))
    data = col.collapse_data(curves)
    best = col.best_point(data)
    assert best.quality < 2.0
    for zeta, z, factor in (
        (0.75, 1.3, 1.3),
        (0.75, 0.75, 1.3),
        (0.5, 1.0, 2.0),
        (1.0, 1.0, 2.0),
        (0.5, 2.0, 4.0),
    ):
        assert col.quality(data, zeta, z) > factor * best.quality, (zeta, z)


def test_bootstrap_errors_cover_the_truth_in_most_repetitions():
    hits = {"zeta": 0, "z": 0, "beta": 0}
    n = 6
    for seed in range(n):
        r = fit_group(_fv_group(100 + seed, n_points=512, n_replicates=4), n_boot=15)
        for key, truth in zip(("zeta", "z", "beta"), FV, strict=True):
            e = r.exponent(key)
            hits[key] += abs(e.value - truth) <= 2 * e.error
    assert hits["zeta"] >= 4 and hits["z"] >= 4 and hits["beta"] >= 4, hits


def test_alternative_analyses_enter_the_systematic_error():
    """Alternatives of the same runs (here: the same surrogate with a 10 % bias of its
    amplitude growth, as a different band might give) add their shift to sys, per choice."""
    group = _fv_group(23, n_points=512, n_replicates=4)
    other = []
    for ds in group:
        o = ds.copy(deep=True)
        o["replicate_power"].values *= (o.time.values[None, :, None] / 0.1) ** 0.2
        o.attrs["band_height_d"] = 20.0
        other.append(o)
    r = fit_group(group, n_boot=0, alternatives={"band": [other]})
    assert "band" in r.zeta.sys_parts and r.zeta.sys_parts["band"] > 0.02
    assert r.zeta.sys >= r.zeta.sys_parts["band"]
    assert any(choice == "band" and label == "band 20 d" for choice, label, _ in r.variants)


def test_a_group_with_one_time_or_bad_spectra_is_refused():
    group = _fv_group(15, n_points=256, n_replicates=2)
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
    group = [
        spectra_dataset(
            testing.family_vicsek_surrogate(rng, [d], TIMES, n_points=2048, n_replicates=1)
        )
        for d in SIZES
    ]
    assert group[0].attrs["samples"] == "4 segments of the single replicate's profile"
    assert group[0].sizes["replicate"] == 4
    r = fit_group(group, n_boot=20)
    assert r.zeta.stat > 0  # a bootstrap error, not only the systematic one
    for key, truth in zip(("zeta", "z", "beta"), FV, strict=True):
        e = r.exponent(key)
        assert abs(e.value - truth) <= 3 * e.error, (key, e.value, e.error)


def test_the_local_exponent_of_a_power_law_is_its_zeta():
    """-(dlnS/dlnk + 1)/2 over 3 bins is zeta exactly for S ~ k^-(1+2 zeta), and shows the
    crossover of a Family-Vicsek spectrum (flat, -1/2, below k_c)."""
    from granular_rt.analysis.local_exponent import local_zeta

    dk = np.geomspace(0.01, 1.0, 17)
    for zeta in (0.5, 0.75):
        k, z_eff = local_zeta(dk, 3.0 * dk ** -(1 + 2 * zeta))
        np.testing.assert_allclose(z_eff, zeta, atol=1e-12)
        assert k.size == dk.size - 2
    _, z_eff = local_zeta(dk, 1.0 / (1.0 + (dk / 0.1) ** 2.5))
    assert abs(z_eff[0] + 0.5) < 0.02 and abs(z_eff[-1] - 0.75) < 0.02


def test_no_plateau_is_reported_with_the_range_the_local_exponent_spans():
    """A spectrum that bends all the way (a Lorentzian squared: the local exponent runs from
    -1/2 to 1.5) has no half decade of constant local exponent."""
    from granular_rt.analysis.local_exponent import plateau

    rng = np.random.default_rng(8)
    ds = spectra_dataset(testing.fractional_brownian(rng, 1024, 0.5, n_profiles=6))
    k = ds["k"].values
    ds["replicate_power"].values[:] = (1.0 / (1.0 + (k / 0.3) ** 2) ** 2).astype(np.float32)
    p = plateau(binned_group([ds]), math.nan, math.nan)
    assert not p.found and "no plateau of 0.5 decade" in p.reason and "spans" in p.reason


def test_time_window_takes_records_a_dem_step_off_their_nominal_time():
    """Runs record at the DEM step nearest each nominal time (0.10000005 s for 0.1 s): the
    window [0, 0.1] s must keep that record and drop the next one (0.105 s)."""
    import xarray as xr

    t = np.arange(0, 0.1201, 0.005) + 4.7e-8
    ds = xr.Dataset(
        {"power": (("time", "k"), np.ones((t.size, 3)))}, coords={"time": t, "k": [0.0, 1.0, 2.0]}
    )
    kept = restrict_times([ds], (0.0, 0.1))[0]["time"].values
    assert kept.size == 21
    assert abs(kept[-1] - 0.1) < 1e-6


@pytest.mark.parametrize("periodic", [True, False], ids=["periodic", "walled"])
def test_beta_of_a_peaked_scaling_function_over_the_runs_times(periodic):
    """beta from the width on the surrogate whose scaling function rises to three times its
    large-X value at the crossover (peak_height 6), over the runs' span of times (0.03-0.23
    s, records every 5 ms) in the experiment's 400 d cells, three sizes x three replicates:
    the width's log is corrected for its bias at its effective degrees of freedom, which
    fall as the peak moves to the longest wavelengths."""
    rng = np.random.default_rng(7 if periodic else 8)
    times = np.arange(0.03, 0.2301, 0.005)
    group = [
        spectra_dataset(
            testing.family_vicsek_surrogate(
                rng,
                [d],
                times,
                n_points=400,
                n_replicates=3,
                low_k_exponent=2.0,
                peak_height=6.0,
                periodic=periodic,
            )
        )
        for d in (80e-6, 140e-6, 210e-6)
    ]
    res = fit_group(group, n_boot=0)
    # measured: 0.741 (periodic), 0.742 (walled); over 16 seeds at the true z and tau,
    # 0.752 +- 0.012 (one seed's scatter)
    assert res.beta.value == pytest.approx(0.75, abs=0.05)
