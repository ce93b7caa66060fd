"""The smoke sweep end to end through Snakemake."""

import csv
import math
import subprocess

import pytest

from .conftest import ROOT, SNAKEMAKE, smk


def test_the_table_has_a_row_per_group_with_exponents_or_reasons(smoke):
    """Every exponent of every group is a number with its errors, or nan with the reason;
    the systematic error holds the k and t windows only, the other analyses (band, cell) of
    analysis.dependence are fitted beside (tables/dependence.*), and every group is tested
    against analysis.reference."""
    with open(smoke / "tables" / "exponents.csv") as f:
        rows = list(csv.DictReader(f))
    assert [r["group"] for r in rows] == ["air", "liquid_900uPas"]
    for r in rows:
        for key in ("zeta", "z", "beta"):
            v = float(r[key])
            if math.isfinite(v):
                assert float(r[f"{key}_sys"]) > 0, (r["group"], key)
            else:
                assert f"{key}: " in r["reasons"], (r["group"], key, r["reasons"])
        assert r["test_name"] == "paper" and r["verdict"], r["group"]
    assert rows[0]["n_runs"] == "4"  # two sizes x two seeds
    log = (smoke / "logs" / "scaling" / "air.log").read_text()
    assert "systematic parts: k range" in log and "with band 8 d, cell 1 d (band)" in log, log
    assert "with band 5 d, cell 0.5 d (cell)" in log, log
    assert all("band" not in r["systematics"] for r in rows)
    with open(smoke / "tables" / "dependence.csv") as f:
        dep = [(r["group"], r["choice"], r["setting"]) for r in csv.DictReader(f)]
    assert ("air", "nominal", "band 5 d, cell 1 d") in dep and (
        "air",
        "band",
        "band 8 d, cell 1 d",
    ) in dep
    assert ("air", "cell", "band 5 d, cell 0.5 d") in dep
    md = (smoke / "tables" / "exponents.md").read_text()
    assert "+- 0.000" not in md and "| test of paper |" in md
    assert (smoke / "tables" / "exponents.tex").stat().st_size > 100


def test_the_seed_scatter_has_a_row_per_seed_and_their_scatter(smoke):
    with open(smoke / "tables" / "seeds_air.csv") as f:
        rows = {r["group"]: r for r in csv.DictReader(f)}
    assert sorted(rows) == ["air seed 0", "air seed 1", "air seed to seed"]
    assert rows["air seed to seed"]["status"] == "scatter"
    assert rows["air seed 0"]["n_runs"] == "2"  # one seed of each of the two sizes


def test_the_fronts_table_has_a_row_per_run(smoke):
    """How long each run's front lasted: within its run, for a reason the table names."""
    with open(smoke / "tables" / "fronts.csv") as f:
        rows = list(csv.DictReader(f))
    assert sorted(r["run"] for r in rows) == sorted(p.name for p in (smoke / "runs").iterdir())
    for r in rows:
        assert r["reason"] in ("lost", "fell back", "broke through", "the run's end"), r
        assert 0 < float(r["front_ends_s"]) <= float(r["run_end_s"]) + 1e-9, r
    assert (
        "| fluid~air_viscosity~18_diameter~140 | 2 |"
        in (smoke / "tables" / "fronts.md").read_text()
    )


def test_the_runs_are_kept_reduced(smoke):
    """reduced/RUN.nc of every run: the field near the front, all records, a few percent of
    fields.nc; its profiles are the fields' own to the 8-bit step."""
    import xarray as xr

    from granular_rt.analysis.profiles import profiles_from_fields

    runs = sorted((smoke / "runs").glob("*/fields.nc"))
    assert len(runs) == 6
    for fields in runs[:1]:
        reduced = smoke / "reduced" / f"{fields.parent.name}.nc"
        assert reduced.stat().st_size < 0.25 * fields.stat().st_size
        with xr.open_dataset(fields) as f, xr.open_dataset(reduced) as r:
            a = profiles_from_fields(f.load(), band=5, cell=1.0)
            b = profiles_from_fields(r.load(), band=5, cell=1.0)
            step = float(r.attrs["quantization_step"])
        assert abs(a.density_profile - b.density_profile).max() <= step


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
    assert rows == {
        "air": ["air dk 0.2-1 t 0-0.03 s", "air dk 0.2-1 t 0.01-0.03 s"],
        "liquid_900uPas": ["liquid_900uPas dk 0.2-1 t 0.01-0.03 s"],
    }


def test_the_analysis_runs_from_reduced_data_without_simulating(smoke, tmp_path):
    """reduced_data: the runs' reduced fields in a folder (as data/paper holds the paper's)
    give the same table, with no simulation, and without the figures that need fields."""
    import shutil

    data = tmp_path / "data"
    shutil.copytree(smoke / "reduced", data / "again")
    out = tmp_path / "again"
    r = smk(f"reduced_data={data}", "-p", out=out)  # (within --config output=...)
    assert r.returncode == 0, r.stderr[-3000:]
    assert "grt simulate" not in r.stdout + r.stderr and not (out / "runs").exists()
    with open(smoke / "tables" / "exponents.csv") as f, open(out / "tables" / "exponents.csv") as g:
        assert list(csv.DictReader(f)) == list(csv.DictReader(g))
    assert not (out / "figures" / "snapshots").exists()
    (data / "again" / next(p.name for p in (data / "again").iterdir())).unlink()
    r = smk(f"reduced_data={data}", "-n", out=tmp_path / "elsewhere" / "again")
    assert (
        r.returncode != 0 and "reduced_data: 1 run(s) have no reduced field" in r.stdout + r.stderr
    )


def test_a_config_value_never_reaches_the_shell_as_code(tmp_path):
    """A value carrying a command substitution is passed as text: the run refuses it (not a
    number), and the command never runs."""
    marker = tmp_path / "MARKER"
    bad = tmp_path / "inject.yaml"
    bad.write_text(f'set: {{run.t_end: "0.003 $(touch {marker})"}}\n')
    r = smk(out=tmp_path / "r", extra=[bad])
    assert r.returncode != 0 and not marker.exists()
    # refused before any job, as the text it is (the run's settings are checked as grt
    # simulate checks them)
    assert "run.t_end" in r.stdout + r.stderr and "$(touch" in r.stdout + r.stderr
    assert not (tmp_path / "r").exists()


def test_a_second_invocation_has_nothing_to_do(smoke):
    r = smk("-n", out=smoke)
    assert r.returncode == 0
    assert "Nothing to be done" in r.stdout + r.stderr


@pytest.mark.parametrize(
    "override, message",
    [
        ("air: {diameters_um: [200000]}", "200000 is greater than the maximum of 100000"),
        (
            "air: {diameters_um: [140], set: {grains.polydispersity: 0.7}}",
            "grains.polydispersity = 0.7: must be >= 0 and < 0.5",
        ),
        ("colour: blue", "Additional properties are not allowed ('colour' was unexpected)"),
        (
            "analysis: {window_scan: {groups: [water], k_windows: [[0.3, 1]]}}",
            "analysis.window_scan.groups: 'water' is not a group",
        ),
        (
            "stages: {late: {run: fluid~air_viscosity~18_diameter~140_seed~0, "
            "times: [0.01, 0.05]}}",
            "stages.late.times: 0.05 s is after the end of its run (0.03 s)",
        ),
        (
            "companion: {name: wide, configfile: config/nowhere.yaml}",
            "companion.configfile: cannot read 'config/nowhere.yaml' (No such file or directory",
        ),
    ],
)
def test_a_bad_config_stops_before_any_job(override, message, tmp_path):
    """Bad sweep keys (the schema), sweeps that do not fit together (granular_rt.sweep; each
    of its checks is a unit test in tests/unit/test_sweep.py) and bad run settings (the
    package's checks, reached through the sweep's set) stop the workflow before any job."""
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
    cmd = [
        *SNAKEMAKE,
        "--cores",
        "2",
        "--configfile",
        "config/smoke.yaml",
        "--config",
        f"output={out}",
    ]
    proc = subprocess.Popen(
        cmd,
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,
    )
    t0 = time.time()
    finished = []
    while time.time() - t0 < 120:
        finished = sorted((out / "runs").glob("*/fields.nc")) if (out / "runs").exists() else []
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
    r = subprocess.run(
        [
            *SNAKEMAKE,
            "-n",
            "-p",
            "--configfile",
            "config/paper.yaml",
            "--config",
            f"output={tmp_path}",
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert r.returncode == 0, r.stderr[-2000:]
    text = r.stdout + r.stderr
    import re

    counts = dict(re.findall(r"^(\w+)\s+(\d+)$", text, flags=re.M))
    assert counts["simulate"] == "43"  # 21 of the sweep, 22 of the studies (2 reuse the sweep's)
    assert counts["reduce"] == "43"
    assert counts["scaling"] == "18"  # 6 groups, the study's base and 11 variants
    # every run's profiles and spectra again for the three other analyses of
    # analysis.dependence (bands of 5 and 20 d, cells of 0.5 d)
    assert int(counts["profiles_alt"]) == 3 * int(counts["profiles"])
    assert counts["windows"] == "5"  # air_fingering, air, liquid_18uPas; by_group two liquids
    assert counts["stages"] == "5"  # walled_early, walled_late, periodic, two liquids
    assert counts["companion_simulate"] == "14"  # the periodic sweep, its 400 d study (2 seeds)
    # the companion's jobs write under OUTPUT_periodic; the rest of this test is the sweep's
    lines = [line for line in text.splitlines() if f"{tmp_path}_periodic/" not in line]
    scan = {line.split("--group ")[1].split()[0]: line for line in lines if "grt windows" in line}
    assert sorted(scan) == [
        "air",
        "air_fingering",
        "liquid_18uPas",
        "liquid_73uPas",
        "liquid_900uPas",
    ]
    assert all(
        scan[g].count("--k-window") == 3 and scan[g].count("--t-window") == 5
        for g in ("air", "air_fingering", "liquid_18uPas")
    )
    assert (
        "--k-window 0.3 1.05 --k-window 0.2 1.05 --k-window 0.4 1.05 --t-window 0.02 0.44 "
        "--t-window 0.2 0.44 --t-window 0.3 0.44 " in scan["liquid_900uPas"]
    )
    stages = [line for line in lines if "grt plot snapshots" in line and "--times" in line]
    assert sorted(line.split("--times ")[1].split(" -o")[0] for line in stages) == [
        "0.03 0.05 0.075 0.1",
        "0.05 0.1 0.13 0.16 0.19 0.21",
        "0.05 0.1 0.13 0.16 0.2",
        "0.1 0.13 0.16 0.19 0.22 0.25",
        "0.2 0.3 0.38 0.46",
    ]
    assert (
        sum(
            "runs/study~periodic_fluid~air_viscosity~18_diameter~140_seed~0/fields.nc" in line
            for line in stages
        )
        == 1
    )
    air = [s for s in lines if "grt simulate" in s and "fluid.name=air" in s]
    liq = [s for s in lines if "fluid.name=liquid_900uPas" in s]
    assert air and all(
        "--set run.t_end=0.12" in line
        for line in air
        if "study~periodic" not in line and "study~long" not in line
    )
    assert liq and all("--set contact.impact_speed=0.1" in line for line in liq)
    # every run writes 0.5 d cells, and the air runs' coupling is the default (no pins)
    assert all("--set output.analysis_cell=0.5" in line for line in air + liq)
    assert not any("coupling" in line for line in air)
    sweep = [line for line in air + liq if "study~" not in line]
    study = [line for line in air if "study~" in line]
    assert len(sweep) == 12 + 3 and all("domain.width_d=200" in line for line in sweep)
    assert len(study) == 22
    assert all("domain.width_d=100" in line for line in study if "study~width400" not in line)
    assert sum("fluid.porosity_mapping=hele_shaw" in line for line in study) == 2
    assert sum("domain.periodic_x=True" in line and "run.t_end=0.25" in line for line in study) == 2
    profiles = [line for line in lines if "grt profiles" in line]
    assert all("--cell " in line and "/reduced/" in line for line in profiles)
    assert sum("--band 5 " in line for line in profiles) == int(counts["profiles"])
    # the air groups' fits (the sweep's and the studies') use air.t_window, each liquid its
    # liquids.t_window_by_viscosity, the group of all liquids none; all test the paper's
    # exponents and take the other analyses' spectra as a dependence
    fits = {line.split("--group ")[1].split()[0]: line for line in lines if "grt scaling" in line}
    assert len(fits) == 18
    sizes = {
        int(p.split("diameter~")[1].split("_")[0].split(".")[0])
        for p in fits["air_fingering"].split("grt scaling ")[1].split(" --group")[0].split()
    }
    assert sizes == {80, 140, 210}  # air.subgroups
    for group, line in fits.items():
        t_window = {
            "liquid_18uPas": "0.04 0.1",
            "liquid_73uPas": "0.06 0.13",
            "liquid_900uPas": "0.25 0.44",
        }.get(group, "0.03 0.1")
        if group == "liquids":
            assert "--t-window" not in line, line[:300]
        else:
            assert f"--t-window {t_window} " in line, line[:300]
        assert "--k-window" not in line, (group, line[:300])  # from 3 k_c
        assert "--test-exponents 0.75 1.0 0.75 --test-name paper" in line
        assert line.count("--dependence band ") == 2 and line.count("--dependence cell ") == 1
        assert "--systematic" not in line


def test_the_periodic_air_sweep_builds_its_jobs(tmp_path):
    """config/paper_periodic.yaml (a dry run): 4 air sizes x 3 seeds without side walls to
    0.25 s, no liquids, fitted over t in [0.03, 0.23] s; config/paper.yaml's companion makes
    the same jobs, in OUTPUT_periodic."""

    def commands(configfile, out, folder):
        """The grt commands of a dry run that write under ``folder``."""
        r = subprocess.run(
            [*SNAKEMAKE, "-n", "-p", "--configfile", configfile, "--config", f"output={out}"],
            capture_output=True,
            text=True,
            cwd=ROOT,
        )
        assert r.returncode == 0, r.stderr[-2000:]
        return sorted(
            line.strip()
            for line in (r.stdout + r.stderr).splitlines()
            if "grt " in line and f"{folder}/" in line
        )

    alone = commands("config/paper_periodic.yaml", tmp_path / "alone", tmp_path / "alone")
    sims = [s for s in alone if "grt simulate" in s]
    assert len(sims) == 14 and all(
        "fluid.name=air" in s and "domain.periodic_x=True" in s and "run.t_end=0.25" in s
        for s in sims
    )
    # the 400 d study: two seeds of 210 um
    wide = [s for s in sims if "domain.width_d=400" in s]
    assert len(wide) == 2 and all("grains.diameter_um=210" in s for s in wide)
    fits = [s for s in alone if "grt scaling" in s]
    assert len(fits) == 4 and all("--t-window 0.03 0.23 " in s for s in fits)
    companion = commands("config/paper.yaml", tmp_path / "paper", tmp_path / "paper_periodic")
    assert companion == sorted(
        s.replace(f"{tmp_path}/alone/", f"{tmp_path}/paper_periodic/") for s in alone
    )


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
        return ds.attrs["input"].split("/results/")[1], ds.attrs["band_height_d"]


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
        for key in ("zeta", "z", "beta"):  # (nan where either is undetermined)
            shift = float(row[key]) - float(rows["study_base"][key])
            assert math.isclose(float(row[f"d_{key}"]), shift, abs_tol=1e-5) or (
                math.isnan(shift) and row[f"d_{key}"] == "nan"
            ), (name, key)
    point = "fluid~air_viscosity~18_diameter~140"
    runs = sorted(p.name for p in (out / "runs").glob("study~*"))
    assert runs == [f"study~{v}_{point}_seed~{s}" for v in ("base", "hs") for s in (0, 1)]
    with xr.open_dataset(out / "runs" / runs[2] / "fields.nc") as ds:
        assert ds.attrs["porosity_mapping"] == "hele_shaw"
        assert ds.sizes["x"] == 80  # the study's width, 40 d, in cells of 0.5 d
    profiles = out / "profiles"
    assert _source(profiles / f"study~band8_{point}_seed~0.nc") == (
        f"reduced/study~base_{point}_seed~0.nc",
        8.0,
    )
    assert _source(profiles / f"study~w48_{point}_seed~0.nc") == (f"reduced/{point}_seed~0.nc", 5.0)


def test_a_companion_sweep_is_made_by_the_same_command(tmp_path):
    """companion: a second config's sweep (here the smoke's 140 um air point, periodic in x)
    runs beside the first, its outputs in OUTPUT_NAME, its runs with its own settings."""
    import yaml

    smoke = yaml.safe_load((ROOT / "config" / "smoke.yaml").read_text())
    smoke.update(air={"diameters_um": [140]}, liquids={"viscosities_mPa_s": [], "diameter_um": 140})
    smoke["analysis"].pop("window_scan")  # (its groups include the liquid's)
    periodic = {**smoke, "set": {**smoke["set"], "domain.periodic_x": True}}
    periodic.pop("stages")
    (tmp_path / "periodic.yaml").write_text(yaml.safe_dump(periodic))
    main = {
        **smoke,
        "companion": {"name": "periodic", "configfile": str(tmp_path / "periodic.yaml")},
    }
    (tmp_path / "main.yaml").write_text(yaml.safe_dump(main))
    out = tmp_path / "results"
    r = subprocess.run(
        [
            *SNAKEMAKE,
            "--cores",
            "2",
            "--configfile",
            tmp_path / "main.yaml",
            "--config",
            f"output={out}",
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert r.returncode == 0, r.stderr[-3000:]
    for folder, walls in ((out, True), (tmp_path / "results_periodic", False)):
        with open(folder / "tables" / "exponents.csv") as f:
            rows = list(csv.DictReader(f))
        assert [row["group"] for row in rows] == ["air"] and rows[0]["n_runs"] == "2"
        # (cells this small fit little: a number, or the reason there is none)
        assert math.isfinite(float(rows[0]["zeta"])) or "zeta: " in rows[0]["reasons"]
        runs = sorted((folder / "runs").glob("*/config.yaml"))
        assert len(runs) == 2
        for run in runs:
            assert yaml.safe_load(run.read_text())["domain"]["periodic_x"] is not walls
    assert (out / "figures" / "stages" / "early.png").exists()


def test_the_schemas_ranges_are_the_packages():
    """One source of truth: the sweep schema's bounds on diameters, viscosities and densities
    are those of the package's config (grt config)."""
    import dataclasses

    import yaml

    from granular_rt import config as cfg

    schema = yaml.safe_load((ROOT / "workflow" / "schemas" / "config.schema.yaml").read_text())
    props = schema["properties"]

    def bounds(section, name):
        f = next(f for f in dataclasses.fields(section) if f.name == name)
        return f.metadata["gt"], f.metadata["le"]

    def schema_bounds(node):
        return node.get("exclusiveMinimum"), node.get("maximum")

    pairs = [
        (props["air"]["properties"]["diameters_um"]["items"], (cfg.Grains, "diameter")),
        (props["liquids"]["properties"]["diameter_um"], (cfg.Grains, "diameter")),
        (props["liquids"]["properties"]["viscosities_mPa_s"]["items"], (cfg.Fluid, "viscosity")),
        (props["air"]["properties"]["grain_density"], (cfg.Grains, "density")),
        (props["liquids"]["properties"]["grain_density"], (cfg.Grains, "density")),
        (props["liquids"]["properties"]["fluid_density"], (cfg.Fluid, "density")),
        (
            props["studies"]["properties"]["point"]["properties"]["diameter_um"],
            (cfg.Grains, "diameter"),
        ),
        (
            props["studies"]["properties"]["point"]["properties"]["viscosity_mPa_s"],
            (cfg.Fluid, "viscosity"),
        ),
    ]
    for node, (section, name) in pairs:
        assert schema_bounds(node) == bounds(section, name), (name, node)


def test_the_workflow_lints_clean():
    r = subprocess.run([*SNAKEMAKE, "--lint"], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0 and "Congratulations" in r.stdout + r.stderr, r.stdout[-3000:]
