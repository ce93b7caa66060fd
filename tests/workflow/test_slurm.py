"""The smoke sweep through the SLURM executor on a single-node Slurm that this test starts
(profiles/slurm/local-cluster.sh), compared with the local run."""

import csv
import os
import re
import shutil
import socket
import subprocess

import numpy as np
import pytest
import xarray as xr

from .conftest import ROOT, SNAKEMAKE

SCRIPT = ROOT / "profiles" / "slurm" / "local-cluster.sh"
# CI sets this: there a skipped SLURM test is a failure, not a pass
REQUIRED = os.environ.get("GRT_REQUIRE_SLURM") == "1"


def _unavailable(why):
    if REQUIRED:
        pytest.fail(f"GRT_REQUIRE_SLURM=1 but {why}")
    pytest.skip(why)


def _free_port_pair():
    """A port p with p and p + 1 both free on 127.0.0.1 (slurmctld, slurmd)."""
    for _ in range(50):
        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            p = s.getsockname()[1]
        if p < 65535:
            try:
                with socket.socket() as s2:
                    s2.bind(("127.0.0.1", p + 1))
                return p
            except OSError:
                continue
    raise RuntimeError("no two consecutive free ports")


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """A running single-node cluster: (environment for its clients, state directory)."""
    if shutil.which("slurmctld") is None or shutil.which("munged") is None:
        if os.geteuid() != 0 or shutil.which("apt-get") is None:
            _unavailable("slurm-wlm/munge are not installed and cannot be (needs root and apt)")
    r = subprocess.run(["bash", str(SCRIPT), "install"], capture_output=True, text=True)
    if r.returncode != 0:
        _unavailable(f"installing slurm failed: {r.stderr[-2000:]}")
    state = tmp_path_factory.mktemp("slurm")
    env = dict(os.environ, GRT_SLURM_PORT=str(_free_port_pair()))
    r = subprocess.run(
        ["bash", str(SCRIPT), "start", str(state)],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    try:
        assert r.returncode == 0, r.stdout + r.stderr
        env["PATH"] = f"{state / 'bin'}{os.pathsep}{env['PATH']}"
        yield env, state
    finally:
        subprocess.run(["bash", str(SCRIPT), "stop", str(state)], env=env, timeout=120)
        for name in ("slurmctld", "slurmd", "munge/munged"):
            assert not (state / f"{name}.pid").exists(), f"{name} was not stopped"


# the runs' own resources, to see them reach the cluster (they do not change results)
RESOURCES = (
    "resources:\n  simulate: {threads: 1, mem_mb: 1500, runtime: 30}\n"
    "  scaling: {mem_mb: 1800, runtime: 20}\n"
)
# (rule, jobs, memory, time limit) that the cluster must have been asked for: the sweep
# config's for simulate and scaling, the rules' own defaults for the others
ASKED = [
    ("simulate", 6, "1500M", "00:30:00"),
    ("reduce", 6, "2000M", "00:10:00"),
    ("profiles", 6, "1000M", "00:10:00"),
    ("profiles_alt", 12, "1000M", "00:10:00"),
    ("spectra_alt", 6, "1000M", "00:10:00"),
    ("snapshots", 6, "1000M", "00:10:00"),
    ("spectra", 3, "1000M", "00:10:00"),
    ("scaling", 2, "1800M", "00:20:00"),
    ("exponents", 1, "500M", "00:05:00"),
    ("fronts", 1, "500M", "00:05:00"),
    ("dependence", 1, "500M", "00:05:00"),
    ("fingers", 1, "1000M", "00:10:00"),
    ("size_snapshots", 1, "2000M", "00:10:00"),
    ("stages", 1, "1000M", "00:10:00"),
    ("windows", 2, "1800M", "00:20:00"),
    ("seeds", 1, "1800M", "00:20:00"),
]


@pytest.fixture(scope="module")
def slurm_smoke(cluster, tmp_path_factory):
    env, state = cluster
    out = tmp_path_factory.mktemp("slurm-smoke") / "results"
    resources = out.parent / "resources.yaml"
    resources.write_text(RESOURCES)
    r = subprocess.run(
        [
            *SNAKEMAKE,
            "--profile",
            "profiles/slurm",
            "--jobs",
            "2",
            "--slurm-status-command",
            "squeue",
            "--slurm-no-account",
            "--slurm-logdir",
            str(out.parent / "slurm_logs"),
            "--slurm-init-seconds-before-status-checks",
            "2",
            "--seconds-between-status-checks",
            "2",
            "--configfile",
            "config/smoke.yaml",
            resources,
            "--config",
            f"output={out}",
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
        env=env,
        timeout=900,
    )
    assert r.returncode == 0, (r.stdout + r.stderr)[-4000:]
    return out, r.stdout + r.stderr


def test_the_jobs_ran_through_slurm(slurm_smoke, cluster):
    out, log = slurm_smoke
    env, state = cluster
    # every job but the local rule `all`
    assert log.count("has been submitted with SLURM jobid") == sum(n for _, n, *_ in ASKED)
    r = subprocess.run(["scontrol", "show", "config"], capture_output=True, text=True, env=env)
    assert "accounting_storage/none" in r.stdout
    assert "MinJobAge               = 600 sec" in r.stdout
    # each job asked for its rule's resources (the finished jobs stay known for MinJobAge)
    r = subprocess.run(["scontrol", "-o", "show", "job"], capture_output=True, text=True, env=env)
    jobs = [line for line in r.stdout.splitlines() if line.startswith("JobId=")]
    assert len(jobs) == sum(n for _, n, *_ in ASKED)
    asked = sorted(
        (_field(j, "MinMemoryNode"), _field(j, "TimeLimit"), _field(j, "NumCPUs")) for j in jobs
    )
    assert asked == sorted((mem, limit, "1") for _, n, mem, limit in ASKED for _ in range(n))
    assert all(_field(j, "JobState") == "COMPLETED" for j in jobs)


def _field(line, key):
    return line.split(f" {key}=", 1)[1].split(" ", 1)[0]


def _rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def test_the_table_equals_the_local_runs(slurm_smoke, smoke):
    out, _ = slurm_smoke
    local, remote = (
        _rows(smoke / "tables" / "exponents.csv"),
        _rows(out / "tables" / "exponents.csv"),
    )
    assert [r["group"] for r in remote] == [r["group"] for r in local]
    for a, b in zip(local, remote, strict=True):
        for key, value in a.items():
            try:
                x, y = float(value), float(b[key])
            except ValueError:
                assert b[key] == value, key
                continue
            assert np.isclose(x, y, rtol=1e-9, atol=0, equal_nan=True), (a["group"], key, x, y)


def test_the_fields_equal_the_local_runs(slurm_smoke, smoke):
    out, _ = slurm_smoke
    runs = sorted(p.name for p in (smoke / "runs").iterdir())
    assert runs == sorted(p.name for p in (out / "runs").iterdir()) and len(runs) == 6
    for run in runs:
        with (
            xr.open_dataset(smoke / "runs" / run / "fields.nc") as a,
            xr.open_dataset(out / "runs" / run / "fields.nc") as b,
        ):
            for name in a.data_vars:
                if name == "wall_time":
                    continue
                np.testing.assert_allclose(
                    b[name].values,
                    a[name].values,
                    rtol=1e-12,
                    atol=0,
                    equal_nan=True,
                    err_msg=f"{run}: {name}",
                )
            assert b.attrs["complete"] == a.attrs["complete"] == 1


def test_the_figures_exist(slurm_smoke):
    out, _ = slurm_smoke
    figs = list((out / "figures").rglob("*.png"))
    assert len(figs) == 11 and all(f.stat().st_size > 20_000 for f in figs)


# One run longer than its job's time limit (1 min, SLURM's least): killed at the limit, it
# writes its checkpoint on SIGTERM and the rule's retry resumes it, as many times as it takes.
# ~940,000 steps of 3,000 grains, ~3.5 min of one core here (40 steps per contact: what
# matters is its length), so at least two jobs whatever the cluster's timing.
LONG_RUN = """\
base_config: config/example.yaml
set:
  domain.width_d: 100
  domain.height_d: 80
  domain.pack_height_d: 30
  domain.periodic_x: false
  run.t_end: 0.6
  output.field_interval: 0.01
  numerics.steps_per_contact: 40
seeds: 1
air:
  diameters_um: [140]
liquids:
  viscosities_mPa_s: []
  diameter_um: 140
resources:
  simulate: {threads: 1, mem_mb: 1500, runtime: 1, resubmits: 8}
"""
LONG_RUN_NAME = "fluid~air_viscosity~18_diameter~140_seed~0"


def _long_run(args, out, config, env=None):
    target = out / "runs" / LONG_RUN_NAME / "fields.nc"
    return subprocess.Popen(
        [
            *SNAKEMAKE,
            *args,
            "--configfile",
            str(config),
            "--config",
            f"output={out}",
            "--",
            str(target),
        ],  # fmt: skip
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        cwd=ROOT,
        env=env,
    )


def test_a_run_longer_than_its_time_limit_continues_in_the_next_job(cluster, tmp_path):
    """Each job stopped at the time limit leaves a checkpoint; the retried job resumes it;
    the finished run equals one never stopped (the same records, bit for bit: one thread,
    the same seed), none lost, none twice."""
    env, _ = cluster
    config = tmp_path / "long.yaml"
    config.write_text(LONG_RUN)
    local = _long_run(["--cores", "1"], tmp_path / "local", config)
    remote = _long_run(
        ["--profile", "profiles/slurm", "--jobs", "1", "--slurm-status-command", "squeue",
         "--slurm-no-account", "--slurm-logdir", str(tmp_path / "slurm_logs"),
         "--slurm-init-seconds-before-status-checks", "2", "--seconds-between-status-checks",
         "2"],
        tmp_path / "cluster",
        config,
        env,
    )  # fmt: skip
    remote_log, _ = remote.communicate(timeout=1500)
    local_log, _ = local.communicate(timeout=600)
    assert local.returncode == 0, local_log[-3000:]
    assert remote.returncode == 0, remote_log[-4000:]
    jobs = remote_log.count("has been submitted with SLURM jobid")
    run_log = (tmp_path / "cluster" / "runs" / LONG_RUN_NAME / "run.log").read_text()
    stops = run_log.count("SIGTERM: checkpoint written")
    assert jobs >= 2, f"the run finished within one job ({jobs}): lengthen it"
    # every retry resumes; each but the last was stopped at the limit, by SIGTERM while
    # stepping or after its run had completed (Snakemake then removes fields.nc, and the
    # retry rebuilds it from the final checkpoint without stepping)
    assert run_log.count("resumed at step") == jobs - 1 and 1 <= stops <= jobs - 1, run_log
    ids = re.findall(r"submitted with SLURM jobid (\d+)", remote_log)
    states = []
    for job in ids:
        r = subprocess.run(
            ["scontrol", "-o", "show", "job", job], capture_output=True, text=True, env=env
        )
        states.append(_field(r.stdout, "JobState"))
    assert states == ["TIMEOUT"] * (jobs - 1) + ["COMPLETED"], states
    with (
        xr.open_dataset(tmp_path / "local" / "runs" / LONG_RUN_NAME / "fields.nc") as a,
        xr.open_dataset(tmp_path / "cluster" / "runs" / LONG_RUN_NAME / "fields.nc") as b,
    ):
        assert b.sizes["time"] == a.sizes["time"] == 61
        np.testing.assert_array_equal(b["time"].values, a["time"].values)
        for name in a.data_vars:
            if name != "wall_time":
                np.testing.assert_array_equal(b[name].values, a[name].values, err_msg=name)
        assert b.attrs["complete"] == 1 and b.attrs["n_dem_steps"] == a.attrs["n_dem_steps"]
