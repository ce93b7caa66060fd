"""granular_rt.sweep: the runs, groups and job options of the workflow's sweep configs
(each config read as ``snakemake --configfile`` reads it: config/config.yaml, the files
merged over it, the schema's defaults filled in)."""

import re
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from snakemake.utils import update_config, validate

from granular_rt.errors import SweepError
from granular_rt.sweep import RunName, Sweep, drop_nulls, upas
from granular_rt.sweep.checks import NAMED_SETTINGS

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = str(ROOT / "config" / "example.yaml")
SCHEMA = str(ROOT / "workflow" / "schemas" / "config.schema.yaml")


def sweep_config(*files, extra: str = "") -> dict:
    config = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    for f in files:
        update_config(config, yaml.safe_load((ROOT / f).read_text()))
    if extra:
        update_config(config, yaml.safe_load(extra))
    drop_nulls(config)
    validate(config, SCHEMA)
    return config


@pytest.fixture(scope="module")
def paper():
    return Sweep(sweep_config("config/paper.yaml"))


def test_run_names_parse_and_format_both_ways():
    for name in (
        "fluid~air_viscosity~18_diameter~140_seed~0",
        "study~width400_fluid~air_viscosity~18_diameter~210_seed~2",
        "fluid~liquid_viscosity~900_diameter~140",
    ):
        assert str(RunName.parse(name)) == name
    run = RunName.parse("study~long_fluid~liquid_viscosity~73_diameter~140_seed~1")
    assert (run.fluid, run.viscosity, run.diameter, run.seed, run.study) == (
        "liquid",
        73,
        140,
        1,
        "long",
    )
    assert run.point == "study~long_fluid~liquid_viscosity~73_diameter~140"
    assert run.unprefixed == "fluid~liquid_viscosity~73_diameter~140_seed~1"
    for bad in (
        "fluid~air_viscosity~18",
        "fluid~air_viscosity~1.8_diameter~140",
        "fluid~air_viscosity~18_diameter~140_seed~0; rm -rf /",
    ):
        with pytest.raises(SweepError, match="is not a run or point name"):
            RunName.parse(bad)
    assert upas(0.073) == 73 and upas("0.9") == 900 and upas(0.018) == 18


def test_the_default_sweep():
    s = Sweep(sweep_config())
    assert s.runs == [
        f"fluid~air_viscosity~18_diameter~{d}_seed~{k}" for d in (140, 210) for k in (0, 1)
    ]
    assert s.simulated == s.runs and not s.alias and not s.study_groups
    assert s.groups == {
        "air": ["fluid~air_viscosity~18_diameter~140", "fluid~air_viscosity~18_diameter~210"]
    }
    assert s.size_groups == ["air"]
    # the air's properties are the package's (config.AIR), its grains polystyrene
    settings = s.run_settings(s.runs[0])
    assert settings["fluid.viscosity_mPa_s"] == 0.018 and settings["fluid.density"] == 1.2
    assert settings["grains.density"] == 1050 and settings["domain.periodic_x"] is True
    assert s.t_window_options("air") == ["--t-window", 0.03, 0.16]
    assert s.k_window_options("air") == []
    assert s.test_options() == ["--test-exponents", 0.75, 1.0, 0.75, "--test-name", "paper"]
    assert s.reference_options() == ["--reference", "paper:zeta=0.75,z=1.0,beta=0.75"]
    assert s.n_boot == 100 and s.reduce_below() == 25.0  # (band 20 d + 5 d)
    assert s.profile_options(s.runs[0]) == ["--band", 10, "--threshold", 0.5, "--cell", 1]
    assert s.profile_options(s.runs[0], "band5") == ["--band", 5, "--threshold", 0.5, "--cell", 1]
    assert s.profile_options(s.runs[0], "cell0p5")[-1] == 0.5
    assert s.resource("simulate", "mem_mb") == 2000 and s.resource("scaling", "runtime") == 30
    assert s.companion_config("config/config.yaml") is None


def test_the_papers_sweep_runs_and_aliases(paper):
    sweep_runs = [r for r in paper.runs if not r.startswith("study~")]
    assert len(sweep_runs) == 21  # 4 air sizes and 3 viscosities, 3 seeds
    # studies.set makes a base variant with runs of its own; width200 at the sweep's width
    # reuses the sweep's runs
    assert len(paper.runs) == 21 + 12 * 2
    point = "fluid~air_viscosity~18_diameter~140"
    assert paper.alias == {f"study~width200_{point}_seed~{k}": f"{point}_seed~{k}" for k in (0, 1)}
    assert len(paper.simulated) == 43
    assert (
        paper.fields_of("study~width200_fluid~air_viscosity~18_diameter~140_seed~1")
        == "results/paper/runs/fluid~air_viscosity~18_diameter~140_seed~1/fields.nc"
    )
    assert list(paper.groups) == [
        "air",
        "air_fingering",
        "liquid_18uPas",
        "liquid_73uPas",
        "liquid_900uPas",
        "liquids",
    ]
    assert sorted(RunName.parse(p).diameter for p in paper.groups["air_fingering"]) == [
        80,
        140,
        210,
    ]
    assert len(paper.study_groups) == 12 and "study_base" in paper.study_groups
    assert paper.window_scan_groups == [
        "air_fingering",
        "air",
        "liquid_18uPas",
        "liquid_73uPas",
        "liquid_900uPas",
    ]


def test_the_reanalysis_config_leaves_out_what_the_reduced_fields_do_not_hold(tmp_path):
    """config/reanalysis/paper.yaml: config/paper.yaml's walled air and liquids without
    its studies; exactly the runs whose reduced fields data/paper/ holds."""
    held = {p.stem for p in (ROOT / "data" / "paper" / "paper").glob("*.nc")}
    config = sweep_config("config/paper.yaml", "config/reanalysis/paper.yaml")
    for key in ("studies", "stages", "companion"):
        assert key not in config or not config[key], key
    part = Sweep({**config, "reduced_data": str(ROOT / "data" / "paper")})
    assert part.missing_reduced_data() == []
    assert set(part.runs) == held and len(held) == 21  # every run of the sweep's grid
    assert set(part.window_scan_groups) <= set(part.groups)
    # the window scan left out entirely
    config = sweep_config("config/paper.yaml", extra="analysis: {window_scan: null}")
    assert Sweep(config).window_scan_groups == []


def test_data_paper_holds_every_run_of_the_experiments_cell():
    """config/experiment.yaml analyses from data/paper/ as it is: data/paper/experiment/
    holds the reduced field of every run it asks for (two variants, three seeds), and
    nothing else."""
    sweep = Sweep(
        {**sweep_config("config/experiment.yaml"), "reduced_data": str(ROOT / "data" / "paper")}
    )
    held = {p.stem for p in (ROOT / "data" / "paper" / "experiment").glob("*.nc")}
    assert held == set(sweep.runs) and len(sweep.runs) == 2 * 3
    assert sweep.missing_reduced_data() == []
    assert list(sweep.study_groups) == ["study_base", "study_periodic"]
    # both variants are systems of their own: each has its row (and verdict) in the table
    assert sweep.exponent_groups == ["air", "study_periodic"]


KEPT_SWEEPS = [
    ("config/paper.yaml", "config/reanalysis/paper.yaml"),
    ("config/paper_periodic.yaml",),
    ("config/hele_shaw.yaml",),
    ("config/experiment.yaml",),
    ("config/experiment_sizes.yaml",),
]


@pytest.mark.parametrize("files", KEPT_SWEEPS, ids=lambda f: Path(f[0]).stem)
def test_every_kept_reduced_field_is_the_run_its_name_says(files):
    """Each reduced field in data/paper/ was made with every setting the sweep gives the run
    of its name (the file's own config_json): a kept file is that run and no other."""
    import json

    import netCDF4

    sweep = Sweep({**sweep_config(*files), "reduced_data": str(ROOT / "data" / "paper")})
    checked = 0
    for run in sweep.runs:
        path = Path(sweep.reduced_of(run))
        if not path.exists():
            continue
        with netCDF4.Dataset(path) as ds:
            made = json.loads(ds.getncattr("config_json"))
        for key, value in sweep.run_settings(sweep.source_run(run)).items():
            if key == "numerics.threads":  # how it ran, not what
                continue
            section, name = key.split(".")
            assert made[section][name] == pytest.approx(value, rel=1e-12), f"{path.name}: {key}"
        checked += 1
    assert checked >= 1


def test_the_experiments_size_runs_share_its_periodic_run_at_140_um():
    """config/experiment_sizes.yaml's 140 um run has the settings of config/experiment.yaml's
    periodic seed 0, so data/paper/experiment_sizes/ may link that run's reduced field; its
    other sizes scale the cell with d."""
    sizes = Sweep(sweep_config("config/experiment_sizes.yaml"))
    experiment = Sweep(sweep_config("config/experiment.yaml"))
    assert sizes.run_settings("fluid~air_viscosity~18_diameter~140_seed~0") == (
        experiment.run_settings("study~periodic_fluid~air_viscosity~18_diameter~140_seed~0")
    )
    assert sorted(RunName.parse(r).diameter for r in sizes.runs) == [80, 140, 210]
    for run in sizes.runs:
        settings = sizes.run_settings(run)
        assert (settings["domain.width_d"], settings["domain.pack_height_d"]) == (400, 340)
        # the experiment's 1 mm gap in units of d, though no plate acts on it here
        assert settings["plates.gap_d"] == pytest.approx(1000 / RunName.parse(run).diameter, 0.01)


@pytest.mark.parametrize(
    "studies, expected",
    [
        ("{point: {fluid: air, diameter_um: 140}, variants: {wide: {domain.width_d: 200}}}", []),
        (
            "{point: {fluid: air, diameter_um: 140}, in_exponents: true,"
            " variants: {wide: {domain.width_d: 200}}}",
            ["study_wide"],
        ),
        (
            "{point: {fluid: air, diameter_um: 140}, in_exponents: true,"
            " set: {domain.width_d: 100}, variants: {wide: {domain.width_d: 200}}}",
            ["study_base", "study_wide"],
        ),
    ],
)
def test_studies_in_exponents_adds_the_variants_groups_to_the_table(studies, expected):
    """tables/exponents holds the sweep's groups, and with studies.in_exponents each
    variant's; the base joins only where it has runs of its own (studies.set)."""
    sweep = Sweep(sweep_config("config/smoke.yaml", extra=f"studies: {studies}"))
    assert sweep.exponent_groups == list(sweep.groups) + expected


def test_data_paper_holds_every_run_of_the_hele_shaw_sweep():
    """config/hele_shaw.yaml analyses from data/paper/ as it is: data/paper/hele_shaw/
    holds the reduced field of every run it asks for (three sizes, three seeds, and the
    six variants of its study, two seeds), and nothing else."""
    sweep = Sweep(
        {**sweep_config("config/hele_shaw.yaml"), "reduced_data": str(ROOT / "data" / "paper")}
    )
    held = {p.stem for p in (ROOT / "data" / "paper" / "hele_shaw").glob("*.nc")}
    assert sweep.missing_reduced_data() == []
    assert held == set(sweep.runs) and len(held) == 3 * 3 + 6 * 2
    assert sorted({RunName.parse(r).diameter for r in sweep.groups["air"]}) == [80, 140, 210]
    assert len(sweep.study_groups) == 6


def test_the_papers_run_settings_layer_in_order(paper):
    liquid = paper.run_settings("fluid~liquid_viscosity~900_diameter~140_seed~1")
    assert liquid["fluid.name"] == "liquid_900uPas" and liquid["fluid.compressible"] is False
    assert liquid["fluid.viscosity_mPa_s"] == 0.9 and liquid["grains.density"] == 2500
    assert liquid["contact.impact_speed"] == 0.1 and liquid["run.t_end"] == 0.48
    assert liquid["numerics.coupling_predictor"] == "trend"
    study = paper.run_settings("study~periodic_fluid~air_viscosity~18_diameter~140_seed~0")
    assert study["domain.width_d"] == 100 and study["domain.periodic_x"] is True
    assert study["run.t_end"] == 0.25  # the variant's over air.set's 0.12
    assert paper.set_options("fluid~air_viscosity~18_diameter~80_seed~2")[:4] == [
        "--set",
        "domain.width_d=200",
        "--set",
        "domain.height_d=245",
    ]


def test_the_hele_shaw_sweep_fixes_its_gap_in_mm():
    """config/hele_shaw.yaml: one plate gap of 1 mm for every size (air.set_by_diameter),
    the plates' friction and gap flow on every run, and the variant without plates."""
    sweep = Sweep(sweep_config("config/hele_shaw.yaml"))
    for size, gap_d in ((80, 12.5), (140, 7.14), (210, 4.76)):
        s = sweep.run_settings(f"fluid~air_viscosity~18_diameter~{size}_seed~1")
        assert s["plates.gap_d"] == gap_d and gap_d * size == pytest.approx(1000, rel=2e-3)
        assert s["plates.friction"] == 0.16 and s["plates.gap_flow"] is True
        assert s["run.t_end"] == 0.25 and s["domain.periodic_x"] is False
    flat = sweep.run_settings("study~noplates_fluid~air_viscosity~18_diameter~140_seed~0")
    assert flat["plates.friction"] == 0 and flat["plates.gap_flow"] is False
    assert flat["domain.width_d"] == 100
    wide = sweep.run_settings("study~gap2mm_fluid~air_viscosity~18_diameter~140_seed~1")
    assert wide["plates.gap_d"] == 14.3  # the variant's over the size's
    assert len(sweep.runs) == 9 + 6 * 2
    sweep.check(EXAMPLE)


def test_the_papers_fit_options(paper):
    # a liquid's own window, then its fluid's, then analysis.t_window (null here: none)
    assert paper.t_window_options("liquid_73uPas") == ["--t-window", 0.06, 0.13]
    assert paper.t_window_options("air_fingering") == ["--t-window", 0.03, 0.1]
    assert paper.t_window_options("study_long") == ["--t-window", 0.03, 0.1]
    assert paper.t_window_options("liquids") == []
    dependence = paper.dependence_options("air_fingering")
    assert dependence.count("--dependence") == 3 and len(dependence) == 3 * (2 + 3)
    assert "results/paper/spectra/band20/fluid~air_viscosity~18_diameter~80.nc" in dependence
    scan = paper.scan_options("liquid_900uPas")
    assert scan.count("--k-window") == 3 and scan.count("--t-window") == 3
    assert paper.change_options()[:2] == ["--change", "study_width200=domain.width_d = 200"]
    assert paper.resource("simulate", "runtime") == 1440


def test_an_analysis_only_variant_reads_its_base_runs():
    s = Sweep(
        sweep_config(
            extra="studies: {point: {fluid: air, diameter_um: 140}, "
            "variants: {band5: {analysis.band_d: 5}}}"
        )
    )
    run = "study~band5_fluid~air_viscosity~18_diameter~140_seed~0"  # (studies.seeds: 1)
    assert s.alias[run] == "fluid~air_viscosity~18_diameter~140_seed~0"
    assert s.profile_options(run)[:2] == ["--band", 5]
    assert s.simulated == [r for r in s.runs if not r.startswith("study~")]


def test_the_companion_is_read_as_snakemake_reads_a_configfile(paper):
    companion = paper.companion_config(str(ROOT / "config" / "config.yaml"))
    alone = sweep_config("config/paper_periodic.yaml")
    # (the schema's defaults are filled by the companion's own validation)
    validate(companion, SCHEMA)
    assert companion.pop("output") == "results/paper_periodic"
    alone.pop("output")
    assert companion == alone


@pytest.mark.parametrize(
    "extra, message",
    [
        (
            "liquids: {viscosities_mPa_s: [0.018, 0.018]}",
            "liquids.viscosities_mPa_s: 0.018 and 0.018 mPa s name one run",
        ),
        (
            "air: {diameters_um: [80, 140], subgroups: {x: [210]}}",
            "air.subgroups.x: [210] um are not among air.diameters_um [80, 140]",
        ),
        (
            "liquids: {viscosities_mPa_s: [0.018], t_window_by_viscosity: {'0.9': [0, 1]}}",
            "liquids.t_window_by_viscosity: 0.9 mPa s is not among liquids.viscosities_mPa_s",
        ),
        (
            "analysis: {window_scan: {groups: [water], k_windows: [[0.3, 1]]}}",
            "analysis.window_scan.groups: 'water' is not a group (the groups: air)",
        ),
        (
            "analysis: {window_scan: {groups: [air], k_windows: [[0.3, 1]], "
            "by_group: {liquid_9uPas: {t_windows: [[0, 1]]}}}}",
            "analysis.window_scan.by_group: 'liquid_9uPas' is not a group",
        ),
        (
            "analysis: {seed_scatter: [air, nothing]}",
            "analysis.seed_scatter: 'nothing' is not a group",
        ),
        (
            "studies: {point: {fluid: air, diameter_um: 140}, "
            "variants: {nb: {analysis.n_boot: 5}}}",
            "studies.variants.nb: analysis.n_boot cannot differ between variants",
        ),
        (
            "studies: {point: {fluid: air, diameter_um: 80}, variants: {w: {domain.width_d: 50}}}",
            "studies.point {'fluid': 'air', 'diameter_um': 80} is not a point of the sweep",
        ),
        (
            "air: {set_by_diameter: {'80': {plates.gap_d: 12}}}",
            "air.set_by_diameter: '80' is not among air.diameters_um [140, 210]",
        ),
        (
            "stages: {late: {run: fluid~air_viscosity~18_diameter~80_seed~0, times: [0.1]}}",
            "stages.late.run: 'fluid~air_viscosity~18_diameter~80_seed~0' is not a run",
        ),
        (
            "stages: {late: {run: fluid~air_viscosity~18_diameter~140_seed~0, times: [0.2]}}",
            "stages.late.times: 0.2 s is after the end of its run (0.17 s)",
        ),
    ],
)
def test_a_sweep_that_does_not_fit_together_is_refused(extra, message):
    with pytest.raises(SweepError, match=re.escape(message)):
        Sweep(sweep_config(extra=extra)).check(EXAMPLE)


def test_a_companion_must_be_readable_and_single(tmp_path):
    s = Sweep(sweep_config(extra=f"companion: {{name: x, configfile: {tmp_path}/no.yaml}}"))
    with pytest.raises(SweepError, match="companion.configfile: cannot read .* \\(No such"):
        s.companion_config(str(ROOT / "config" / "config.yaml"))
    nested = tmp_path / "nested.yaml"
    nested.write_text("companion: {name: y, configfile: other.yaml}\n")
    s = Sweep(sweep_config(extra=f"companion: {{name: x, configfile: {nested}}}"))
    with pytest.raises(SweepError, match="has a companion of its own"):
        s.companion_config(str(ROOT / "config" / "config.yaml"))


def test_a_runs_bad_settings_name_the_run():
    s = Sweep(sweep_config(extra="air: {set: {grains.polydispersity: 0.7}}"))
    with pytest.raises(
        SweepError,
        match="run fluid~air_viscosity~18_diameter~140_seed~0: "
        "grains.polydispersity = 0.7: must be >= 0",
    ):
        s.check(EXAMPLE)


def test_reduced_data_lists_the_missing_files(tmp_path):
    s = Sweep(sweep_config(extra=f"reduced_data: {tmp_path}"))
    missing = s.missing_reduced_data()
    assert len(missing) == 4 and missing[0] == str(
        tmp_path / "results" / "fluid~air_viscosity~18_diameter~140_seed~0.nc"
    )
    assert s.reduced_of(s.runs[0]) == missing[0]
    with pytest.raises(SweepError, match="reduced_data: 4 run\\(s\\) have no reduced field"):
        s.check(EXAMPLE)


def test_the_schemas_analysis_section_is_the_packages():
    """One home: the sweep schema's entries of the analysis's options (default, bounds,
    meaning) are what granular_rt.analysis.options makes, which the CLI and granular_rt.sweep
    use; and a sweep's analysis defaults to the package's."""
    from granular_rt.analysis.options import OPTIONS, schema_properties

    analysis = yaml.safe_load(Path(SCHEMA).read_text())["properties"]["analysis"]["properties"]
    made = schema_properties()
    assert set(made) == {"band_d", "threshold", "cell_d", "k_window", "t_window", "n_boot"}
    for key, entry in made.items():
        assert analysis[key] == entry, f"{key}: run python -m granular_rt.analysis.options"
    config = sweep_config()
    config["analysis"] = {}
    validate(config, SCHEMA)  # (fills the schema's defaults)
    assert config["analysis"]["band_d"] == OPTIONS.band_d
    assert config["analysis"]["threshold"] == OPTIONS.threshold
    assert config["analysis"]["n_boot"] == OPTIONS.n_boot


# -- names are the truth: families of cases, generated ---------------------------------------
# every block whose keys become a run's --set options, as YAML to merge over config.yaml
SET_BLOCKS = {
    "set": lambda kv: {"set": kv},
    "air.set": lambda kv: {"air": {"set": kv}},
    "air.set_by_diameter.140": lambda kv: {"air": {"set_by_diameter": {"140": kv}}},
    "liquids.set": lambda kv: {"liquids": {"viscosities_mPa_s": [0.9], "set": kv}},
    "liquids.set_by_viscosity.0.9": lambda kv: {
        "liquids": {"viscosities_mPa_s": [0.9], "set_by_viscosity": {"0.9": kv}}
    },
    "studies.set": lambda kv: {
        "studies": {
            "point": {"fluid": "air", "diameter_um": 140},
            "set": kv,
            "variants": {"w": {"domain.width_d": 300}},
        }
    },
    "studies.variants.v": lambda kv: {
        "studies": {"point": {"fluid": "air", "diameter_um": 140}, "variants": {"v": kv}}
    },
}
SAFE = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@SAFE
@given(
    block=st.sampled_from(sorted(SET_BLOCKS)),
    key=st.sampled_from(sorted(NAMED_SETTINGS)),
    value=st.one_of(st.integers(0, 1000), st.floats(0.001, 1000), st.booleans(), st.text()),
    spaced=st.booleans(),
)
def test_no_set_block_may_change_what_a_run_name_carries(block, key, value, spaced):
    """Any block, any named setting, any value: refused before any job, naming both (the
    schema refuses first the keys its patterns do not admit: padded, or with capitals in a
    variant)."""
    from snakemake_interface_common.exceptions import WorkflowError

    extra = yaml.safe_dump(SET_BLOCKS[block]({f" {key} " if spaced else key: value}))
    try:
        config = sweep_config(extra=extra)
    except WorkflowError as exc:
        assert "does not match" in str(exc) and key in str(exc)
        return
    with pytest.raises(SweepError, match=re.escape(f"{block}: ") + r".*" + re.escape(key)):
        Sweep(config)


@SAFE
@given(block=st.sampled_from(sorted(SET_BLOCKS)), value=st.floats(0.5, 2.0))
def test_other_settings_in_a_set_block_are_the_runs(block, value):
    extra = yaml.safe_dump(SET_BLOCKS[block]({"contact.restitution": round(value, 3)}))
    sweep = Sweep(sweep_config(extra=extra))
    assert any(
        sweep.run_settings(r).get("contact.restitution") == round(value, 3) for r in sweep.runs
    )


@SAFE
@given(
    whole=st.integers(50, 570),
    fraction=st.floats(1e-6, 0.999, exclude_max=True),
    where=st.sampled_from(["air", "liquids"]),
)
def test_a_diameter_a_name_cannot_carry_is_refused(whole, fraction, where):
    """The schema asks for whole um; a config handed to Sweep directly is checked too."""
    size = whole + fraction
    config = sweep_config(extra="liquids: {viscosities_mPa_s: [0.9]}")
    if where == "air":
        config["air"]["diameters_um"], key = [size], "air.diameters_um"
    else:
        config["liquids"]["diameter_um"], key = size, "liquids.diameter_um"
    with pytest.raises(SweepError, match=re.escape(key) + ".*cannot be carried by a run's name"):
        Sweep(config)
    config["air"]["diameters_um"], config["liquids"]["diameter_um"] = [whole], whole
    assert all(f"diameter~{whole}_" in r for r in Sweep(config).runs)


@SAFE
@given(micro=st.integers(10, 900), fraction=st.floats(1e-4, 0.9999))
def test_a_viscosity_a_name_cannot_carry_is_refused(micro, fraction):
    """Names carry whole uPa s: 0.0184 mPa s is refused, not rounded to 0.018."""
    mu = (micro + fraction) / 1000
    with pytest.raises(SweepError, match="liquids.viscosities_mPa_s: .* cannot be carried"):
        Sweep(sweep_config(extra=f"liquids: {{viscosities_mPa_s: [{mu!r}]}}"))
    runs = Sweep(sweep_config(extra=f"liquids: {{viscosities_mPa_s: [{micro / 1000!r}]}}")).runs
    assert f"fluid~liquid_viscosity~{micro}_diameter~140_seed~0" in runs


@SAFE
@given(sizes=st.lists(st.sampled_from([80, 140, 210, 570]), min_size=2, max_size=5))
def test_a_point_listed_twice_is_refused(sizes):
    extra = f"air: {{diameters_um: {sizes}}}"
    if len(set(sizes)) == len(sizes):
        assert len(Sweep(sweep_config(extra=extra)).points) == len(sizes)
    else:
        with pytest.raises(SweepError, match=r"air.diameters_um: \d+ um is listed twice"):
            Sweep(sweep_config(extra=extra))


@SAFE
@given(
    out=st.one_of(
        st.text(alphabet=" \t", max_size=3),
        st.builds(
            lambda n, dots: "/" * n + "/..".join([""] * dots), st.integers(1, 3), st.integers(0, 3)
        ),
    )
)
def test_an_output_that_is_empty_or_a_root_is_refused(out):
    config = sweep_config()
    config["output"] = out
    with pytest.raises(SweepError, match="output: .*(empty|filesystem root)"):
        Sweep(config)


@pytest.mark.parametrize("out", ["results", "results/x/", "/tmp/sweep", "./r"])
def test_an_output_folder_of_its_own_is_taken(out):
    config = sweep_config()
    config["output"] = out
    assert Sweep(config).out == out


def test_a_group_s_time_window_comes_from_its_most_specific_setting():
    """The documented precedence (docs/workflow.md): a study variant's analysis.t_window,
    then the viscosity's liquids.t_window_by_viscosity, then its fluid's t_window, then
    analysis.t_window; each group says which key set its window."""
    s = Sweep(
        sweep_config(
            extra="""
analysis: {t_window: [0.01, 0.5]}
air: {t_window: [0.03, 0.2]}
liquids:
  viscosities_mPa_s: [0.9, 0.073]
  t_window: [0.05, 0.3]
  t_window_by_viscosity: {"0.9": [0.1, 0.4]}
studies:
  point: {fluid: liquid, viscosity_mPa_s: 0.9, diameter_um: 140}
  variants:
    late: {analysis.t_window: [0.2, 0.45]}
    wide: {domain.width_d: 400}
"""
        )
    )
    assert s.t_window("air") == ([0.03, 0.2], "air.t_window")
    assert s.t_window("liquid_900uPas") == (
        [0.1, 0.4],
        "liquids.t_window_by_viscosity (liquid_900uPas)",
    )
    assert s.t_window("liquid_73uPas") == ([0.05, 0.3], "liquids.t_window")
    assert s.t_window("liquids") == ([0.05, 0.3], "liquids.t_window")
    assert s.t_window("study_late") == ([0.2, 0.45], "studies.variants.late.analysis.t_window")
    # a variant without its own window: its point's viscosity, not a name's prefix, decides
    assert s.t_window("study_wide") == (
        [0.1, 0.4],
        "liquids.t_window_by_viscosity (liquid_900uPas)",
    )
    assert s.t_window_options("study_late") == ["--t-window", 0.2, 0.45]
    config = sweep_config()
    config["analysis"].pop("t_window")
    bare = Sweep(config)
    assert bare.t_window("air") == (None, None) and bare.t_window_options("air") == []
