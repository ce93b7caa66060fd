"""Detachment front and profiles under it, on fields whose answer is known."""

import numpy as np
import pytest
import xarray as xr

from granular_rt.analysis.front import front_height, pack_solid_fraction
from granular_rt.analysis.profiles import profiles_from_fields
from granular_rt.analysis.spectra import AnalysisError
from granular_rt.testing import banded_fields

D = 1e-4


def _fields(fronts_d, **kw):
    return banded_fields(fronts_d, diameter=D, **kw)


def test_front_is_found_where_the_pack_ends():
    ds = _fields([60, 55.5, 50.25, 40])
    mean = ds.solid_fraction.values.mean(axis=2)
    s_pack = pack_solid_fraction(mean[0])
    assert s_pack == pytest.approx(0.8, abs=0.005)
    front = front_height(ds.y.values, mean, s_pack, 0.5) / D
    # the crossing of 0.4 between the band row (~0.15) and the pack row (0.8): within a cell
    np.testing.assert_allclose(front, [60, 55.5, 50.25, 40], atol=1.0)
    assert np.all(np.diff(front) < 0)


def test_front_starts_below_a_gap_at_the_top_wall_and_is_nan_without_a_pack():
    ds = _fields([60, 50])
    sf = ds.solid_fraction.values.copy()
    sf[:, -3:, :] = 0.0  # a layer under the top wall without grains
    sf[1] = 0.02  # the pack is gone
    mean = sf.mean(axis=2)
    front = front_height(ds.y.values, mean, 0.8, 0.5) / D
    assert front[0] == pytest.approx(60, abs=1.0) and np.isnan(front[1])


@pytest.mark.parametrize("dilute_rows", [1, 3])
def test_a_thin_dense_skin_over_a_dilute_row_is_not_the_pack(dilute_rows):
    """The ragged top of a pack sunk from the lid: a dense row over dilute ones, under a
    gap at the lid. A dense stretch thinner than front_skin (2 d) is not the pack,
    and the front stays at the pack's base; without the rule it reads the top (a false
    break-through). A roof at least 2 d thick over a dilute layer is the pack's."""
    ds = _fields([60, 60, 60])
    sf = ds.solid_fraction.values.copy()
    sf[:, -1:, :] = 0.0  # a gap against the lid
    sf[1, -2 - dilute_rows : -2, :] = 0.3  # one dense row (y = 98 d) over dilute ones
    sf[2, -4 - dilute_rows : -4, :] = 0.3  # a roof of three rows (96-98 d) over them
    mean = sf.mean(axis=2)
    y = ds.y.values
    front = front_height(y, mean, 0.8, 0.5, skin=2 * D) / D
    assert front[:2] == pytest.approx([60, 60], abs=1.0)
    assert front[2] == pytest.approx(96, abs=1.0)  # the roof's base
    assert front_height(y, mean, 0.8, 0.5)[1] / D > 95  # without the rule: the top


def test_a_record_whose_reduced_window_misses_the_band_keeps_its_front():
    """A reduced field whose window at one record was placed by another front (an earlier
    rule's): that record's profile is dropped and listed, its front stays in
    front_height_all, and the front's life reads through it."""
    from granular_rt.analysis.lifetime import lifetime_row
    from granular_rt.analysis.reduced import reduce_fields

    fronts = [70, 68, 66, 64, 62, 60, 58, 56]
    reduced = reduce_fields(_fields(fronts, ny=100), below=12, above=3)
    reduced["window_start"].values[3] = 100 - 15  # a window at the lid
    p = profiles_from_fields(reduced, band=10)
    assert p.attrs["unheld_times"] == "0.03" and 0.03 not in p.time.values
    np.testing.assert_allclose(p.front_height_all.values / D, fronts, atol=1.0)
    row = lifetime_row(p, "fluid~air_viscosity~18_diameter~100_seed~0")
    assert row["reason"] == "the run's end" and row["front_ends_s"] == pytest.approx(0.07)


def test_profiles_average_the_band_under_the_front():
    ds = _fields([70, 65, 60])
    p = profiles_from_fields(ds, band=10, threshold=0.5)
    x = ds.x.values
    want = 0.05 + 0.1 * (1 + np.sin(2 * np.pi * 4 * x / (64 * D)))
    assert p.sizes["time"] == 3
    for i in range(3):
        np.testing.assert_allclose(p.density_profile.values[i], want, atol=0.03)
    assert p.attrs["grain_diameter"] == D and p.attrs["band_height_d"] == 10
    assert p.density_profile.attrs["units"] == "1" and p.x.attrs["units"] == "m"


def test_times_whose_band_leaves_the_cell_are_dropped():
    ds = _fields([70, 30, 5])
    p = profiles_from_fields(ds, band=10)
    assert p.sizes["time"] == 2 and p.attrs["dropped_times"] == "0.02"


@pytest.mark.parametrize(
    "mutate, message",
    [
        (lambda d: d.rename(solid_fraction="phi"), "no variable solid_fraction"),
        (lambda d: xr.Dataset(d.data_vars, coords=d.coords), "no attribute grain_diameter"),
        (lambda d: d.isel(time=[0]), "a profile series needs >= 2"),
        (lambda d: d.assign_coords(time=[0.02, 0.01, 0.0]), "time is not increasing"),
    ],
)
def test_bad_fields_are_refused(mutate, message):
    with pytest.raises(AnalysisError, match=message):
        profiles_from_fields(mutate(_fields([70, 65, 60])))


def test_bad_band_and_threshold_are_refused():
    with pytest.raises(AnalysisError, match="threshold 1.5 .*: must be > 0 and < 1"):
        profiles_from_fields(_fields([70, 65]), threshold=1.5)
    with pytest.raises(AnalysisError, match="band -1 d: must be > 0"):
        profiles_from_fields(_fields([70, 65]), band=-1)
