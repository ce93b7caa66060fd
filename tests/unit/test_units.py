"""Units are read, not assumed: every unit of a variable's class converts to the same
analysis, every other unit is refused in one line (granular_rt.units)."""

from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from hypothesis import given, settings
from hypothesis import strategies as st

from granular_rt.analysis.profiles import profiles_from_fields
from granular_rt.cli import main
from granular_rt.errors import AnalysisError
from granular_rt.io import open_input
from granular_rt.units import CANONICAL, EXPECTED, in_si

ROOT = Path(__file__).resolve().parents[2]
REDUCED = ROOT / "data" / "paper" / "hele_shaw" / "fluid~air_viscosity~18_diameter~140_seed~0.nc"


@pytest.fixture(scope="module")
def reduced():
    return open_input(REDUCED, "a reduced field")


def _in_unit(ds: xr.Dataset, name: str, unit: str) -> xr.Dataset:
    """ds with ``name`` given in ``unit`` (its values divided by the unit's factor)."""
    factor = CANONICAL[unit][1]
    out = ds.copy()
    var = out[name]
    values = var.values / factor
    attrs = {**var.attrs, "units": unit}
    if name in out.coords:
        return out.assign_coords({name: (var.dims, values, attrs)})
    out[name] = (var.dims, values, attrs)
    return out


def _family(ds):
    """(variable, unit) for every variable of ds the analysis reads and every unit of its
    class."""
    return [
        (str(n), u)
        for n in [*ds.coords, *ds.data_vars]
        if str(n) in EXPECTED
        for u, (si, _) in CANONICAL.items()
        if si == EXPECTED[str(n)]
    ]


def _other_class(ds):
    return [
        (str(n), u)
        for n in [*ds.coords, *ds.data_vars]
        if str(n) in EXPECTED
        for u, (si, _) in CANONICAL.items()
        if si != EXPECTED[str(n)]
    ]


def test_the_families_are_not_empty(reduced):
    """Four variables of a reduced field (x, y, time, two solid fractions) in every unit."""
    names = {n for n, _ in _family(reduced)}
    assert names == {"x", "y", "time", "mean_solid_fraction", "solid_fraction_near_front"}
    assert len(_family(reduced)) >= 40 and len(_other_class(reduced)) >= 150


def test_every_unit_of_a_class_gives_the_same_profiles(reduced):
    """The density profiles and fronts of the field given in any unit of each variable's
    class equal the SI field's (to the float32 rounding of the stored values: 1e-6
    relative)."""
    ref = profiles_from_fields(reduced)
    for name, unit in _family(reduced):
        converted = in_si(_in_unit(reduced, name, unit), "f")
        out = profiles_from_fields(converted)
        for v in ("density_profile", "front_height"):
            assert np.allclose(out[v].values, ref[v].values, rtol=1e-6, atol=1e-12), (name, unit)
        assert np.allclose(out.time.values, ref.time.values, rtol=1e-12), (name, unit)


def test_a_unit_of_another_class_is_refused(reduced):
    for name, unit in _other_class(reduced):
        with pytest.raises(AnalysisError, match=rf"f: {name} in units .*must be in"):
            in_si(_in_unit(reduced, name, unit), "f")


@settings(max_examples=60, deadline=None)
@given(unit=st.text(max_size=12).filter(lambda u: " ".join(u.split()) not in CANONICAL))
def test_a_unit_nobody_listed_is_refused(reduced, unit):
    ds = reduced.copy()
    ds["time"].attrs["units"] = unit
    with pytest.raises(AnalysisError, match="time in units .* does not convert"):
        in_si(ds, "f")


@pytest.mark.parametrize("name", ["time", "x", "mean_solid_fraction"])
def test_a_file_must_say_its_units(reduced, name):
    ds = reduced.copy()
    del ds[name].attrs["units"]
    with pytest.raises(AnalysisError, match=f"{name} has no units attribute"):
        in_si(ds, "f")
    in_si(ds, "f", require=False)  # (a dataset built in memory may leave them out)


def test_the_cli_reads_percent_and_milliseconds(reduced, tmp_path):
    """grt profiles of the field written in % and ms equals the SI field's."""
    odd = _in_unit(
        _in_unit(_in_unit(reduced, "solid_fraction_near_front", "%"), "time", "ms"),
        "mean_solid_fraction",
        "%",
    )
    odd.to_netcdf(tmp_path / "odd.nc")
    reduced.to_netcdf(tmp_path / "si.nc")
    for name in ("odd", "si"):
        assert (
            main(["profiles", str(tmp_path / f"{name}.nc"), "-o", str(tmp_path / f"{name}_p.nc")])
            == 0
        )
    with xr.open_dataset(tmp_path / "odd_p.nc") as a, xr.open_dataset(tmp_path / "si_p.nc") as b:
        assert np.allclose(a.density_profile, b.density_profile, rtol=1e-6)
        assert np.allclose(a.time, b.time, rtol=1e-9) and a.time.attrs["units"] == "s"
        assert float(a.density_profile.max()) < 2.0  # (not 100 times the fraction)


def _profiles(seed, **attrs):
    from granular_rt.testing import edwards_wilkinson

    rng = np.random.default_rng(seed)
    ds = edwards_wilkinson(rng, 128, np.linspace(1, 20, 6))[0]
    ds.attrs.update(attrs)
    return ds


def test_replicates_must_share_the_fluid_and_be_different_runs():
    """Profiles of air and water, or of two viscosities, are not replicates; nor is one
    run given twice (in any position among the others)."""
    from granular_rt.analysis.spectra import spectra_dataset

    air = [_profiles(s, fluid="air", viscosity=1.8e-5) for s in range(3)]
    spectra_dataset(air)  # (three runs of one fluid)
    for other in ({"fluid": "water"}, {"viscosity": 1e-3}):
        mixed = [*air[:2], _profiles(7, **{"fluid": "air", "viscosity": 1.8e-5, **other})]
        with pytest.raises(AnalysisError, match="must share the fluid"):
            spectra_dataset(mixed)
    for i in range(3):
        for j in range(i + 1, 4):
            group = [*air, _profiles(9, fluid="air", viscosity=1.8e-5)]
            group[j] = group[i]
            with pytest.raises(AnalysisError, match="one run given twice"):
                spectra_dataset(group, names=[f"r{k}" for k in range(4)])


def test_a_group_s_points_may_differ_in_fluid_but_not_repeat_a_run():
    """A group spans points: the liquids' viscosities at one clock are one group (its points'
    fluids differ), but one point's spectra given twice are refused."""
    from granular_rt.analysis.scaling import fit_group
    from granular_rt.analysis.spectra import spectra_dataset

    points = [
        spectra_dataset(
            [_profiles(3 * p + s, fluid=f"liquid_{mu}uPas", viscosity=mu * 1e-6) for s in range(3)]
        )
        for p, mu in enumerate((18, 73, 900))
    ]
    res = fit_group(points, names=["a", "b", "c"], n_boot=0)
    assert res.n_runs == 9  # every run of the three points entered the fit
    with pytest.raises(AnalysisError, match="one run given twice"):
        fit_group([points[0], points[0]], names=["a", "a again"], n_boot=0)
