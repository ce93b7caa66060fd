"""The smoke sweep end to end through Snakemake (issue 6, first part)."""

import csv
import math
import subprocess

import pytest

from .conftest import ROOT, SNAKEMAKE, smk


def test_the_table_has_a_row_per_group_with_finite_exponents(smoke):
    with open(smoke / "tables" / "exponents.csv") as f:
        rows = list(csv.DictReader(f))
    assert [r["group"] for r in rows] == ["air", "liquid_900uPas"]
    for r in rows:
        for key in ("zeta", "z", "beta", "tau", "collapse_quality"):
            assert math.isfinite(float(r[key])), (r["group"], key)
    assert rows[0]["n_runs"] == "4"  # two sizes x two seeds
    for ext in ("md", "tex"):
        assert (smoke / "tables" / f"exponents.{ext}").stat().st_size > 100


def test_the_figures_exist(smoke):
    figs = list((smoke / "figures").rglob("*.png"))
    # master curves of 2 groups, air's size invariance and sizes side by side, 6 runs, and
    # the stages figure of one run
    assert len(figs) == 2 + 2 + 6 + 1
    assert all(f.stat().st_size > 20_000 for f in figs)
    log = (smoke / "logs" / "stages" / "early.log").read_text()
    assert (smoke / "figures" / "stages" / "early.png").exists(), log


def test_the_window_scan_has_a_row_per_window(smoke):
    """analysis.window_scan: each group's rows, by_group with windows of its own."""
    rows = {}
    for group in ("air", "liquid_900uPas"):
        with open(smoke / "tables" / f"windows_{group}.csv") as f:
            rows[group] = [r["group"] for r in csv.DictReader(f)]
    assert rows == {"air": ["air dk 0.2-1 t 0-0.03 s", "air dk 0.2-1 t 0.01-0.03 s"],
                    "liquid_900uPas": ["liquid_900uPas dk 0.2-1 t 0.01-0.03 s"]}


def test_a_second_invocation_has_nothing_to_do(smoke):
    r = smk("-n", out=smoke)
    assert r.returncode == 0
    assert "Nothing to be done" in r.stdout + r.stderr


@pytest.mark.parametrize("override, message", [
    ("air: {diameters_um: [600]}", "600 is greater than the maximum of 570"),
    ("colour: blue", "Additional properties are not allowed ('colour' was unexpected)"),
    ("analysis: {window_scan: {groups: [water], k_windows: [[0.3, 1]]}}",
     "analysis.window_scan.groups: 'water' is not a group"),
    ("analysis: {window_scan: {groups: [air], k_windows: [[0.3, 1]], "
     "by_group: {liquid_9uPas: {t_windows: [[0, 1]]}}}}",
     "analysis.window_scan.by_group: 'liquid_9uPas' is not a group"),
    ("air: {diameters_um: [80, 140], subgroups: {x: [210]}}",
     "air.subgroups.x: [210] um are not among air.diameters_um [80, 140]"),
    ("liquids: {viscosities_mPa_s: [0.018], diameter_um: 140, "
     "t_window_by_viscosity: {'0.9': [0, 1]}}",
     "liquids.t_window_by_viscosity: 0.9 mPa s is not among liquids.viscosities_mPa_s [0.018]"),
    ("studies: {point: {fluid: air, diameter_um: 140}, variants: {nb: {analysis.n_boot: 5}}}",
     "studies.variants.nb: analysis.n_boot cannot differ between variants (allowed: "
     "analysis.band_d, analysis.threshold, analysis.k_window, analysis.t_window)"),
    ("stages: {late: {run: fluid~air_viscosity~18_diameter~80_seed~0, times: [0.1]}}",
     "stages.late.run: 'fluid~air_viscosity~18_diameter~80_seed~0' is not a run of this sweep"),
    ("stages: {late: {run: fluid~air_viscosity~18_diameter~140_seed~0, times: [0.01, 0.05]}}",
     "stages.late.times: 0.05 s is after the end of its run (0.03 s)"),
    ("companion: {name: wide, configfile: config/nowhere.yaml}",
     "companion.configfile: cannot read 'config/nowhere.yaml' (No such file or directory"),
])
def test_a_bad_config_stops_before_any_job(override, message, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(override + "\n")
    r = smk(out=tmp_path / "r", extra=[bad])
    assert r.returncode != 0
    assert message in r.stdout + r.stderr
    assert not (tmp_path / "r").exists()


def test_an_interrupted_sweep_completes_without_redoing_finished_runs(tmp_path):
    import signal
    import time

    out = tmp_path / "results"
    cmd = [*SNAKEMAKE, "--cores", "2", "--configfile", "config/smoke.yaml", "--config",
           f"output={out}"]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, start_new_session=True)
    t0 = time.time()
    finished = []
    while time.time() - t0 < 120:
        finished = sorted((out / "runs").glob("*/fields.nc")) if (out / "runs").exists() \
            else []
        if len(finished) >= 3 or proc.poll() is not None:
            break
        time.sleep(0.2)
    assert proc.poll() is None, "the sweep ended before it could be interrupted"
    # SIGTERM to snakemake and the jobs it runs. Snakemake takes it as "finish the running
    # jobs, start no new one": a job it was launching at that instant (the kill comes just as
    # a run completes, when the next one starts) missed the signal and would run to its end,
    # so the group is signalled again until everything has stopped, as a batch system does
    # until its job is gone.
    import os

    for _ in range(24):
        os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(timeout=5)
            break
        except subprocess.TimeoutExpired:
            continue
    assert proc.poll() is not None, "snakemake did not stop within 2 minutes of SIGTERM"
    # (snakemake removes the outputs of the jobs it stopped, even one that had just appeared)
    done = {p: p.stat().st_mtime_ns for p in sorted((out / "runs").glob("*/fields.nc"))}
    assert 1 <= len(done) < 6
    # no partial file looks finished: runs that were going have no fields.nc
    for run in (out / "runs").iterdir():
        if not (run / "fields.nc").exists():
            assert not any(run.glob("fields.nc")) and (run / "config.yaml").exists()
    r = smk("--rerun-incomplete", out=out)
    assert r.returncode == 0, r.stderr[-3000:]
    for p, mtime in done.items():
        assert p.stat().st_mtime_ns == mtime, f"{p} was redone"
    assert len(list((out / "runs").glob("*/fields.nc"))) == 6
    assert (out / "tables" / "exponents.csv").exists()


def test_the_papers_sweep_builds_its_jobs(tmp_path):
    """config/paper.yaml (a dry run): 4 air sizes + 3 viscosities, 3 seeds, 5 groups, and the
    studies, with the per-fluid, per-viscosity and per-study overrides reaching the runs."""
    r = subprocess.run([*SNAKEMAKE, "-n", "-p", "--configfile", "config/paper.yaml", "--config",
                        f"output={tmp_path}"], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr[-2000:]
    text = r.stdout + r.stderr
    import re

    counts = dict(re.findall(r"^(\w+)\s+(\d+)$", text, flags=re.M))
    assert counts["simulate"] == "45"  # 21 of the sweep, 24 of the studies (2 reuse the sweep's)
    assert counts["scaling"] == "24"  # 6 groups, the study's base and 17 variants
    # analysis.window_scan: air_fingering, air, liquid_18uPas, and by_group two liquids and
    # the 0.5 d analysis cells
    assert counts["windows"] == "6"
    assert counts["stages"] == "5"  # walled_early, walled_late, periodic, two liquids
    assert counts["companion_simulate"] == "12"  # the periodic sweep (next test)
    # the companion's jobs write under OUTPUT_periodic; the rest of this test is the sweep's
    lines = [line for line in text.splitlines() if f"{tmp_path}_periodic/" not in line]
    scan = {line.split("--group ")[1].split()[0]: line for line in lines
            if "grt windows" in line}
    assert sorted(scan) == ["air", "air_fingering", "liquid_18uPas", "liquid_73uPas",
                            "liquid_900uPas", "study_acell05"]
    assert all(scan[g].count("--k-window") == 3 and scan[g].count("--t-window") == 5
               for g in ("air", "air_fingering", "liquid_18uPas"))
    assert "--k-window 0.3 1.05 --k-window 0.2 1.05 --k-window 0.3 1.5 --t-window 0.0 0.44 " \
        "--t-window 0.2 0.44 --t-window 0.3 0.44 " in scan["liquid_900uPas"]
    assert "--k-window 0.3 1.05 --k-window 0.6 2.1 --t-window 0.005 0.1 " \
        in scan["study_acell05"]
    stages = [line for line in lines if "grt plot snapshots" in line and "--times" in line]
    assert sorted(line.split("--times ")[1].split(" -o")[0] for line in stages) == [
        "0.03 0.05 0.075 0.1", "0.05 0.1 0.13 0.16 0.19 0.21", "0.05 0.1 0.13 0.16 0.2",
        "0.1 0.13 0.16 0.19 0.22 0.25", "0.2 0.3 0.38 0.46"]
    assert sum("runs/study~periodic_fluid~air_viscosity~18_diameter~140_seed~0/fields.nc"
               in line for line in stages) == 1
    air = [s for s in lines if "grt simulate" in s and "fluid.name=air" in s]
    liq = [s for s in lines if "fluid.name=liquid_900uPas" in s]
    assert air and all("--set run.t_end=0.12" in line for line in air
                       if "study~periodic" not in line and "study~long" not in line)
    assert liq and all("--set contact.impact_speed=0.1" in line for line in liq)
    sweep = [line for line in air + liq if "study~" not in line]
    study = [line for line in air if "study~" in line]
    assert len(sweep) == 12 + 3 and all("domain.width_d=200" in line for line in sweep)
    assert len(study) == 24
    assert all("domain.width_d=100" in line for line in study if "study~width400" not in line)
    assert sum("fluid.porosity_mapping=hele_shaw" in line for line in study) == 2
    assert sum("domain.periodic_x=True" in line and "run.t_end=0.25" in line
               for line in study) == 2
    # the air groups' fits (the sweep's and the studies') use air.t_window, analysis-only
    # variants their own window, each liquid its liquids.t_window_by_viscosity, the group of
    # all liquids none
    fits = {line.split("--group ")[1].split()[0]: line for line in lines
            if "grt scaling" in line}
    assert len(fits) == 24
    sizes = {int(p.split("diameter~")[1].split("_")[0].split(".")[0])
             for p in fits["air_fingering"].split("grt scaling ")[1].split(" --group")[0].split()}
    assert sizes == {80, 140, 210}  # air.subgroups
    for group, line in fits.items():
        t_window = {"study_tlate": "0.03 0.1", "liquid_73uPas": "0.0 0.13",
                    "liquid_900uPas": "0.0 0.44"}.get(group, "0.0 0.1")
        if group == "liquids":
            assert "--t-window" not in line, line[:300]
        else:
            assert f"--t-window {t_window} " in line, line[:300]
        k_window = {"study_kwin02": "0.2 1.05", "study_kwin15": "0.3 1.5"}.get(group,
                                                                             "0.3 1.05")
        assert f"--k-window {k_window} " in line, (group, line[:300])


def test_the_periodic_air_sweep_builds_its_jobs(tmp_path):
    """config/paper_periodic.yaml (a dry run): 4 air sizes x 3 seeds without side walls to
    0.25 s, no liquids, fitted over t in [0.03, 0.23] s; config/paper.yaml's companion makes
    the same jobs, in OUTPUT_periodic."""
    def commands(configfile, out, folder):
        """The grt commands of a dry run that write under ``folder``."""
        r = subprocess.run([*SNAKEMAKE, "-n", "-p", "--configfile", configfile, "--config",
                            f"output={out}"], capture_output=True, text=True, cwd=ROOT)
        assert r.returncode == 0, r.stderr[-2000:]
        return sorted(line.strip() for line in (r.stdout + r.stderr).splitlines()
                      if "grt " in line and f"{folder}/" in line)

    alone = commands("config/paper_periodic.yaml", tmp_path / "alone", tmp_path / "alone")
    sims = [s for s in alone if "grt simulate" in s]
    assert len(sims) == 12 and all("fluid.name=air" in s and "domain.periodic_x=True" in s
                                   and "run.t_end=0.25" in s for s in sims)
    fits = [s for s in alone if "grt scaling" in s]
    assert len(fits) == 2 and all("--t-window 0.03 0.23 " in s for s in fits)
    companion = commands("config/paper.yaml", tmp_path / "paper", tmp_path / "paper_periodic")
    assert companion == sorted(s.replace(f"{tmp_path}/alone/", f"{tmp_path}/paper_periodic/")
                               for s in alone)


def test_the_report_holds_the_figures_and_the_table(smoke):
    report = smoke / "report.html"
    r = smk("--report", str(report), out=smoke)
    assert r.returncode == 0, r.stderr[-2000:]
    text = report.read_text(errors="replace")
    assert report.stat().st_size > 100_000
    for name in ("master_air.png", "exponents.csv", "master curves", "snapshots"):
        assert name in text, name


STUDY = """studies:
  point: {fluid: air, diameter_um: 140}
  set: {domain.width_d: 40}
  seeds: 2
  variants:
    w48: {domain.width_d: 48}
    hs: {fluid.porosity_mapping: hele_shaw}
    band8: {analysis.band_d: 8}
"""


def _source(profiles):
    import xarray as xr

    with xr.open_dataset(profiles) as ds:
        return ds.attrs["source"].split("/results/")[1], ds.attrs["band_height_d"]


def test_a_study_adds_its_variants_and_the_sensitivity_table(smoke, tmp_path):
    """Variants of one point in cells of their own width (studies.set): one with runs of its
    own (another porosity mapping), one that re-analyses the base's runs (another band
    height), one that coincides with the sweep's own runs (its width) and reuses them; the
    table gives each one's shifts from the base."""
    import shutil

    import xarray as xr

    out = tmp_path / "results"
    shutil.copytree(smoke, out)  # the sweep is done: only the study's jobs remain
    study = tmp_path / "study.yaml"
    study.write_text(STUDY)
    r = smk(out=out, extra=[study])
    assert r.returncode == 0, r.stderr[-3000:]
    with open(out / "tables" / "sensitivity.csv") as f:
        rows = {row["group"]: row for row in csv.DictReader(f)}
    assert list(rows) == ["study_base", "study_w48", "study_hs", "study_band8"]  # config order
    assert rows["study_hs"]["change"] == "fluid.porosity_mapping = hele_shaw"
    for name, row in rows.items():
        for key in ("zeta", "z", "beta"):
            shift = float(row[key]) - float(rows["study_base"][key])
            assert math.isclose(float(row[f"d_{key}"]), shift, abs_tol=1e-5), (name, key)
    point = "fluid~air_viscosity~18_diameter~140"
    runs = sorted(p.name for p in (out / "runs").glob("study~*"))
    assert runs == [f"study~{v}_{point}_seed~{s}" for v in ("base", "hs") for s in (0, 1)]
    with xr.open_dataset(out / "runs" / runs[2] / "fields.nc") as ds:
        assert ds.attrs["porosity_mapping"] == "hele_shaw"
        assert ds.sizes["x"] == 40  # the study's width
    profiles = out / "profiles"
    assert _source(profiles / f"study~band8_{point}_seed~0.nc") == \
        (f"runs/study~base_{point}_seed~0/fields.nc", 8.0)
    assert _source(profiles / f"study~w48_{point}_seed~0.nc") == \
        (f"runs/{point}_seed~0/fields.nc", 5.0)


def test_a_companion_sweep_is_made_by_the_same_command(tmp_path):
    """companion: a second config's sweep (here the smoke's 140 um air point, periodic in x)
    runs beside the first, its outputs in OUTPUT_NAME, its runs with its own settings."""
    import yaml

    smoke = yaml.safe_load((ROOT / "config" / "smoke.yaml").read_text())
    smoke.update(air={"diameters_um": [140]}, liquids={"viscosities_mPa_s": [],
                                                       "diameter_um": 140})
    smoke["analysis"].pop("window_scan")  # (its groups include the liquid's)
    periodic = {**smoke, "set": {**smoke["set"], "domain.periodic_x": True}}
    periodic.pop("stages")
    (tmp_path / "periodic.yaml").write_text(yaml.safe_dump(periodic))
    main = {**smoke, "companion": {"name": "periodic",
                                   "configfile": str(tmp_path / "periodic.yaml")}}
    (tmp_path / "main.yaml").write_text(yaml.safe_dump(main))
    out = tmp_path / "results"
    r = subprocess.run([*SNAKEMAKE, "--cores", "2", "--configfile", tmp_path / "main.yaml",
                        "--config", f"output={out}"], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr[-3000:]
    for folder, walls in ((out, True), (tmp_path / "results_periodic", False)):
        with open(folder / "tables" / "exponents.csv") as f:
            rows = list(csv.DictReader(f))
        assert [row["group"] for row in rows] == ["air"] and rows[0]["n_runs"] == "2"
        assert math.isfinite(float(rows[0]["zeta"]))
        runs = sorted((folder / "runs").glob("*/config.yaml"))
        assert len(runs) == 2
        for run in runs:
            assert yaml.safe_load(run.read_text())["domain"]["periodic_x"] is not walls
    assert (out / "figures" / "stages" / "early.png").exists()
