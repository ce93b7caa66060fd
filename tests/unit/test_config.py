"""Config loading: units, defaults, overrides and the error messages for bad input."""

import re
from pathlib import Path

import pytest

from granular_rt.config import (
    ConfigError,
    config_to_dict,
    describe_config,
    load_config,
)


def test_defaults_are_si_and_round_trip():
    cfg = load_config()
    assert cfg.grains.diameter == pytest.approx(140e-6)
    assert cfg.fluid.viscosity == pytest.approx(1.8e-5)
    as_yaml = config_to_dict(cfg)
    assert as_yaml["grains"]["diameter_um"] == 140.0
    assert load_config(as_yaml) == cfg


def test_yaml_file_and_overrides(tmp_path):
    path = tmp_path / "run.yaml"
    path.write_text("grains:\n  diameter_um: 80\nfluid:\n  viscosity_mPa_s: 0.9\n")
    cfg = load_config(path, overrides=["grains.diameter_um=210", "run.seed=3"])
    assert cfg.grains.diameter == pytest.approx(210e-6)
    assert cfg.fluid.viscosity == pytest.approx(0.9e-3)
    assert cfg.run.seed == 3


def test_describe_lists_every_key_with_unit():
    text = describe_config(load_config())
    assert "diameter_um" in text and "[um]" in text and "viscosity_mPa_s" in text


BAD = [
    (
        {"grains": {"diamter_um": 80}},
        "grains.diamter_um: unknown key (did you mean 'diameter_um'?)",
    ),
    ({"grain": {}}, "grain: unknown section (did you mean 'grains'?)"),
    ({"grains": {"diameter_um": -5}}, "grains.diameter_um = -5: must be > 0"),
    ({"grains": {"diameter_um": 0}}, "grains.diameter_um = 0: must be > 0"),
    ({"grains": {"diameter_um": "big"}}, "grains.diameter_um = 'big': must be a number"),
    ({"grains": {"density": 0}}, "grains.density = 0: must be > 0"),
    ({"grains": {"polydispersity": 0.7}}, "grains.polydispersity = 0.7: must be >= 0 and < 0.5"),
    ({"fluid": {"viscosity_mPa_s": -1}}, "fluid.viscosity_mPa_s = -1: must be > 0"),
    ({"fluid": {"density": 0}}, "fluid.density = 0: must be > 0"),
    ({"fluid": {"density": 2000}}, "fluid.density = 2000: must be < grains.density"),
    ({"fluid": {"compressible": "yes"}}, "fluid.compressible = 'yes': must be true or false"),
    ({"domain": {"pack_height_d": 500}}, "domain.pack_height_d = 500: must be < domain.height_d"),
    ({"domain": {"width_d": 1}}, "domain.width_d = 1: must be >= 4"),
    ({"domain": {"height_d": float("nan")}}, "domain.height_d = nan: must be a finite number"),
    ({"contact": {"restitution": 1.5}}, "contact.restitution = 1.5: must be > 0 and <= 1"),
    ({"contact": {"restitution": 0}}, "contact.restitution = 0: must be > 0 and <= 1"),
    ({"contact": {"friction": -0.1}}, "contact.friction = -0.1: must be >= 0"),
    ({"contact": {"overlap_target": 0.2}}, "contact.overlap_target = 0.2: must be > 0 and <= 0.05"),
    ({"contact": {"normal_stiffness": -3}}, "contact.normal_stiffness = -3: must be > 0"),
    ({"numerics": {"steps_per_contact": 5}}, "numerics.steps_per_contact = 5: must be >= 10"),
    (
        {"numerics": {"steps_per_contact": 20.5}},
        "numerics.steps_per_contact = 20.5: must be an integer",
    ),
    ({"numerics": {"threads": 0}}, "numerics.threads = 0: must be >= 1"),
    ({"numerics": {"dt": 0}}, "numerics.dt = 0: must be > 0"),
    ({"run": {"t_end": 0}}, "run.t_end = 0: must be > 0"),
    ({"run": {"t_end": -1}}, "run.t_end = -1: must be > 0"),
    ({"run": {"seed": -1}}, "run.seed = -1: must be >= 0"),
    ({"run": {"seed": True}}, "run.seed = True: must be an integer"),
    ({"run": {"t_end": None}}, "run.t_end = null: a value is required"),
    ({"run": 3}, "run: must be a mapping"),
]


@pytest.mark.parametrize("data, message", BAD, ids=[m.split(":")[0] for _, m in BAD])
def test_bad_config_names_key_value_and_range(data, message):
    with pytest.raises(ConfigError) as err:
        load_config(data)
    assert message in str(err.value)


def test_bad_override_syntax():
    with pytest.raises(ConfigError, match="must look like section.key=value"):
        load_config(overrides=["grains.diameter_um"])
    with pytest.raises(ConfigError, match="the key must be section.key"):
        load_config(overrides=["diameter_um=3"])


def test_bad_files(tmp_path):
    with pytest.raises(ConfigError, match="missing.yaml: no such file"):
        load_config(tmp_path / "missing.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("grains: [1, 2\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_config(bad)
    top = tmp_path / "list.yaml"
    top.write_text("- 1\n- 2\n")
    with pytest.raises(ConfigError, match="top level must be a mapping"):
        load_config(top)


def test_explicit_dt_above_accuracy_limit_rejected():
    from granular_rt.model import derive

    with pytest.raises(ConfigError, match=r"numerics.dt = 0.001: must be <= t_c / steps_per"):
        derive(load_config({"numerics": {"dt": 1e-3}}))


def test_exponent_without_a_dot_is_a_number():
    """YAML 1.1 reads 1e-6 as a string; the config takes it as the number it means."""
    cfg = load_config({}, overrides=["numerics.dt=1e-9", "run.t_end=2e-2"])
    assert cfg.numerics.dt == 1e-9 and cfg.run.t_end == 0.02
    with pytest.raises(ConfigError, match="must be a number"):
        load_config({}, overrides=["run.t_end=1e-6x"])


_CONFIG = Path(__file__).resolve().parents[2] / "config"


@pytest.mark.parametrize(
    "path", [_CONFIG / "example.yaml", *sorted(_CONFIG.glob("paper/*.yaml"))], ids=lambda p: p.name
)
def test_shipped_configs_load_and_derive_a_time_step(path):
    from granular_rt.model import derive

    cfg = load_config(path)
    derived = derive(cfg)
    assert 0 < derived.time_step <= derived.contact_time / cfg.numerics.steps_per_contact


def test_a_run_config_written_before_a_key_existed_keeps_its_old_behaviour(tmp_path):
    """A run directory's config.yaml is a complete dump; one without coupling_predictor
    (written before it existed) is adopted with 'hold', what those runs did, while a new
    config gets the present default 'trend'."""
    import yaml

    from granular_rt.config import config_to_dict
    from granular_rt.legacy import legacy_config as load_run_config

    assert load_config({}).numerics.coupling_predictor == "trend"
    dump = config_to_dict(load_config({}))
    del dump["numerics"]["coupling_predictor"]
    old = tmp_path / "old.yaml"
    old.write_text(yaml.safe_dump(dump))
    assert load_run_config(old).numerics.coupling_predictor == "hold"
    dump["numerics"]["coupling_predictor"] = "trend"
    old.write_text(yaml.safe_dump(dump))
    assert load_run_config(old).numerics.coupling_predictor == "trend"
    # the force-change measure: over the grains now, over cells before the key existed
    assert load_config({}).numerics.coupling_force_measure == "grains"
    del dump["numerics"]["coupling_force_measure"]
    old.write_text(yaml.safe_dump(dump))
    assert load_run_config(old).numerics.coupling_force_measure == "cells"
    old.write_text("numerics: [1, 2]\n")
    with pytest.raises(ConfigError, match="numerics"):
        load_run_config(old)


@pytest.mark.parametrize(
    "content, message",
    [
        (b"", "empty; a run's config sets at least its grains"),
        (b"# nothing but a comment\n", "empty"),
        (bytes(range(256)), "not a UTF-8 text file"),
        ("grains: {density: 1}\n".encode("utf-16"), "not a UTF-8 text file"),
        (
            b"grains:\n  density: 1\n  density: 2\n",
            "the key 'density' is given twice (first on line 2)",
        ),
        (
            b"grains:\n  a: &x [1, 2, 3]\n  b: [*x, *x, *x]\n",
            "an alias (*x); a config has no aliases",
        ),
    ],
)
def test_config_files_that_are_not_configs_are_refused(tmp_path, content, message):
    path = tmp_path / "bad.yaml"
    path.write_bytes(content)
    with pytest.raises(ConfigError, match=re.escape(message)):
        load_config(path)


def test_a_long_bad_value_is_shortened_in_the_message():
    with pytest.raises(ConfigError) as info:
        load_config({"grains": {"diameter_um": list(range(10**6))}})
    assert len(str(info.value)) < 300 and "..." in str(info.value)


def test_a_run_config_round_trips_through_its_yaml(tmp_path):
    from granular_rt.config import config_to_dict, config_yaml

    cfg = load_config(_CONFIG / "example.yaml")
    path = tmp_path / "config.yaml"
    path.write_text(config_yaml(cfg))
    assert config_to_dict(load_config(path)) == config_to_dict(cfg)


def test_the_configuration_reference_is_current():
    """docs/config.md is what `python -m granular_rt.config` makes from the dataclasses: a
    key, default, range or doc changed in the code shows up there (regenerate it)."""
    from pathlib import Path

    from granular_rt.config import reference_markdown

    doc = Path(__file__).resolve().parents[2] / "docs" / "config.md"
    assert doc.read_text() == reference_markdown(), (
        "run: python -m granular_rt.config > docs/config.md"
    )


def test_importing_the_config_and_the_sweep_loads_no_numba():
    """The config and the sweep (every Snakemake process) are light: no numba, no kernels,
    no xarray."""
    import subprocess
    import sys

    code = (
        "import sys, granular_rt.config, granular_rt.sweep; "
        "heavy = [m for m in ('numba', 'xarray', 'netCDF4', 'granular_rt.fluid') "
        "if m in sys.modules]; print(heavy)"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert r.stdout.strip() == "[]", r.stdout


def test_the_workflow_extra_installs_what_the_documented_commands_need():
    """`snakemake --report` (docs/workflow.md) needs pygments, which snakemake does not
    bring: the workflow extra does."""
    import tomllib
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    extra = tomllib.loads((root / "pyproject.toml").read_text())["project"][
        "optional-dependencies"
    ]["workflow"]
    names = {r.split(">")[0].split("<")[0].split("=")[0].strip() for r in extra}
    assert {"snakemake", "pygments"} <= names
    assert "--report" in (root / "docs" / "workflow.md").read_text()
