"""Stops and resumes: kill -9, SIGTERM, a full disk, broken or truncated checkpoints, a run
stopped while its pack was built, and extending a run; each resumed run bit-identical to
one made in one go."""

import signal
import subprocess
import time

import numpy as np
import pytest
import xarray as xr

from granular_rt.cli import main
from granular_rt.config import load_config

from .helpers import (
    EXAMPLE,
    FIELDS,
    SMALL,
    grt,
    same,
    sets,
    simulate_in_background,
    wait_for_checkpoint,
)


def test_kill_9_and_resume_is_bit_identical(reference, tmp_path):
    run = tmp_path / "run"
    proc = simulate_in_background(run, "output.checkpoint_interval=0.2")
    wait_for_checkpoint(run, proc)
    time.sleep(0.3)  # somewhere after it
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert not (run / "fields.nc").exists()  # nothing looks finished
    assert main(["info", str(run / "fields.nc.part")]) == 0
    r = grt("resume", str(run), "-q")
    assert r.returncode == 0, r.stderr
    equal = same(reference / "fields.nc", run / "fields.nc", FIELDS)
    assert all(equal.values()), equal
    assert all(same(reference / "grains.nc", run / "grains.nc", ["x", "y", "u", "v"]).values())
    assert "resumed at step" in (run / "run.log").read_text()


def test_sigterm_writes_a_checkpoint_and_resume_finishes(reference, tmp_path):
    run = tmp_path / "run"
    proc = simulate_in_background(run, "output.checkpoint_interval=1000")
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
    assert all(same(reference / "fields.nc", run / "fields.nc", FIELDS).values())
    # a complete run: resume has nothing to do
    assert main(["resume", str(run), "-q"]) == 0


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
    assert all(same(reference / "fields.nc", run / "fields.nc", FIELDS).values())
    assert "starting it again" in (run / "run.log").read_text()
    # a finished run whose checkpoint is gone is not run again
    (run / "checkpoint.npz").unlink()
    r = grt("resume", str(run))
    assert r.returncode == 2 and "no checkpoint" in r.stderr


def test_resume_with_truncated_records_is_a_clear_error(tmp_path):
    run = tmp_path / "run"
    proc = simulate_in_background(run, "output.checkpoint_interval=0.2")
    wait_for_checkpoint(run, proc)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    ckpt = run / "fields.nc.ckpt"
    data = ckpt.read_bytes()
    ckpt.write_bytes(data[: len(data) // 2])
    r = grt("resume", str(run))
    assert r.returncode == 2, r.stderr
    assert "fields.nc.ckpt" in r.stderr and "Traceback" not in r.stderr


def test_a_complete_run_whose_fields_were_removed_is_rebuilt_by_resume(reference, tmp_path):
    import shutil

    run = tmp_path / "run"
    shutil.copytree(reference, run)
    (run / "fields.nc").unlink()  # what a workflow manager does to a job it stopped
    (run / "grains.nc").unlink()
    assert main(["resume", str(run), "-q"]) == 0
    assert all(same(reference / "fields.nc", run / "fields.nc", FIELDS).values())
    assert (run / "grains.nc").exists()


def test_a_finished_run_extended_with_t_end_equals_one_run_to_the_later_end(reference, tmp_path):
    """grt resume --t-end: a run to 0.03 s, finished, then extended to 0.06 s, has the same
    fields and grain records, bit for bit, as the reference run straight to 0.06 s."""
    import re
    import shutil

    import yaml

    run = tmp_path / "run"
    short = [s for s in SMALL if not s.startswith("run.t_end")] + ["run.t_end=0.03"]
    assert main(["simulate", str(EXAMPLE), *sets(short), "-o", str(run), "-q"]) == 0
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
    assert same(run / "fields.nc", reference / "fields.nc", FIELDS) == dict.fromkeys(FIELDS, True)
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
                *sets(base + liquid + ["run.t_end=0.02"]),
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
                *sets(base + liquid + ["run.t_end=0.01"]),
                "-o",
                str(two),
                "-q",
            ]
        )
        == 0
    )
    assert main(["resume", str(two), "--t-end", "0.02", "-q"]) == 0
    assert same(one / "fields.nc", two / "fields.nc", FIELDS) == dict.fromkeys(FIELDS, True)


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
        assert main(["simulate", str(EXAMPLE), *sets(base + extra), "-o", str(run), "-q"]) == 0
    assert main(["resume", str(two), "--t-end", "0.04", "-q"]) == 0
    assert same(one / "fields.nc", two / "fields.nc", FIELDS) == dict.fromkeys(FIELDS, True)
    assert not same(one / "fields.nc", flat / "fields.nc", ["kinetic_energy"])["kinetic_energy"]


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
        r = grt("simulate", str(EXAMPLE), *sets(SMALL), "-o", str(run), "-q")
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
    assert all(same(reference / "fields.nc", moved / "fields.nc", FIELDS).values())
