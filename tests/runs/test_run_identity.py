"""A run directory is the run's own: resume refuses an edited config, another run's
checkpoint or records, a checkpoint without an identity, and lock or log files that are
links; resume applies simulate's checks (docs/runs.md, "A run's identity")."""

import dataclasses
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from granular_rt.cli import main
from granular_rt.config import Config, config_yaml, load_config
from granular_rt.errors import ConfigError, FileError
from granular_rt.identity import RESUMABLE, RunIdentity, identity_config
from granular_rt.simulation import Simulation

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "config" / "example.yaml"
# ~300 grains to 0.01 s: a second of running
TINY = [
    "domain.width_d=30",
    "domain.height_d=30",
    "domain.pack_height_d=10",
    "numerics.threads=1",
    "run.t_end=0.01",
    "output.field_interval=0.005",
]


def _simulate(run: Path, *sets: str) -> Path:
    args = [a for s in (*TINY, *sets) for a in ("--set", s)]
    assert main(["simulate", str(EXAMPLE), *args, "-o", str(run), "-q"]) == 0
    return run


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Two complete runs with the same grains: air at 0.018 and at 0.02 mPa s."""
    base = tmp_path_factory.mktemp("identity")
    return _simulate(base / "a"), _simulate(base / "b", "fluid.viscosity_mPa_s=0.02")


@pytest.fixture
def run(runs, tmp_path):
    """A copy of run a (its fields.nc.ckpt a copy, no longer a link)."""
    return Path(shutil.copytree(runs[0], tmp_path / "run"))


def _write_config(run: Path, data: dict) -> None:
    header = (run / "config.yaml").read_text().splitlines(keepends=True)[0]
    (run / "config.yaml").write_text(header + yaml.safe_dump(data, sort_keys=False))


def _candidates(value, meta):
    """Other values a key might take, nearest first."""
    return [c for c in _near(value, meta) if c != value]


def _near(value, meta):
    if meta["choices"]:
        return [c for c in meta["choices"] if c != value]
    if isinstance(value, bool):
        return [not value]
    if isinstance(value, int):
        return [value + 1, value - 1, 2 * value]
    if isinstance(value, float):
        return [value * 1.1, value * 0.9, value + 1.0, value / 2, 0.5, 1e-3]
    if value is None:
        return [1, 0.5, 2.0, 1e-5, 10]
    return []


def _edits():
    """(section, key, other value) for every key of a run's config that some other value
    passes validation for: the family of edited configs."""
    cfg = load_config(EXAMPLE, overrides=TINY)
    data = yaml.safe_load(config_yaml(cfg))
    out = []
    for sec in dataclasses.fields(Config):
        for f in dataclasses.fields(getattr(cfg, sec.name)):
            key = f.metadata.get("key") or f.name
            if key not in data[sec.name]:
                continue
            for other in _candidates(data[sec.name][key], f.metadata):
                edited = json.loads(json.dumps(data))
                edited[sec.name][key] = other
                try:
                    load_config(edited)
                except ConfigError:
                    continue
                out.append((sec.name, key, other))
                break
    return out


EDITS = _edits()


def test_the_family_of_edits_covers_the_config():
    """Every key but a handful of optional ones (a nested choice, a list) has an edit."""
    keys = sum(len(v) for v in identity_config(load_config(EXAMPLE)).values())
    assert len(EDITS) >= keys + len(RESUMABLE) - 6, (len(EDITS), keys)


@pytest.mark.parametrize("section, key, other", EDITS, ids=[f"{s}.{k}" for s, k, _ in EDITS])
def test_an_edited_config_is_refused_naming_its_key(run, section, key, other):
    """Resume of a run whose config.yaml was edited in any key it may not change stops
    before anything is touched, naming the key; a key it may change is taken."""
    data = yaml.safe_load((run / "config.yaml").read_text())
    data[section][key] = other
    _write_config(run, data)
    before = {p.name: p.read_bytes() for p in run.iterdir() if p.is_file() and p.name != "run.log"}
    if (section, key) in RESUMABLE:
        sim = Simulation.resume(run)
        sim.lock.release()
        return
    with pytest.raises((FileError, ConfigError), match=rf"{section}\.{key}|run\.t_end"):
        Simulation.resume(run)
    after = {p.name: p.read_bytes() for p in run.iterdir() if p.is_file() and p.name != "run.log"}
    assert after == before


def test_the_cli_refuses_an_edited_viscosity_in_one_line(run):
    text = (run / "config.yaml").read_text()
    (run / "config.yaml").write_text(text.replace("viscosity_mPa_s: 0.018", "viscosity_mPa_s: 0.5"))
    r = subprocess.run(
        [sys.executable, "-m", "granular_rt.cli", "resume", str(run), "-q"],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert r.returncode == 2 and "Traceback" not in r.stderr, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    assert "differs from the run's own config in fluid.viscosity_mPa_s" in r.stderr


def test_another_runs_checkpoint_or_records_are_refused(runs, run):
    """b's checkpoint (same grains, another viscosity) or b's records in a's directory."""
    other = runs[1]
    shutil.copyfile(other / "checkpoint.npz", run / "checkpoint.npz")
    with pytest.raises(FileError, match="not this run's checkpoint"):
        Simulation.resume(run)
    shutil.copyfile(runs[0] / "checkpoint.npz", run / "checkpoint.npz")
    for name in ("fields.nc.ckpt", "fields.nc"):
        kept = (run / name).read_bytes()
        shutil.copyfile(other / name, run / name)
        with pytest.raises(FileError, match=f"{name}: not this run's records"):
            Simulation.resume(run)
        (run / name).write_bytes(kept)
    sim = Simulation.resume(run)  # (all its own again)
    sim.lock.release()


def _rewrite_checkpoint(run: Path, edit) -> None:
    with np.load(run / "checkpoint.npz") as z:
        arrays = {k: z[k] for k in z.files}
    meta = json.loads(str(arrays.pop("meta")))
    edit(meta, arrays)
    np.savez(run / "checkpoint.npz", meta=np.array(json.dumps(meta)), **arrays)


@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda m, a: m.update(format="granular-rt checkpoint 2"), "before checkpoints carried"),
        (lambda m, a: m.pop("run"), "not this run's checkpoint"),
        (lambda m, a: m["run"].update(id="0" * 32), "it is run 0000"),
        (lambda m, a: m["run"].update(identity="f" * 64), "not this run's checkpoint"),
        (
            lambda m, a: a.update({"dem/pos": a["dem/pos"][:-1]}),
            "grains, the run has",
        ),
    ],
    ids=["format-2", "no-identity", "another-id", "another-digest", "fewer-grains"],
)
def test_a_checkpoint_that_is_not_this_runs_is_refused(run, edit, message):
    _rewrite_checkpoint(run, edit)
    with pytest.raises(FileError, match=message):
        Simulation.resume(run)


def test_a_config_without_identity_is_refused(run):
    lines = (run / "config.yaml").read_text().splitlines(keepends=True)
    (run / "config.yaml").write_text("".join(lines[1:]))
    with pytest.raises(FileError, match="not a granular-rt run's identity.*grt adopt"):
        Simulation.resume(run)


def test_the_identity_line_names_the_run(runs):
    a, b = (RunIdentity.of_config_file(r / "config.yaml") for r in runs)
    assert a.run_id != b.run_id and a.digest != b.digest and a.grains == b.grains > 200
    cfg = load_config(runs[0] / "config.yaml")
    a.check_config(cfg, runs[0] / "config.yaml")  # (its own config: no error)


def test_resume_t_end_applies_simulates_step_limit(run):
    """The step count of a new end is checked as simulate checks it."""
    with pytest.raises(ConfigError, match="numerics.max_steps"):
        Simulation.resume(run, t_end=5000.0)
    assert (run / "fields.nc").exists()  # (the complete run untouched)


@pytest.mark.parametrize("name", ["run.lock", "run.log"])
def test_lock_and_log_are_never_followed_through_a_link(run, tmp_path, name):
    """A run.lock or run.log that is a symlink: resume stops naming it, and the link's
    target is left as it was."""
    victim = tmp_path / "victim.txt"
    victim.write_text("precious\n")
    (run / name).unlink(missing_ok=True)
    os.symlink(victim, run / name)
    with pytest.raises(FileError, match=f"{name}: a symbolic link"):
        Simulation.resume(run)
    assert victim.read_text() == "precious\n"


def _make_legacy(run: Path) -> None:
    """The run as the writer before identities left it: no identity line, checkpoint
    format 2 without the run's meta, records without run_id."""
    import netCDF4

    lines = (run / "config.yaml").read_text().splitlines(keepends=True)
    (run / "config.yaml").write_text("".join(lines[1:]))

    def legacy(meta, arrays):
        meta.pop("run")
        meta["format"] = "granular-rt checkpoint 2"

    _rewrite_checkpoint(run, legacy)
    for name in ("fields.nc", "fields.nc.ckpt"):
        with netCDF4.Dataset(run / name, "a") as ds:
            for k in ("run_id", "run_identity"):
                if k in ds.ncattrs():
                    ds.delncattr(k)


def test_a_legacy_run_is_adopted_and_extends_as_one_run(runs, run, tmp_path):
    """adopt checks the files agree and stamps them; the adopted run extended to 0.02 s
    is bit for bit one run to 0.02 s; adopting again is refused (it has an identity)."""
    import xarray as xr

    _make_legacy(run)
    with pytest.raises(FileError, match="grt adopt"):
        Simulation.resume(run)
    assert main(["adopt", str(run)]) == 0
    identity = RunIdentity.of_config_file(run / "config.yaml")
    assert identity.grains == RunIdentity.of_config_file(runs[0] / "config.yaml").grains
    assert main(["resume", str(run), "--t-end", "0.02", "-q"]) == 0
    one = _simulate(tmp_path / "one", "run.t_end=0.02")
    with xr.open_dataset(one / "fields.nc") as a, xr.open_dataset(run / "fields.nc") as b:
        assert a.time.size == b.time.size == 5
        for name in ("solid_fraction", "pressure", "kinetic_energy"):
            assert np.array_equal(a[name].values, b[name].values), name
        assert b.attrs["run_id"] == identity.run_id
    with pytest.raises(FileError, match="only runs written before identities"):
        from granular_rt.legacy import adopt

        adopt(run)


def test_adopt_refuses_files_that_do_not_agree(runs, run):
    """Another config's records, or a missing record file, are refused; nothing is
    stamped."""
    _make_legacy(run)
    kept = (run / "fields.nc.ckpt").read_bytes()
    shutil.copyfile(runs[1] / "fields.nc", run / "fields.nc.ckpt")
    r = subprocess.run(
        [sys.executable, "-m", "granular_rt.cli", "adopt", str(run)],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert r.returncode == 2 and "records of another config" in r.stderr, r.stderr
    assert not (run / "config.yaml").read_text().startswith("# granular-rt run")
    (run / "fields.nc.ckpt").write_bytes(kept)
    (run / "fields.nc.ckpt").unlink()
    from granular_rt.legacy import adopt

    with pytest.raises(FileError, match="fields.nc.ckpt: missing"):
        adopt(run)
