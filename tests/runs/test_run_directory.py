"""A run directory and a run's guards: checked before it is trusted, one writer at a time,
a guard that stops the run keeps what was written, a bad config exits before any output."""

import time

import numpy as np
import pytest
import xarray as xr

from .helpers import EXAMPLE, SMALL, grt, sets, simulate_in_background


def test_a_guard_stops_the_run_and_keeps_what_was_written(tmp_path):
    run = tmp_path / "run"
    # contacts 1000x too soft for their time step: the overlap guard fires at the first impact
    r = grt(
        "simulate",
        str(EXAMPLE),
        *sets(SMALL + ["contact.normal_stiffness=0.05", "numerics.dt=1e-6"]),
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
    r = grt("simulate", str(EXAMPLE), *sets(SMALL), "-o", str(reference), "-q")
    assert r.returncode == 0 and "complete; nothing to do" in r.stderr, r.stderr
    assert fields.stat().st_mtime_ns == before
    r = grt("simulate", str(EXAMPLE), *sets(SMALL + ["run.t_end=0.05"]), "-o", str(reference), "-q")
    assert (
        r.returncode == 2
        and "holds another run (its config differs in run.t_end)" in r.stderr
        and "Traceback" not in r.stderr
    )
    junk = tmp_path / "junk"
    junk.mkdir()
    (junk / "fields.nc").write_text("x\n")
    r = grt("simulate", str(EXAMPLE), *sets(SMALL), "-o", str(junk), "-q")
    assert (
        r.returncode == 2 and "not empty and not a run directory (it holds fields.nc)" in r.stderr
    )
    assert (junk / "fields.nc").read_text() == "x\n" and sorted(junk.iterdir()) == [
        junk / "fields.nc"
    ]
    unfinished = tmp_path / "unfinished"
    unfinished.mkdir()
    (unfinished / "config.yaml").write_text((reference / "config.yaml").read_text())
    r = grt("simulate", str(EXAMPLE), *sets(SMALL), "-o", str(unfinished), "-q")
    assert r.returncode == 2 and f"continue it with 'grt resume {unfinished}'" in r.stderr
    (unfinished / "config.yaml").write_text("grains: {diameter_um: [1, 2]}\n")
    r = grt("simulate", str(EXAMPLE), *sets(SMALL), "-o", str(unfinished), "-q")
    assert r.returncode == 2 and "config.yaml does not load" in r.stderr
    r = grt("simulate", str(EXAMPLE), *sets(SMALL), "-o", "", "-q")
    assert r.returncode == 2 and "give a run directory" in r.stderr


def test_one_writer_at_a_time(tmp_path):
    """While a simulate runs, a second simulate or a resume of its directory stops at once
    (exit 2) naming the first one's pid; the first run ends as if alone."""

    run = tmp_path / "run"
    first = simulate_in_background(run)
    t0 = time.time()
    while not (run / "run.lock").exists() or not (run / "run.lock").read_text().strip():
        assert time.time() - t0 < 60 and first.poll() is None
        time.sleep(0.05)
    try:
        for args in (
            ["simulate", str(EXAMPLE), *sets(SMALL), "-o", str(run), "-q"],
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
