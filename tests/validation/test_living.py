"""The fits use each run only while its front lives: from its band's filling to its front's
end (granular_rt.analysis.lifetime.living_window), run by run."""

import numpy as np
import pytest

from granular_rt import testing
from granular_rt.analysis.lifetime import BROKE_THROUGH, band_filled, living_window
from granular_rt.analysis.scaling import fit_group
from granular_rt.analysis.spectra import spectra_dataset
from granular_rt.analysis.times import every_time, living_coverage

SIZES = (80e-6, 210e-6, 570e-6)  # [m]
TIMES = np.round(np.linspace(0.02, 0.3, 29), 6)  # [s], records 10 ms apart


def test_band_fills_at_three_quarters_of_its_median():
    t = np.arange(10) * 0.01
    mean = np.array([0.01, 0.05, 0.2, 0.31, 0.4, 0.38, 0.42, 0.4, 0.9, 0.9])
    # median up to 0.07 s: 0.345 -> level 0.259: the first record at or above is 0.03 s
    assert band_filled(t, mean, end=0.07) == pytest.approx(0.03)
    assert band_filled(t, mean, end=0.07, fill=0.5) == pytest.approx(0.02)
    assert band_filled(t, np.zeros(10), end=0.05) == 0.0  # nothing to fill: from the start


def test_living_window_of_a_front_that_fills_and_breaks_through():
    rng = np.random.default_rng(1)
    ds = testing.family_vicsek_surrogate(rng, [140e-6], TIMES, n_replicates=1)[0]
    ds = testing.with_front(ds, rng, fills_at=0.05, ends_at=0.17)
    w = living_window(ds)
    assert (w.start, w.end, w.reason) == (pytest.approx(0.05), pytest.approx(0.17), BROKE_THROUGH)


def _dying_group(seed, ends, fills=0.04, dead_noise=1.0, **surrogate):
    """Three sizes x three replicates of the peaked surrogate (0.75, 1), the replicates'
    fronts breaking through at ``ends`` [s] (one per replicate), then noise."""
    rng = np.random.default_rng(seed)
    group = []
    for d in SIZES:
        reps = testing.family_vicsek_surrogate(
            rng, [d], TIMES, n_points=1024, n_replicates=len(ends), low_k_exponent=2.0, **surrogate
        )
        reps = [
            testing.with_front(r, rng, fills_at=fills, ends_at=e, dead_noise=dead_noise)
            for r, e in zip(reps, ends, strict=True)
        ]
        group.append(spectra_dataset(reps))
    return group


def test_a_dead_front_contributes_no_later_time():
    ends = (0.15, 0.2, 0.25)
    group = _dying_group(3, ends)
    ds = group[0]
    alive = ds["replicate_alive"].values.astype(bool)
    t = ds["time"].values
    for r, end in enumerate(ends):
        assert not alive[r, t > end + 1e-9].any() and alive[r, (t >= 0.04) & (t <= end)].all()
        assert not alive[r, t < 0.04 - 1e-9].any()  # before the band filled
    # a dead front's rows are noise of a thousand times the interface's variance: were
    # any of them used, the collapse could not give the truth
    var = ds["replicate_variance"].values[2]
    assert var[t > 0.25].min() > 1e3 * var[t <= 0.25].max()
    coverage = dict(living_coverage(group))
    assert coverage[0.04] == 9 and coverage[0.15] == 9 and coverage[0.16] == 6
    assert coverage[0.25] == 3 and 0.26 not in coverage
    res = fit_group(group, n_boot=0)
    assert res.t_window == (pytest.approx(0.04), pytest.approx(0.25))
    assert res.coverage_runs == "9 runs 0.04-0.15 s, 6 runs 0.16-0.2 s, 3 runs 0.21-0.25 s"
    # measured: zeta 0.761, z 0.990 (with the dead fronts' times: 0.79, 0.30)
    assert res.zeta.value == pytest.approx(0.75, abs=0.05)
    assert res.z.value == pytest.approx(1.0, abs=0.1)
    # the same files fitted with the dead fronts' times read nothing like it
    dead = fit_group(every_time(group), n_boot=0)
    assert not (abs(dead.zeta.value - 0.75) < 0.1 and abs(dead.z.value - 1.0) < 0.2)


def test_the_living_window_fit_recovers_the_surrogate_exponents():
    group = _dying_group(4, (0.16, 0.21, 0.3))
    res = fit_group(group, n_boot=20)
    # measured: zeta 0.735 +- 0.029, z 0.969 +- 0.016, beta 0.735 +- 0.012
    for key, truth, tol in (("zeta", 0.75, 0.05), ("z", 1.0, 0.1), ("beta", 0.75, 0.05)):
        e = res.exponent(key)
        assert e.determined and e.value == pytest.approx(truth, abs=tol), (key, e.value)


def test_a_single_run_cut_into_segments_counts_as_one_run():
    rng = np.random.default_rng(5)
    group = []
    for d, ends in ((80e-6, 0.2), (210e-6, 0.25)):
        rep = testing.family_vicsek_surrogate(rng, [d], TIMES, n_points=1024, n_replicates=1)[0]
        group.append(spectra_dataset([testing.with_front(rep, rng, fills_at=0.04, ends_at=ends)]))
    assert [ds.sizes["replicate"] for ds in group] == [4, 4]  # (segments: the bootstrap's)
    assert dict(living_coverage(group))[0.1] == 2
    res = fit_group(group, n_boot=0)
    assert res.n_runs == 2
    assert res.coverage_runs == "2 runs 0.04-0.2 s, 1 run 0.21-0.25 s"


def test_records_a_fraction_of_a_step_apart_are_one_time():
    """Runs of different time steps record at the step nearest each nominal time, up to
    half a step away: those times are one time of the coverage, never two."""
    rng = np.random.default_rng(6)
    group = []
    for d, shift in ((80e-6, -3.5e-7), (140e-6, 0.0), (210e-6, 5.7e-7)):
        reps = testing.family_vicsek_surrogate(rng, [d], TIMES + shift, n_replicates=2)
        group.append(spectra_dataset(reps))
    coverage = living_coverage(group)
    assert [n for _, n in coverage] == [6] * len(coverage)
    assert len(coverage) == int((TIMES > 0).sum())
