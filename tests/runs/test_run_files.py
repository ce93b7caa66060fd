"""A run's files: the fields file's schema and provenance, grt info, reading while the run
goes, CF and VTK readers, grt.run."""

import time

import netCDF4
import numpy as np
import pytest
import xarray as xr

from granular_rt.cli import main
from granular_rt.config import load_config
from granular_rt.model import derive

from .helpers import EXAMPLE, FIELDS, SMALL, grt, same, simulate_in_background


def test_fields_file_schema_and_provenance(reference):
    path = reference / "fields.nc"
    assert path.exists() and not (reference / "fields.nc.part").exists()
    with xr.open_dataset(path) as ds:
        d = ds.attrs["grain_diameter"]
        assert d == pytest.approx(140e-6)
        assert ds.attrs["complete"] == 1 and ds.attrs["compressible"] == 1
        for key in (
            "fluid",
            "viscosity",
            "porosity_mapping",
            "permeability_closure",
            "seed",
            "config_json",
            "granular_rt_version",
            "created",
        ):
            assert key in ds.attrs
        # the derived record: the stiffness and the criteria it is the stiffer of, the
        # contact time and the step it allows, the coupling's bounds (granular_rt.model)
        cfg = load_config(reference / "config.yaml")
        a = ds.attrs
        assert {k: a[k] for k in derive(cfg).attrs()} == derive(cfg).attrs()
        criteria = a["normal_stiffness_weight"], a["normal_stiffness_impact"]
        assert a["normal_stiffness"] == max(criteria)
        assert a["impact_speed"] == pytest.approx(np.sqrt(2 * 9.81 * 20 * d), rel=1e-12)
        assert (
            a["dem_time_step"]
            == a["dem_time_step_limit"]
            == pytest.approx(a["contact_time"] / cfg.numerics.steps_per_contact, rel=1e-12)
        )
        assert a["coupling_force_change_bound"] == 0.03  # (trend, gas: docs/fluid.md)
        assert a["pressure_tolerance"] == pytest.approx(1e-4, rel=1e-12)
        # the peaks since each record bound the values at it; the first record is the start
        assert np.all(ds.peak_overlap[1:] >= ds.max_overlap[1:]) and ds.peak_overlap[0] == 0
        assert float(ds.peak_impact_speed.max()) > 0 and ds.peak_impact_speed.units == "m/s"
        assert ds.sizes["time"] == 13  # t = 0, 0.005, ..., 0.06
        np.testing.assert_allclose(ds.time, np.arange(13) * 0.005, atol=2e-6)
        assert ds.sizes["x"] == 30 and ds.sizes["y"] == 30  # analysis cell = d
        assert ds.sizes["x_p"] == 15 and ds.sizes["y_p"] == 15  # pressure cell = 2 d
        sf = ds.solid_fraction
        assert sf.dtype == np.float32 and ds.pressure.dtype == np.float32
        # the area of the grains is on the grid: sum * cell area = total disk area
        total = float(sf.isel(time=0).sum()) * d * d
        assert 0.7 * 30 * 10 * d * d < total < 30 * 11 * d * d
        for name in ds.variables:
            if name.endswith("_bounds"):  # (CF: a coordinate's bounds take its attributes)
                assert ds[name.removesuffix("_bounds")].attrs["bounds"] == name
                continue
            assert (
                "units" in ds[name].attrs
                or name in ("time",)
                or "units" in ds[name].encoding
                or ds[name].attrs.get("units") is not None
            )
            assert "long_name" in ds[name].attrs
        assert np.all(np.isfinite(ds.pressure)) and float(ds.pressure.min()) > 9e4
        assert int(ds.n_grains[0]) == int(ds.n_grains[-1]) > 200
        mass = ds.fluid_mass.values
        np.testing.assert_allclose(mass, mass[0], rtol=1e-10)  # closed cell: conserved
    with netCDF4.Dataset(path) as nc:
        assert nc["solid_fraction"].filters()["zlib"]
        for c in ("time", "x", "y", "x_p", "y_p"):
            assert "_FillValue" not in nc[c].ncattrs()
            assert nc[c].units in ("s", "m")
        assert nc.dimensions["time"].isunlimited()
    with xr.open_dataset(reference / "grains.nc") as g:
        assert g.sizes["time"] == 4 and g.x.dtype == np.float32
        assert g.sizes["grain"] == int(xr.open_dataset(path).n_grains[0])


def test_info_describes_a_run_and_refuses_bad_files(reference, tmp_path, capsys):
    assert main(["info", str(reference / "fields.nc")]) == 0
    out = capsys.readouterr().out
    assert "state: complete" in out and "solid_fraction(time, y, x) [1]" in out
    assert "permeability_closure: carman_kozeny_stokes" in out
    run_id = (reference / "config.yaml").read_text().split()[3].rstrip(":")
    assert f"run_id: {run_id}" in out  # (the run whose config.yaml it is)
    # what the run cost, the fluid's part of it included
    import re

    m = re.search(
        r"cost: ([\d.]+) s wall, (\d+) DEM steps, (\d+) fluid solves taking "
        r"([\d.]+) s",
        out,
    )
    assert m, out
    wall, steps, solves, fluid = float(m[1]), int(m[2]), int(m[3]), float(m[4])
    assert 0 < solves <= steps and 0.0 < fluid < wall
    # truncated
    bad = tmp_path / "truncated.nc"
    data = (reference / "fields.nc").read_bytes()
    bad.write_bytes(data[: len(data) // 3])
    r = grt("info", str(bad))
    assert r.returncode == 2 and "Traceback" not in r.stderr and "truncated" in r.stderr
    # foreign NetCDF
    foreign = tmp_path / "foreign.nc"
    xr.Dataset({"a": ("t", np.arange(3.0))}).to_netcdf(foreign)
    r = grt("info", str(foreign))
    assert r.returncode == 2 and "not one written by granular-rt" in r.stderr
    r = grt("info", str(tmp_path / "missing.nc"))
    assert r.returncode == 2 and "no such file" in r.stderr


def test_readable_while_running(tmp_path):
    run = tmp_path / "run"
    proc = simulate_in_background(run)
    seen = 0
    try:
        t0 = time.time()
        while proc.poll() is None and time.time() - t0 < 120:
            part = run / "fields.nc.part"
            if part.exists():
                try:
                    with xr.open_dataset(part) as ds:
                        seen = max(seen, ds.sizes["time"])
                except OSError:
                    pass  # caught between a record's open and close
            time.sleep(0.1)
    finally:
        proc.wait(timeout=120)
    assert proc.returncode == 0
    assert seen >= 2


def test_the_fields_are_cf_and_a_plane_to_vtk(reference):
    """CF-1.8 identification, units, bounds and integer types; and VTK's CF reader (what
    ParaView uses) reads the grid as a plane of the cell's size, not as longitudes and
    latitudes on a sphere (what the coordinates' axis = X / Y attributes made it do)."""
    import netCDF4
    import vtk

    path = reference / "fields.nc"
    with netCDF4.Dataset(path) as ds:
        for key in (
            "Conventions",
            "title",
            "history",
            "source",
            "granular_rt_commit",
            "numba_threads",
        ):
            assert key in ds.ncattrs(), key
        assert ds["kinetic_energy"].units == "J m-1"
        assert ds["n_grains"].dtype == np.int32 and ds["time"].standard_name == "time"
        for name in ("x", "y", "x_p", "y_p"):
            assert "axis" not in ds[name].ncattrs() and ds[name].bounds == f"{name}_bounds"
            lo, hi = ds[f"{name}_bounds"][0]
            assert lo < ds[name][0] < hi
        width = float(ds["x_bounds"][-1, 1])
    reader = vtk.vtkNetCDFCFReader()
    reader.SetFileName(str(path))
    reader.UpdateMetaData()
    reader.Update()
    grid = reader.GetOutput()
    assert grid.IsA("vtkImageData"), grid.GetClassName()  # (a sphere is a structured grid)
    x0, x1, y0, y1, z0, z1 = grid.GetBounds()
    assert z0 == z1 == 0.0 and 0.9 * width < x1 - x0 < width


def test_run_simulates_once_and_returns_the_fields(reference, tmp_path):
    """granular_rt.run: a run to its end, bit-identical to grt simulate's; called again on the
    finished directory it returns the same file without simulating."""
    import granular_rt

    cfg = granular_rt.load_config(EXAMPLE, overrides=SMALL)
    fields = granular_rt.run(cfg, tmp_path / "run")
    assert fields == tmp_path / "run" / "fields.nc"
    assert all(same(reference / "fields.nc", fields, FIELDS).values())
    mtime = fields.stat().st_mtime_ns
    assert granular_rt.run(EXAMPLE, tmp_path / "run", overrides=SMALL) == fields
    assert fields.stat().st_mtime_ns == mtime
