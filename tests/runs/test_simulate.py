"""grt simulate / resume / info: output schema, completion, checkpoints, stops."""

import signal
import subprocess
import sys
import time
from pathlib import Path

import netCDF4
import numpy as np
import pytest
import xarray as xr

from granular_rt.cli import main
from granular_rt.config import load_config
from granular_rt.packing import stiffness_criteria

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "config" / "example.yaml"
# a small coupled run in air: ~300 grains, ~90,000 steps, ~3 s
SMALL = [
    "domain.width_d=30",
    "domain.height_d=30",
    "domain.pack_height_d=10",
    "numerics.threads=1",
    "run.t_end=0.06",
    "output.field_interval=0.005",
    "output.grains_interval=0.02",
]


def _sets(items):
    return [a for item in items for a in ("--set", item)]


def grt(*args):
    return subprocess.run(
        [sys.executable, "-m", "granular_rt.cli", *args], capture_output=True, text=True, cwd=ROOT
    )


def _same(a: Path, b: Path, names):
    with xr.open_dataset(a) as x, xr.open_dataset(b) as y:
        return {n: bool(np.array_equal(x[n].values, y[n].values, equal_nan=True)) for n in names}


LIQUID = [
    "fluid.name=water",
    "fluid.compressible=false",
    "fluid.viscosity_mPa_s=0.9",
    "fluid.density=1000",
    "grains.density=2500",
]
FIELDS = [
    "time",
    "solid_fraction",
    "pressure",
    "kinetic_energy",
    "max_overlap",
    "peak_overlap",
    "peak_impact_speed",
    "peak_wall_impact_speed",
    "fluid_mass",
    "n_grains",
    "coupling_interval",
]


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    run = tmp_path_factory.mktemp("ref") / "run"
    assert main(["simulate", str(EXAMPLE), *_sets(SMALL), "-o", str(run), "-q"]) == 0
    return run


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
        # the stiffness and the criteria it is the stiffer of, from the config's own numbers
        cfg = load_config(reference / "config.yaml")
        k = stiffness_criteria(cfg)
        assert ds.attrs["normal_stiffness"] == max(k["weight"], k["impact"])
        assert ds.attrs["normal_stiffness_weight"] == k["weight"]
        assert ds.attrs["impact_speed"] == pytest.approx(np.sqrt(2 * 9.81 * 20 * d), rel=1e-12)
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


def _simulate_in_background(run: Path, *sets: str) -> subprocess.Popen:
    """grt simulate of the small run (with ``sets``) into ``run``, as a child process."""
    args = [sys.executable, "-m", "granular_rt.cli", "simulate", str(EXAMPLE),
            *_sets([*SMALL, *sets]), "-o", str(run), "-q"]  # fmt: skip
    return subprocess.Popen(args, cwd=ROOT, stderr=subprocess.PIPE, text=True)


def _wait_for_checkpoint(run: Path, proc, timeout=120):
    """Until the run has written a checkpoint beyond the first one."""
    t0 = time.time()
    first = None
    while time.time() - t0 < timeout:
        ck = run / "checkpoint.npz"
        if ck.exists():
            m = ck.stat().st_mtime_ns
            if first is None:
                first = m
            elif m != first:
                return
        if proc.poll() is not None:
            raise AssertionError(f"run ended early: {proc.stderr.read()}")
        time.sleep(0.05)
    raise AssertionError("no second checkpoint")


def test_kill_9_and_resume_is_bit_identical(reference, tmp_path):
    run = tmp_path / "run"
    proc = _simulate_in_background(run, "output.checkpoint_interval=0.2")
    _wait_for_checkpoint(run, proc)
    time.sleep(0.3)  # somewhere after it
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert not (run / "fields.nc").exists()  # nothing looks finished
    assert main(["info", str(run / "fields.nc.part")]) == 0
    r = grt("resume", str(run), "-q")
    assert r.returncode == 0, r.stderr
    same = _same(reference / "fields.nc", run / "fields.nc", FIELDS)
    assert all(same.values()), same
    assert all(_same(reference / "grains.nc", run / "grains.nc", ["x", "y", "u", "v"]).values())
    assert "resumed at step" in (run / "run.log").read_text()


def test_sigterm_writes_a_checkpoint_and_resume_finishes(reference, tmp_path):
    run = tmp_path / "run"
    proc = _simulate_in_background(run, "output.checkpoint_interval=1000")
    t0 = time.time()
    while not (run / "fields.nc.part").exists() and time.time() - t0 < 60:
        time.sleep(0.05)
    time.sleep(1.0)
    proc.send_signal(signal.SIGTERM)
    err = proc.communicate(timeout=60)[1]
    if proc.returncode == 0:
        pytest.skip("the run finished before the signal")
    assert proc.returncode == 128 + signal.SIGTERM, err
    assert "checkpoint written" in err and "grt resume" in err
    assert main(["resume", str(run), "-q"]) == 0
    assert all(_same(reference / "fields.nc", run / "fields.nc", FIELDS).values())
    # a complete run: resume has nothing to do
    assert main(["resume", str(run), "-q"]) == 0


def test_a_guard_stops_the_run_and_keeps_what_was_written(tmp_path):
    run = tmp_path / "run"
    # contacts 1000x too soft for their time step: the overlap guard fires at the first impact
    r = grt(
        "simulate",
        str(EXAMPLE),
        *_sets(SMALL + ["contact.normal_stiffness=0.05", "numerics.dt=1e-6"]),
        "-o",
        str(run),
        "-q",
    )
    assert r.returncode == 1, r.stderr
    assert "run stopped" in r.stderr and "overlap" in r.stderr and "Traceback" not in r.stderr
    assert not (run / "fields.nc").exists()
    with xr.open_dataset(run / "fields.nc.part") as ds:
        assert ds.sizes["time"] >= 1 and ds.attrs["complete"] == 0
    assert (run / "checkpoint.npz").exists()
    assert "overlap" in (run / "stopped.txt").read_text()
    # resuming would replay the same steps to the same stop (what a workflow's retry does):
    # refused at once, in one line, touching nothing but the lock it held to look
    before = {f.name: f.stat().st_mtime_ns for f in run.iterdir() if f.name != "run.lock"}
    r = grt("resume", str(run), "-q")
    assert r.returncode == 1 and "Traceback" not in r.stderr, r.stderr
    assert "was stopped" in r.stderr and "overlap" in r.stderr and "new directory" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    assert {f.name: f.stat().st_mtime_ns for f in run.iterdir() if f.name != "run.lock"} == before


def test_a_run_directory_is_checked_before_it_is_trusted(reference, tmp_path):
    """simulate into a directory that holds something: the same run, complete, is nothing to
    do; the same run unfinished is for grt resume; another run, a config that does not load,
    or files that are no run's are refused (exit 2) and left untouched."""
    fields = reference / "fields.nc"
    before = fields.stat().st_mtime_ns
    r = grt("simulate", str(EXAMPLE), *_sets(SMALL), "-o", str(reference), "-q")
    assert r.returncode == 0 and "complete; nothing to do" in r.stderr, r.stderr
    assert fields.stat().st_mtime_ns == before
    r = grt(
        "simulate", str(EXAMPLE), *_sets(SMALL + ["run.t_end=0.05"]), "-o", str(reference), "-q"
    )
    assert (
        r.returncode == 2
        and "holds another run (its config differs in run.t_end)" in r.stderr
        and "Traceback" not in r.stderr
    )
    junk = tmp_path / "junk"
    junk.mkdir()
    (junk / "fields.nc").write_text("x\n")
    r = grt("simulate", str(EXAMPLE), *_sets(SMALL), "-o", str(junk), "-q")
    assert (
        r.returncode == 2 and "not empty and not a run directory (it holds fields.nc)" in r.stderr
    )
    assert (junk / "fields.nc").read_text() == "x\n" and sorted(junk.iterdir()) == [
        junk / "fields.nc"
    ]
    unfinished = tmp_path / "unfinished"
    unfinished.mkdir()
    (unfinished / "config.yaml").write_text((reference / "config.yaml").read_text())
    r = grt("simulate", str(EXAMPLE), *_sets(SMALL), "-o", str(unfinished), "-q")
    assert r.returncode == 2 and f"continue it with 'grt resume {unfinished}'" in r.stderr
    (unfinished / "config.yaml").write_text("grains: {diameter_um: [1, 2]}\n")
    r = grt("simulate", str(EXAMPLE), *_sets(SMALL), "-o", str(unfinished), "-q")
    assert r.returncode == 2 and "config.yaml does not load" in r.stderr
    r = grt("simulate", str(EXAMPLE), *_sets(SMALL), "-o", "", "-q")
    assert r.returncode == 2 and "give a run directory" in r.stderr


def test_one_writer_at_a_time(tmp_path):
    """While a simulate runs, a second simulate or a resume of its directory stops at once
    (exit 2) naming the first one's pid; the first run ends as if alone."""
    import time

    run = tmp_path / "run"
    first = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "granular_rt.cli",
            "simulate",
            str(EXAMPLE),
            *_sets(SMALL),
            "-o",
            str(run),
            "-q",
        ],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    t0 = time.time()
    while not (run / "run.lock").exists() or not (run / "run.lock").read_text().strip():
        assert time.time() - t0 < 60 and first.poll() is None
        time.sleep(0.05)
    try:
        for args in (
            ["simulate", str(EXAMPLE), *_sets(SMALL), "-o", str(run), "-q"],
            ["resume", str(run), "-q"],
        ):
            r = grt(*args)
            assert r.returncode == 2, r.stderr
            assert f"in use by another grt process (pid {first.pid})" in r.stderr, r.stderr
    finally:
        out, err = first.communicate(timeout=300)
    assert first.returncode == 0, err
    with xr.open_dataset(run / "fields.nc") as ds:
        assert ds.attrs["complete"] == 1 and np.all(np.diff(ds.time.values) > 0)


def test_resume_of_a_broken_checkpoint_is_a_clear_error(reference, tmp_path):
    run = tmp_path / "run"
    run.mkdir()
    (run / "config.yaml").write_text((reference / "config.yaml").read_text())
    (run / "checkpoint.npz").write_bytes(b"PK\x03\x04 not really a zip")
    r = grt("resume", str(run))
    assert r.returncode == 2 and "checkpoint" in r.stderr and "Traceback" not in r.stderr
    r = grt("resume", str(tmp_path / "nowhere"))
    assert r.returncode == 2 and "not a run directory" in r.stderr
    r = grt("resume", str(reference / "fields.nc"))  # a NetCDF file, not a run directory
    assert r.returncode == 2 and "not a run directory" in r.stderr


def test_a_run_stopped_while_its_pack_was_built_is_started_again_by_resume(reference, tmp_path):
    """Killed between writing config.yaml and the first checkpoint (the pack's settling
    takes seconds to minutes): resume starts the run from its stored config, and the result
    is the uninterrupted run's, bit for bit, whatever a stale partial file held."""
    run = tmp_path / "run"
    run.mkdir()
    (run / "config.yaml").write_text((reference / "config.yaml").read_text())
    (run / "fields.nc.part").write_bytes(b"half a file from the killed start")
    assert main(["resume", str(run), "-q"]) == 0
    assert all(_same(reference / "fields.nc", run / "fields.nc", FIELDS).values())
    assert "starting it again" in (run / "run.log").read_text()
    # a finished run whose checkpoint is gone is not run again
    (run / "checkpoint.npz").unlink()
    r = grt("resume", str(run))
    assert r.returncode == 2 and "no checkpoint" in r.stderr


def test_resume_with_truncated_records_is_a_clear_error(tmp_path):
    run = tmp_path / "run"
    proc = _simulate_in_background(run, "output.checkpoint_interval=0.2")
    _wait_for_checkpoint(run, proc)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    ckpt = run / "fields.nc.ckpt"
    data = ckpt.read_bytes()
    ckpt.write_bytes(data[: len(data) // 2])
    r = grt("resume", str(run))
    assert r.returncode == 2, r.stderr
    assert "fields.nc.ckpt" in r.stderr and "Traceback" not in r.stderr


BAD = [
    ("grains.diameter_um=0", "grains.diameter_um = 0: must be > 0"),
    ("grains.diameter_um=-140", "grains.diameter_um = -140: must be > 0"),
    ("grains.density=0", "grains.density = 0: must be > 0"),
    ("grains.density=abc", "grains.density = 'abc': must be a number"),
    ("grains.polydispersity=0.7", "grains.polydispersity = 0.7: must be >= 0 and < 0.5"),
    ("fluid.viscosity_mPa_s=0", "fluid.viscosity_mPa_s = 0: must be > 0"),
    ("fluid.viscosity_mPa_s=-1", "fluid.viscosity_mPa_s = -1: must be > 0"),
    ("fluid.density=-1", "fluid.density = -1: must be > 0"),
    ("fluid.density=2000", "fluid.density = 2000: must be < grains.density"),
    ("fluid.compressible=maybe", "fluid.compressible = 'maybe': must be true or false"),
    ("fluid.porosity_mapping=cubic", "fluid.porosity_mapping = 'cubic': must be one of"),
    ("domain.pack_height_d=90", "domain.pack_height_d = 90: must be < domain.height_d"),
    ("domain.width_d=1", "domain.width_d = 1: must be >= 4"),
    ("numerics.pressure_cell=0.5", "numerics.pressure_cell = 0.5: must be >= 1"),
    ("numerics.dt=1e-3", "numerics.dt = 0.001: must be <= t_c / steps_per_contact"),
    ("numerics.steps_per_contact=5", "numerics.steps_per_contact = 5: must be >= 10"),
    ("run.t_end=0", "run.t_end = 0: must be > 0"),
    ("run.t_end=-1", "run.t_end = -1: must be > 0"),
    ("run.seed=-3", "run.seed = -3: must be >= 0"),
    ("output.field_interval=0", "output.field_interval = 0: must be > 0"),
    ("output.analysis_cell=0.1", "output.analysis_cell = 0.1: must be >= 0.25"),
    ("contact.restitution=1.5", "contact.restitution = 1.5: must be > 0 and <= 1"),
    ("grains.diameter=140", "grains.diameter: unknown key (did you mean 'diameter_um'?)"),
    ("grain.diameter_um=80", "grain: unknown section (did you mean 'grains'?)"),
]


@pytest.mark.parametrize("override, message", BAD, ids=[b[0] for b in BAD])
def test_bad_config_exits_2_before_any_output(override, message, tmp_path):
    run = tmp_path / "run"
    r = grt("simulate", str(EXAMPLE), "--set", override, "-o", str(run))
    assert r.returncode == 2, r.stderr
    assert message in r.stderr, r.stderr
    assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr  # one message
    assert not run.exists()  # nothing written


def test_readable_while_running(tmp_path):
    run = tmp_path / "run"
    args = [
        sys.executable,
        "-m",
        "granular_rt.cli",
        "simulate",
        str(EXAMPLE),
        *_sets(SMALL),
        "-o",
        str(run),
        "-q",
    ]
    proc = subprocess.Popen(args, cwd=ROOT, stderr=subprocess.PIPE, text=True)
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


def test_plot_snapshots(reference, tmp_path):
    fig = tmp_path / "snap.png"
    assert (
        main(
            [
                "plot",
                "snapshots",
                str(reference / "fields.nc"),
                "-o",
                str(fig),
                "--times",
                "0",
                "0.03",
                "0.06",
            ]
        )
        == 0
    )
    assert fig.stat().st_size > 20_000
    r = grt("plot", "snapshots", str(reference / "fields.nc"), "-o", str(fig), "--times", "1")
    assert r.returncode == 2 and "outside the file's" in r.stderr


def test_plot_sizes_puts_runs_side_by_side(reference, tmp_path):
    from PIL import Image

    fig = tmp_path / "sizes.png"
    f = str(reference / "fields.nc")
    one = tmp_path / "one.png"
    assert main(["plot", "sizes", f, f, f, "-o", str(fig), "--times", "0", "0.03"]) == 0
    assert main(["plot", "sizes", f, "-o", str(one), "--times", "0", "0.03"]) == 0
    (w3, h3), (w1, h1) = Image.open(fig).size, Image.open(one).size
    assert fig.stat().st_size > 20_000 and h3 == h1 and w3 > 2.5 * w1  # 3 columns, 2 rows
    assert main(["plot", "sizes", f, f, "-o", str(one)]) == 0  # half and all of the run
    r = grt("plot", "sizes", f, "-o", str(fig), "--times", "1")
    assert r.returncode == 2 and "outside the file's" in r.stderr
    r = grt("plot", "snapshots", f, f, "-o", str(fig))
    assert r.returncode == 2 and "one fields.nc" in r.stderr


def test_profiles_and_spectra_of_a_run(reference, tmp_path):
    prof = tmp_path / "profiles.nc"
    assert main(["profiles", str(reference / "fields.nc"), "-o", str(prof)]) == 0
    with xr.open_dataset(prof) as p:
        assert p.sizes["time"] >= 5 and p.sizes["x"] == 30
        assert p.attrs["grain_diameter"] == pytest.approx(140e-6)
        assert 0.7 < p.attrs["pack_solid_fraction"] < 0.9
        front = p.front_height.values / p.attrs["grain_diameter"]
        assert np.all((front > 5) & (front < 30))
    spec = tmp_path / "spectra.nc"
    assert main(["spectra", str(prof), "-o", str(spec)]) == 0
    with xr.open_dataset(spec) as s:
        assert s.attrs["n_replicates"] == 1 and s.power.dims == ("time", "k")
        assert s.k.attrs["units"] == "rad/m"
    r = grt("spectra", str(prof), str(prof), "-o", str(tmp_path / "twice.nc"))
    assert r.returncode == 2 and "one run given twice" in r.stderr
    r = grt("spectra", str(prof), str(reference / "fields.nc"), "-o", str(spec))
    assert r.returncode == 2 and "no variable density_profile" in r.stderr


def _render_disks(x, y, diam, width, height, pixel):
    """Grains white on black: a pixel is white when its centre lies inside a disk."""
    nx, ny = int(round(width / pixel)), int(round(height / pixel))
    img = np.zeros((ny, nx), dtype=np.uint8)
    px = (np.arange(nx) + 0.5) * pixel
    py = (np.arange(ny) + 0.5) * pixel
    for xi, yi, di in zip(x, y, diam, strict=True):
        r = di / 2
        cols = np.flatnonzero(np.abs(px - xi) <= r)
        rows = np.flatnonzero(np.abs(py - yi) <= r)
        if cols.size and rows.size:
            inside = (px[cols][None, :] - xi) ** 2 + (py[rows][:, None] - yi) ** 2 <= r * r
            sub = img[np.ix_(ny - 1 - rows, cols)]
            img[np.ix_(ny - 1 - rows, cols)] = np.where(inside, 255, sub)
    return img


def test_profiles_from_images_match_the_fields(reference, tmp_path):
    """The run's solid fraction as a 16-bit TIFF stack and as 8-bit PNGs: the image chain
    gives the field-based profiles (to the grey-value quantisation); rendered grains (white
    disks, 4 pixels per d) give the same front within two grain diameters."""
    import imageio.v3 as iio
    import tifffile

    from granular_rt.analysis.profiles import profiles_from_fields

    with xr.open_dataset(reference / "fields.nc") as ds:
        ds = ds.load()
    d = ds.attrs["grain_diameter"]
    sf = np.clip(ds.solid_fraction.values, 0, 1)[:, ::-1, :]  # image row 0 at the top
    (tmp_path / "tif").mkdir()
    tifffile.imwrite(tmp_path / "tif" / "stack.tif", (sf * 65535).round().astype(np.uint16))
    (tmp_path / "png").mkdir()
    for i, frame in enumerate(sf):
        iio.imwrite(tmp_path / "png" / f"frame_{i:04d}.png", (frame * 255).round().astype(np.uint8))
    rate = 1.0 / float(ds.time[1] - ds.time[0])
    want = profiles_from_fields(ds.assign(solid_fraction=ds.solid_fraction.clip(0, 1)))
    for kind, tol in (("tif", 1e-4), ("png", 3e-3)):
        out = tmp_path / f"{kind}.nc"
        assert (
            main(
                [
                    "profiles-from-images",
                    str(tmp_path / kind),
                    "--grain-diameter",
                    str(d),
                    "--pixel-size",
                    str(d),
                    "--frame-rate",
                    str(rate),
                    "-o",
                    str(out),
                ]
            )
            == 0
        )
        with xr.open_dataset(out) as got:
            assert got.sizes["time"] == want.sizes["time"]
            np.testing.assert_allclose(got.density_profile, want.density_profile, atol=tol)
            np.testing.assert_allclose(got.front_height, want.front_height, atol=0.05 * d)
            assert got.attrs["grain_diameter"] == d
    # rendered grains
    with xr.open_dataset(reference / "grains.nc") as g:
        g = g.load()
    (tmp_path / "cam").mkdir()
    w = float(ds.x[-1] + ds.x[0])
    h = float(ds.y[-1] + ds.y[0])
    for i in range(g.sizes["time"]):
        img = _render_disks(g.x.values[i], g.y.values[i], g.diameter.values, w, h, d / 4)
        iio.imwrite(tmp_path / "cam" / f"f{i}.png", img)
    out = tmp_path / "cam.nc"
    assert (
        main(
            [
                "profiles-from-images",
                str(tmp_path / "cam"),
                "--grain-diameter",
                str(d),
                "--pixel-size",
                str(d / 4),
                "--frame-rate",
                str(1.0 / 0.02),
                "-o",
                str(out),
            ]
        )
        == 0
    )
    with xr.open_dataset(out) as cam:
        fronts = want.front_height.sel(time=cam.time.values, method="nearest").values
        # point-sampled disks against cloud-in-cell cells of 1 d: measured <= 1.3 d apart
        np.testing.assert_allclose(cam.front_height.values, fronts, atol=2.0 * d)


def test_profiles_from_images_refuses_bad_input(tmp_path):
    def images():
        return grt("profiles-from-images", str(tmp_path), "--grain-diameter", "1e-4",
                   "--pixel-size", "1e-5", "--frame-rate", "100", "-o",
                   str(tmp_path / "p.nc"))  # fmt: skip

    r = images()
    assert r.returncode == 2 and "no PNG or TIFF images" in r.stderr
    (tmp_path / "a.png").write_bytes(b"not a png")
    r = images()
    assert r.returncode == 2 and "cannot read the image" in r.stderr
    # frames whose grey values mean different things: 8 and 16 bits, grey and RGBA
    import imageio.v3 as iio

    for mixed in (np.full((20, 20), 60000, np.uint16), np.full((20, 20, 4), 200, np.uint8)):
        iio.imwrite(tmp_path / "a.png", np.full((20, 20), 100, np.uint8))
        iio.imwrite(tmp_path / "b.png", mixed)
        r = images()
        assert r.returncode == 2 and "the first is 8-bit grey" in r.stderr, r.stderr


def test_a_complete_run_whose_fields_were_removed_is_rebuilt_by_resume(reference, tmp_path):
    import shutil

    run = tmp_path / "run"
    shutil.copytree(reference, run)
    (run / "fields.nc").unlink()  # what a workflow manager does to a job it stopped
    (run / "grains.nc").unlink()
    assert main(["resume", str(run), "-q"]) == 0
    assert all(_same(reference / "fields.nc", run / "fields.nc", FIELDS).values())
    assert (run / "grains.nc").exists()


def test_a_finished_run_extended_with_t_end_equals_one_run_to_the_later_end(reference, tmp_path):
    """grt resume --t-end: a run to 0.03 s, finished, then extended to 0.06 s, has the same
    fields and grain records, bit for bit, as the reference run straight to 0.06 s."""
    import re
    import shutil

    import yaml

    run = tmp_path / "run"
    short = [s for s in SMALL if not s.startswith("run.t_end")] + ["run.t_end=0.03"]
    assert main(["simulate", str(EXAMPLE), *_sets(short), "-o", str(run), "-q"]) == 0
    with xr.open_dataset(run / "fields.nc") as ds:
        assert ds.sizes["time"] == 7 and ds.attrs["complete"] == 1
    kept = tmp_path / "kept.nc"
    shutil.copyfile(run / "fields.nc", kept)
    # not later than now: refused, nothing changed
    r = grt("resume", str(run), "--t-end", "0.02")
    assert r.returncode == 2
    m = re.search(
        r"new end t_end = 0.02 s: the run is finished at t = ([0-9.]+) s; a new end "
        r"must be later",
        r.stderr,
    )
    with xr.open_dataset(kept) as ds:
        dt = ds.attrs["dem_time_step"]
    assert m and abs(float(m.group(1)) - 0.03) <= 0.5 * dt, r.stderr  # (t_end to a step)
    assert (run / "fields.nc").exists()
    assert main(["resume", str(run), "--t-end", "0.06", "-q"]) == 0
    assert yaml.safe_load((run / "config.yaml").read_text())["run"]["t_end"] == 0.06
    assert _same(run / "fields.nc", reference / "fields.nc", FIELDS) == dict.fromkeys(FIELDS, True)
    # grain records every 0.02 s: the first run's last one, at its end (0.03 s), stays
    with xr.open_dataset(run / "grains.nc") as a, xr.open_dataset(reference / "grains.nc") as b:
        assert np.allclose(a.time.values, [0, 0.02, 0.03, 0.04, 0.06], atol=1e-5)
        regular = a.isel(time=[0, 1, 3, 4])
        for name in ("x", "y", "u", "v"):
            assert np.array_equal(regular[name].values, b[name].values), name
    with xr.open_dataset(run / "fields.nc") as ds:
        assert ds.attrs["complete"] == 1 and ds.sizes["time"] == 13
    assert "end of the run moved from t = 0.03 s to 0.06 s" in (run / "run.log").read_text()
    assert not (run / "fields.nc.part").exists()


def test_t_end_moves_the_end_of_an_unfinished_run(reference, tmp_path):
    """A run checkpointed at its start and resumed with --t-end 0.03 s stops there, with the
    reference's first seven field records."""
    from granular_rt.config import load_config
    from granular_rt.simulation import Simulation

    run = tmp_path / "run"
    cfg = load_config(EXAMPLE, SMALL)
    Simulation.start(cfg, run)  # records t = 0 and checkpoints; not run
    assert not (run / "fields.nc").exists()
    assert main(["resume", str(run), "--t-end", "0.03", "-q"]) == 0
    with xr.open_dataset(run / "fields.nc") as a, xr.open_dataset(reference / "fields.nc") as b:
        assert a.sizes["time"] == 7
        for name in ("solid_fraction", "pressure", "kinetic_energy"):
            assert np.array_equal(a[name].values, b[name].values[:7]), name


@pytest.mark.parametrize("predictor", ["hold", "trend"])
def test_a_liquid_run_extended_is_bit_identical_to_one_run(tmp_path, predictor):
    """The incompressible solver's warm start follows the trend of its last two solutions,
    and the trend predictor the seepage force's: that state is checkpointed, so a liquid
    run extended from its end (0.01 -> 0.02 s) equals one run to 0.02 s bit for bit."""
    liquid = [
        "fluid.name=water",
        "fluid.compressible=false",
        "fluid.viscosity_mPa_s=0.9",
        "fluid.density=1000",
        "grains.density=2500",
        "output.grains_interval=null",
        f"numerics.coupling_predictor={predictor}",
    ]
    base = [s for s in SMALL if not s.startswith(("run.t_end", "output.grains_interval"))]
    one, two = tmp_path / "one", tmp_path / "two"
    assert (
        main(
            [
                "simulate",
                str(EXAMPLE),
                *_sets(base + liquid + ["run.t_end=0.02"]),
                "-o",
                str(one),
                "-q",
            ]
        )
        == 0
    )
    assert (
        main(
            [
                "simulate",
                str(EXAMPLE),
                *_sets(base + liquid + ["run.t_end=0.01"]),
                "-o",
                str(two),
                "-q",
            ]
        )
        == 0
    )
    assert main(["resume", str(two), "--t-end", "0.02", "-q"]) == 0
    assert _same(one / "fields.nc", two / "fields.nc", FIELDS) == dict.fromkeys(FIELDS, True)


def test_a_run_with_plate_friction_extended_is_bit_identical_to_one_run(tmp_path):
    """The springs to the plates are checkpointed: a walled Hele-Shaw run (the plates'
    friction on the grains and on the gas), extended from its end (0.02 -> 0.04 s), equals one
    run to 0.04 s bit for bit (and differs from the run without plates)."""
    base = [s for s in SMALL if not s.startswith(("run.t_end", "output.grains_interval"))]
    base += ["output.grains_interval=null"]
    plates = ["plates.friction=0.3", "plates.gap_flow=true"]
    one, two, flat = tmp_path / "one", tmp_path / "two", tmp_path / "flat"
    for run, extra in ((one, plates + ["run.t_end=0.04"]), (two, plates + ["run.t_end=0.02"]),
                       (flat, ["run.t_end=0.04"])):  # fmt: skip
        assert main(["simulate", str(EXAMPLE), *_sets(base + extra), "-o", str(run), "-q"]) == 0
    assert main(["resume", str(two), "--t-end", "0.04", "-q"]) == 0
    assert _same(one / "fields.nc", two / "fields.nc", FIELDS) == dict.fromkeys(FIELDS, True)
    assert not _same(one / "fields.nc", flat / "fields.nc", ["kinetic_energy"])["kinetic_energy"]


def test_a_full_disk_stops_the_run_in_one_line_and_loses_nothing(reference, tmp_path):
    """On a 600 kB tmpfs (root mounts one; elsewhere skipped) the run stops when a record or
    a checkpoint no longer fits: exit 1, one line, said in run.log, no temporaries left; the
    run directory moved to free space resumes to the same fields as a run never stopped."""
    import shutil

    tiny = tmp_path / "tiny"
    tiny.mkdir()
    if (
        subprocess.run(
            ["mount", "-t", "tmpfs", "-o", "size=600k", "tmpfs", str(tiny)], capture_output=True
        ).returncode
        != 0
    ):
        pytest.skip("cannot mount a tmpfs here (not root)")
    try:
        run = tiny / "run"
        r = grt("simulate", str(EXAMPLE), *_sets(SMALL), "-o", str(run), "-q")
        assert r.returncode == 1 and r.stderr.count("\n") == 1, r.stderr
        assert "No space left on device" in r.stderr and "Traceback" not in r.stderr
        assert "writing output failed" in (run / "run.log").read_text()
        assert not list(run.glob("*.tmp*"))
        moved = tmp_path / "moved"
        shutil.copytree(run, moved)
    finally:
        subprocess.run(["umount", str(tiny)], capture_output=True)
    r = grt("resume", str(moved), "-q")
    assert r.returncode == 0, r.stderr
    assert all(_same(reference / "fields.nc", moved / "fields.nc", FIELDS).values())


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
    assert all(_same(reference / "fields.nc", fields, FIELDS).values())
    mtime = fields.stat().st_mtime_ns
    assert granular_rt.run(EXAMPLE, tmp_path / "run", overrides=SMALL) == fields
    assert fields.stat().st_mtime_ns == mtime
