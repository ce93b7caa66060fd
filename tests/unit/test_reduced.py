"""The reduced field (grt reduce) and the analysis cell (grt profiles --cell)."""

import numpy as np
import pytest
import xarray as xr

from granular_rt.analysis.profiles import profiles_from_fields
from granular_rt.analysis.reduced import encoding, reduce_fields
from granular_rt.analysis.spectra import AnalysisError
from granular_rt.cli import main
from granular_rt.io import write_atomic
from granular_rt.testing import banded_fields as _fields

D = 1e-4  # (banded_fields' grain diameter [m])


@pytest.fixture
def fields():
    return _fields([70, 66, 61, 58], nx=64, ny=100, seed=3)


def _written(ds, path):
    write_atomic(ds, path, encoding(ds))
    with xr.open_dataset(path) as r:
        return r.load()


def test_profiles_of_the_reduced_field_are_the_fields_own(fields, tmp_path):
    reduced = _written(reduce_fields(fields), tmp_path / "r.nc")
    step = float(reduced.attrs["quantization_step"])
    assert reduced["solid_fraction_near_front"].encoding["dtype"] == np.int8  # CF packed bytes
    for band in (5, 10, 20):
        for cell in (None, 2.0):
            a = profiles_from_fields(fields, band=band, cell=cell)
            b = profiles_from_fields(reduced, band=band, cell=cell)
            np.testing.assert_array_equal(a.time, b.time)
            np.testing.assert_allclose(a.front_height, b.front_height, rtol=0, atol=1e-6 * D)
            assert abs(a.density_profile - b.density_profile).max() <= step / 2 + 1e-9


def test_the_reduced_window_and_its_limits(fields, tmp_path):
    r = reduce_fields(fields, below=12, above=3)
    assert r.sizes["row"] == 15 and r.attrs["window_below_d"] == 12
    assert (r.window_start >= 0).all()
    with pytest.raises(AnalysisError, match="band reaches rows outside the reduced window"):
        profiles_from_fields(r, band=14)
    with pytest.raises(AnalysisError, match="must be > 0"):
        reduce_fields(fields, below=0)


def test_an_analysis_cell_is_a_block_mean_of_the_fields_cells(fields):
    """At cells of 2 d the profile is the mean of each pair of the 1 d profile's points
    (the band's rows are the coarse ones, whose centres lie in the band)."""
    fine = profiles_from_fields(fields, band=10)
    coarse = profiles_from_fields(fields, band=10, cell=2.0)
    assert coarse.sizes["x"] == 32 and coarse.attrs["cell_d"] == 2.0
    np.testing.assert_allclose(coarse.x, fine.x.values.reshape(-1, 2).mean(axis=1))
    # the front is the same (found on the field's own rows)
    np.testing.assert_allclose(coarse.front_height, fine.front_height)
    # a uniform band gives the same mean either way; here the band's sine survives
    # averaging pairs within a few percent
    np.testing.assert_allclose(
        coarse.density_profile.mean("x"), fine.density_profile.mean("x"), atol=0.02
    )
    with pytest.raises(AnalysisError, match="not a multiple of the field's 1 d"):
        profiles_from_fields(fields, cell=1.5)


def test_reduce_on_the_command_line(fields, tmp_path, capsys):
    src = write_atomic(fields, tmp_path / "fields.nc")
    out = tmp_path / "reduced.nc"
    assert main(["reduce", str(src), "-o", str(out)]) == 0
    assert "MB of fields" in capsys.readouterr().err
    prof = tmp_path / "p.nc"
    assert main(["profiles", str(out), "-o", str(prof), "--cell", "2"]) == 0
    with xr.open_dataset(prof) as p:
        assert p.sizes["x"] == 32
    assert main(["profiles", str(out), "-o", str(prof), "--cell", "0.3"]) == 2
    assert "not a multiple" in capsys.readouterr().err


def test_an_incomplete_run_is_analysed_only_when_asked(fields, tmp_path, capsys):
    """A fields file marked complete = 0 (a run still going) is refused by grt profiles and
    grt reduce unless --allow-incomplete, and then the output says so."""
    src = write_atomic(fields.assign_attrs(complete=0), tmp_path / "fields.nc")
    prof = tmp_path / "p.nc"
    for cmd in (
        ["profiles", str(src), "-o", str(prof)],
        ["reduce", str(src), "-o", str(tmp_path / "r.nc")],
    ):
        assert main(cmd) == 2
        assert "marked incomplete" in capsys.readouterr().err
        assert main(cmd + ["--allow-incomplete"]) == 0
    with xr.open_dataset(prof) as p:
        assert p.attrs["complete"] == 0
    from granular_rt.analysis.spectra import spectra_dataset

    with xr.open_dataset(prof) as p:
        assert spectra_dataset([p.load()]).attrs["complete"] == 0
