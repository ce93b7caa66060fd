"""Run configuration: frozen dataclasses in SI units, loaded from YAML and validated.

Every field carries its unit, a one-line description, the YAML key it is read from (which may
name a non-SI unit, e.g. ``diameter_um``, converted once here) and its allowed range. Unknown
keys, wrong types and out-of-range values raise :class:`ConfigError` with a message naming the
key, the value and what is allowed; a typo never falls back to a default.

>>> cfg = load_config({"grains": {"diameter_um": 80}})
>>> cfg.grains.diameter
8e-05
"""

from __future__ import annotations

import dataclasses
import difflib
import json
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from .errors import ConfigError
from .fluid.closures import CLOSURES, MAPPINGS

__all__ = [
    "ConfigError",
    "Grains",
    "Fluid",
    "Domain",
    "Contact",
    "Numerics",
    "Packing",
    "Output",
    "Run",
    "Config",
    "load_config",
    "config_to_dict",
    "describe_config",
]


def param(
    default,
    unit: str,
    doc: str,
    *,
    key: str | None = None,
    scale: float = 1.0,
    gt=None,
    ge=None,
    lt=None,
    le=None,
    choices=None,
    optional: bool = False,
):
    """A dataclass field with its unit, doc, YAML key, SI scale factor and allowed range.

    The default and the bounds are given in the units of the YAML key (e.g. um for
    ``diameter_um``); the field holds the SI value.
    """
    meta = dict(
        unit=unit,
        doc=doc,
        key=key,
        scale=scale,
        gt=gt,
        ge=ge,
        lt=lt,
        le=le,
        choices=choices,
        optional=optional,
    )
    if isinstance(default, float):
        default = default * scale
    return field(default=default, metadata=meta)


# how the seepage force is carried between two pressure solves (granular_rt.coupling)
PREDICTORS = ("hold", "trend")
# air at 20 C and 1 atm: the default fluid, and the air of the workflow's sweeps
AIR = {"name": "air", "density": 1.2, "viscosity_mPa_s": 0.018, "compressible": True}


@dataclass(frozen=True)
class Grains:
    """The grains: 2D disks carrying the mass and volume of spheres."""

    diameter: float = param(
        140.0, "um", "mean grain diameter d", key="diameter_um", scale=1e-6, gt=0.0, le=1e5
    )
    density: float = param(1050.0, "kg/m3", "grain material density rho_g", gt=0.0, le=3e4)
    polydispersity: float = param(
        0.1,
        "1",
        "half-width p of the uniform diameter distribution [d(1-p), d(1+p)]",
        ge=0.0,
        lt=0.5,
    )


@dataclass(frozen=True)
class Fluid:
    """The interstitial fluid (its flow is solved by granular_rt.fluid)."""

    name: str = param(AIR["name"], "-", "label written into output files")
    density: float = param(
        AIR["density"], "kg/m3", "fluid density rho_f (buoyancy)", gt=0.0, le=3e4
    )
    viscosity: float = param(
        AIR["viscosity_mPa_s"],
        "mPa s",
        "dynamic viscosity mu",
        key="viscosity_mPa_s",
        scale=1e-3,
        gt=0.0,
        le=1e6,
    )
    compressible: bool = param(
        AIR["compressible"], "-", "ideal gas (true) or incompressible liquid (false)"
    )
    porosity_mapping: str = param(
        "equivalent_3d",
        "-",
        "2D -> 3D solid fraction rule: "
        "equivalent_3d (s3 = 0.8574 s2^1.5) or hele_shaw "
        "(s3 = 2 s2 / 3)",
        choices=tuple(MAPPINGS),
    )
    permeability_closure: str = param(
        "carman_kozeny_stokes",
        "-",
        "permeability: "
        "carman_kozeny_stokes (Carman-Kozeny, Stokes drag when "
        "dilute) or carman_kozeny",
        choices=tuple(CLOSURES),
    )
    porosity_max: float = param(
        0.99, "1", "porosity cap Phi_max of the pressure equation", gt=0.5, lt=1.0
    )
    pressure_initial: float = param(
        101325.0, "Pa", "initial absolute gas pressure P0 (compressible only)", gt=0.0, le=1e9
    )


@dataclass(frozen=True)
class Domain:
    """The closed cell, lengths in mean grain diameters."""

    width_d: float = param(400.0, "d", "cell width W", ge=4.0, le=1e5)
    height_d: float = param(490.0, "d", "cell height H", ge=4.0, le=1e5)
    pack_height_d: float = param(250.0, "d", "height of the settled pack h_p", gt=0.0, le=1e5)
    periodic_x: bool = param(False, "-", "periodic boundaries in x instead of side walls")


@dataclass(frozen=True)
class Contact:
    """Linear spring-dashpot contacts with a Cundall-Strack tangential spring."""

    restitution: float = param(
        0.5, "1", "normal restitution coefficient e (grain-grain)", gt=0.0, le=1.0
    )
    friction: float = param(
        0.5, "1", "Coulomb friction coefficient mu_c (grain-grain)", ge=0.0, le=10.0
    )
    wall_restitution: float | None = param(
        None,
        "1",
        "grain-wall restitution (null: same as grain-grain)",
        gt=0.0,
        le=1.0,
        optional=True,
    )
    wall_friction: float | None = param(
        None, "1", "grain-wall friction (null: same as grain-grain)", ge=0.0, le=10.0, optional=True
    )
    normal_stiffness: float | None = param(
        None,
        "N/m",
        "normal stiffness k_n (null: derived from overlap_target)",
        gt=0.0,
        le=1e12,
        optional=True,
    )
    overlap_target: float = param(
        0.005,
        "d",
        "target maximal overlap under the pack's weight, used to derive k_n",
        gt=0.0,
        le=0.05,
    )
    impact_overlap: float = param(
        0.02,
        "d",
        "target maximal overlap of a grain hitting the "
        "floor at impact_speed, also used to derive k_n (the "
        "stiffer of the two wins)",
        gt=0.0,
        le=0.05,
    )
    impact_speed: float | None = param(
        None,
        "m/s",
        "impact speed for impact_overlap (null: "
        "free fall across the clear gap, sqrt(2 g (H - h_p)))",
        ge=0.0,
        le=1e3,
        optional=True,
    )
    tangential_stiffness_ratio: float = param(
        2.0 / 7.0, "1", "k_t / k_n (2/7 matches the normal and tangential periods)", gt=0.0, le=1.0
    )


@dataclass(frozen=True)
class Numerics:
    """Time stepping, neighbour search and the run's guards."""

    dt: float | None = param(
        None, "s", "DEM time step (null: t_c / steps_per_contact)", gt=0.0, le=1.0, optional=True
    )
    steps_per_contact: int = param(
        20, "1", "time steps per contact duration t_c when dt is derived", ge=20, le=10000
    )
    skin: float = param(0.3, "d", "Verlet-list skin", gt=0.0, le=2.0)
    max_overlap: float = param(0.05, "d", "guard: stop if any overlap exceeds this", gt=0.0, le=0.5)
    max_steps: int = param(
        10**9,
        "1",
        "a run of more DEM steps (t_end / dt) is refused as a "
        "likely mistake (the paper's costliest runs take 8e5; raise it to "
        "run longer)",
        ge=1,
        le=10**15,
    )
    pressure_cell: float = param(2.0, "d", "pressure-grid cell size Delta", ge=1.0, le=100.0)
    coupling_interval: int | None = param(
        None,
        "1",
        "DEM steps per fluid solve (null: chosen from the grains' speed and drag time)",
        ge=1,
        le=100000,
        optional=True,
    )
    coupling_max_travel: float = param(
        0.05,
        "d",
        "automatic coupling interval: largest grain travel between fluid solves",
        gt=0.0,
        le=0.5,
    )
    coupling_max_force_change: float | None = param(
        None,
        "1",
        "automatic coupling interval: largest change of the seepage force between "
        "fluid solves (with the trend predictor: departure from its trend), in units of the "
        "grains' buoyant weight (null: 0.03 in a gas, 0.003 in a liquid with the trend; "
        "0.01 and 0.003 holding the force; docs/fluid.md)",
        gt=0.0,
        le=1.0,
        optional=True,
    )
    coupling_predictor: str = param(
        "trend",
        "-",
        "seepage force between fluid solves: 'hold' it, or follow its 'trend' "
        "(per-grain rate over the last interval; docs/fluid.md)",
        choices=PREDICTORS,
    )
    pressure_tolerance: float = param(
        1e-8, "1", "relative residual of each pressure solve", gt=0.0, le=1e-3
    )
    threads: int | None = param(
        None,
        "1",
        "numba threads (null: all cores); results are reproducible for a fixed thread count",
        ge=1,
        le=1024,
        optional=True,
    )


@dataclass(frozen=True)
class Packing:
    """Preparation of the initial pack (DESIGN section 4)."""

    settle_tolerance: float = param(
        1e-6,
        "1",
        "settling ends when the kinetic energy per grain falls below this times m g d",
        gt=0.0,
        le=1.0,
    )
    settle_max_time: float = param(
        0.2, "s", "settling gives up (with an error) after this simulated time", gt=0.0, le=100.0
    )
    settle_damping: float = param(
        1.0,
        "1",
        "background damping during settling, as a "
        "fraction of the critical damping of the pack's slowest "
        "compression mode",
        ge=0.0,
        le=5.0,
    )


@dataclass(frozen=True)
class Output:
    """What a run writes, and how often (DESIGN section 5)."""

    field_interval: float = param(
        0.005, "s", "simulated time between records of fields.nc", gt=0.0, le=1e4
    )
    analysis_cell: float = param(
        1.0, "d", "cell of the solid-fraction grid of fields.nc", ge=0.25, le=100.0
    )
    grains_interval: float | None = param(
        None,
        "s",
        "simulated time between grain snapshots in grains.nc (null: no grains.nc)",
        gt=0.0,
        le=1e4,
        optional=True,
    )
    checkpoint_interval: float = param(
        300.0, "s", "wall time between checkpoints (and one at the end)", gt=0.0, le=1e6
    )


@dataclass(frozen=True)
class Run:
    """What to run and for how long."""

    seed: int = param(
        0, "1", "random seed: fixes the pack, seeds are replicates", ge=0, le=2**63 - 1
    )
    t_end: float = param(0.25, "s", "simulated time after release", gt=0.0, le=1e4)
    gravity: float = param(9.81, "m/s2", "gravitational acceleration g", gt=0.0, le=1e4)


@dataclass(frozen=True)
class Config:
    """The full run configuration (SI units inside)."""

    grains: Grains = field(default_factory=Grains)
    fluid: Fluid = field(default_factory=Fluid)
    domain: Domain = field(default_factory=Domain)
    contact: Contact = field(default_factory=Contact)
    numerics: Numerics = field(default_factory=Numerics)
    packing: Packing = field(default_factory=Packing)
    output: Output = field(default_factory=Output)
    run: Run = field(default_factory=Run)


# ---------------------------------------------------------------------------------------------
# loading and validation


def _yaml_key(f: dataclasses.Field) -> str:
    return f.metadata.get("key") or f.name


# a field's annotation (a string: `from __future__ import annotations`), without "| None"
_VALUE_TYPES = {
    "float": (float, "a number"),
    "int": (int, "an integer"),
    "bool": (bool, "true or false"),
    "str": (str, "a string"),
}


def _value_type(f: dataclasses.Field) -> tuple[type, str]:
    """A field's value type and how a message names it."""
    name = f.type if isinstance(f.type, str) else f.type.__name__
    return _VALUE_TYPES[name.removesuffix(" | None")]


def _range_text(m: Mapping) -> str:
    parts = []
    if m["gt"] is not None:
        parts.append(f"> {m['gt']:g}")
    if m["ge"] is not None:
        parts.append(f">= {m['ge']:g}")
    if m["lt"] is not None:
        parts.append(f"< {m['lt']:g}")
    if m["le"] is not None:
        parts.append(f"<= {m['le']:g}")
    return " and ".join(parts)


def _check_value(where: str, f: dataclasses.Field, value: Any):
    """Validate one YAML value for field ``f`` and return it converted to SI."""
    m = f.metadata
    unit = "" if m["unit"] in ("-", "1") else f" [{m['unit']}]"
    if value is None:
        if m["optional"]:
            return None
        raise ConfigError(f"{where} = null: a value is required{unit}")
    t, tname = _value_type(f)
    if t is float and isinstance(value, str):
        # YAML 1.1 reads 1e-6 (no dot) as a string; a number is what anyone means by it
        try:
            value = float(value)
        except ValueError:
            pass
    ok = (
        (t is bool and isinstance(value, bool))
        or (t is int and isinstance(value, int) and not isinstance(value, bool))
        or (t is float and isinstance(value, (int, float)) and not isinstance(value, bool))
        or (t is str and isinstance(value, str))
    )
    if not ok:
        raise ConfigError(f"{where} = {_short(value)}: must be {tname}{unit}")
    if t is float and not math.isfinite(value):
        raise ConfigError(f"{where} = {_short(value)}: must be a finite number{unit}")
    if m["choices"] is not None and value not in m["choices"]:
        raise ConfigError(f"{where} = {_short(value)}: must be one of {list(m['choices'])}")
    if t in (int, float):
        bad = (
            (m["gt"] is not None and not value > m["gt"])
            or (m["ge"] is not None and not value >= m["ge"])
            or (m["lt"] is not None and not value < m["lt"])
            or (m["le"] is not None and not value <= m["le"])
        )
        if bad:
            raise ConfigError(f"{where} = {_short(value)}: must be {_range_text(m)}{unit}")
    if t is float:
        return float(value) * m["scale"]
    return value


def _build_section(cls, name: str, data: Any):
    if data is None:
        data = {}
    if not isinstance(data, Mapping):
        raise ConfigError(f"{name}: must be a mapping of keys to values, got {_short(data)}")
    by_key = {_yaml_key(f): f for f in dataclasses.fields(cls)}
    kwargs = {}
    for key, value in data.items():
        if key not in by_key:
            hint = difflib.get_close_matches(str(key), by_key, n=1)
            hint_text = f" (did you mean '{hint[0]}'?)" if hint else ""
            raise ConfigError(
                f"{name}.{key}: unknown key{hint_text}; allowed keys: {', '.join(sorted(by_key))}"
            )
        f = by_key[key]
        kwargs[f.name] = _check_value(f"{name}.{key}", f, value)
    return cls(**kwargs)


def _check_consistency(cfg: Config) -> None:
    """Checks that involve several keys."""
    if cfg.domain.pack_height_d >= cfg.domain.height_d:
        raise ConfigError(
            f"domain.pack_height_d = {cfg.domain.pack_height_d:g}: must be < "
            f"domain.height_d = {cfg.domain.height_d:g} (the pack must leave "
            "clear fluid below it)"
        )
    if cfg.fluid.density >= cfg.grains.density:
        raise ConfigError(
            f"fluid.density = {cfg.fluid.density:g}: must be < grains.density = "
            f"{cfg.grains.density:g} kg/m3 (grains must sink)"
        )
    n_x = cfg.domain.width_d / cfg.numerics.pressure_cell
    if cfg.domain.periodic_x and round(n_x) < 3:
        raise ConfigError(
            f"numerics.pressure_cell = {cfg.numerics.pressure_cell:g}: a periodic "
            f"cell {cfg.domain.width_d:g} d wide needs at least 3 pressure cells "
            f"across (pressure_cell <= {cfg.domain.width_d / 2.5:g} d)"
        )
    if cfg.numerics.pressure_cell > min(cfg.domain.width_d, cfg.domain.height_d):
        raise ConfigError(
            f"numerics.pressure_cell = {cfg.numerics.pressure_cell:g}: must not "
            f"exceed the cell's width and height ("
            f"{min(cfg.domain.width_d, cfg.domain.height_d):g} d)"
        )
    if cfg.output.analysis_cell > min(cfg.domain.width_d, cfg.domain.height_d):
        raise ConfigError(
            f"output.analysis_cell = {cfg.output.analysis_cell:g}: must not "
            f"exceed the cell's width and height ("
            f"{min(cfg.domain.width_d, cfg.domain.height_d):g} d)"
        )
    d_max = 1.0 + cfg.grains.polydispersity
    if cfg.domain.width_d < 2 * d_max:
        raise ConfigError(
            f"domain.width_d = {cfg.domain.width_d:g}: must hold at least two of "
            f"the largest grains (>= {2 * d_max:g} d)"
        )


def _apply_overrides(data: dict, overrides: Iterable[str]) -> dict:
    """Apply ``section.key=value`` strings (values parsed as YAML) to a nested dict."""
    data = {k: dict(v) if isinstance(v, Mapping) else v for k, v in data.items()}
    for item in overrides:
        if "=" not in item:
            raise ConfigError(f"--set {item!r}: must look like section.key=value")
        path, text = item.split("=", 1)
        parts = path.strip().split(".")
        if len(parts) != 2 or not all(parts):
            raise ConfigError(
                f"--set {item!r}: the key must be section.key, e.g. grains.diameter_um=80"
            )
        section, key = parts
        try:
            value = parse_yaml(text)
        except yaml.YAMLError as exc:
            raise ConfigError(f"--set {_short(item)}: value is not valid YAML ({exc})") from None
        sec = data.setdefault(section, {})
        if not isinstance(sec, dict):
            raise ConfigError(f"{section}: must be a mapping, cannot set {key}")
        sec[key] = value
    return data


def _short(value, limit: int = 80) -> str:
    """repr(value), shortened to ``limit`` characters (a value in a message stays a line)."""
    import reprlib

    r = reprlib.Repr()
    r.maxstring = r.maxother = limit
    r.maxlist = r.maxdict = r.maxtuple = r.maxset = 6
    r.maxlevel = 3
    text = r.repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


class _StrictLoader(yaml.SafeLoader):
    """YAML for configs: a key given twice in a mapping, and aliases (*name: a config needs
    none, and an alias bomb would expand to gigabytes), are errors."""

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            raise yaml.YAMLError(
                f"line {event.start_mark.line + 1}: an alias "
                f"(*{event.anchor}); a config has no aliases"
            )
        return super().compose_node(parent, index)

    def construct_mapping(self, node, deep=False):
        seen = {}
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            if key in seen:
                raise yaml.YAMLError(
                    f"line {key_node.start_mark.line + 1}: the key "
                    f"{_short(key)} is given twice (first on line "
                    f"{seen[key]})"
                )
            seen[key] = key_node.start_mark.line + 1
        return super().construct_mapping(node, deep)


def parse_yaml(text: str):
    """Parse config YAML strictly (:class:`_StrictLoader`)."""
    return yaml.load(text, Loader=_StrictLoader)  # noqa: S506 (a SafeLoader subclass)


def _read_yaml(path: Path) -> Mapping:
    """A config file's top-level mapping; unreadable, binary or empty files and bad YAML
    (duplicate keys, aliases) are ConfigErrors."""
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read config file ({exc.strerror})") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise ConfigError(f"{path}: not a UTF-8 text file (a YAML config is text)") from None
    if "\x00" in text:
        raise ConfigError(f"{path}: not a text file (it holds NUL bytes)")
    try:
        data = parse_yaml(text)
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: not valid YAML ({_short(str(exc), 300)})") from None
    if data is None:
        raise ConfigError(
            f"{path}: empty; a run's config sets at least its grains and "
            "domain (config/example.yaml is one)"
        )
    if not isinstance(data, Mapping):
        raise ConfigError(f"{path}: the top level must be a mapping of sections")
    return data


# Keys added after runs were made, with the behaviour those runs had: a run directory's
# config.yaml (a complete dump) written before a key existed resumes with its old value,
# not with the key's present default.
KEYS_ADDED_LATER = {("numerics", "coupling_predictor"): "hold"}


def load_run_config(path: str | Path) -> Config:
    """A run directory's stored config, keys added since it was written set to the
    behaviour it was run with (:data:`KEYS_ADDED_LATER`)."""
    data = {k: dict(v) if isinstance(v, Mapping) else v for k, v in _read_yaml(Path(path)).items()}
    for (section, key), old in KEYS_ADDED_LATER.items():
        if isinstance(data.get(section), dict) and key not in data[section]:
            data[section][key] = old
    return load_config(data)


def load_config(
    source: str | Path | Mapping | None = None, overrides: Iterable[str] = ()
) -> Config:
    """Load and validate a configuration.

    Parameters
    ----------
    source : path to a YAML file, a mapping with the same structure, or None (all defaults).
    overrides : ``section.key=value`` strings applied on top (values parsed as YAML).
    """
    if source is None:
        data: Any = {}
    elif isinstance(source, Mapping):
        data = dict(source)
    else:
        data = _read_yaml(Path(source))
    data = _apply_overrides(dict(data), overrides)
    sections = {f.name: f.default_factory for f in dataclasses.fields(Config)}
    for name in data:
        if name not in sections:
            hint = difflib.get_close_matches(str(name), sections, n=1)
            hint_text = f" (did you mean '{hint[0]}'?)" if hint else ""
            raise ConfigError(
                f"{name}: unknown section{hint_text}; allowed sections: {', '.join(sections)}"
            )
    cfg = Config(
        **{name: _build_section(cls, name, data.get(name)) for name, cls in sections.items()}
    )
    _check_consistency(cfg)
    return cfg


def _to_yaml_units(value: float, scale: float) -> float:
    """SI value in the key's units, as short as it can be while loading back exactly."""
    raw = value / scale
    for digits in (12, 15, 17):
        short = float(f"{raw:.{digits}g}")
        if short * scale == value:
            return short
    return raw


def config_to_dict(cfg: Config) -> dict:
    """The configuration as YAML-style keys and units (the inverse of :func:`load_config`)."""
    out = {}
    for sec in dataclasses.fields(cfg):
        obj = getattr(cfg, sec.name)
        d = {}
        for f in dataclasses.fields(obj):
            v = getattr(obj, f.name)
            if isinstance(v, float):
                v = _to_yaml_units(v, f.metadata["scale"])
            d[_yaml_key(f)] = v
        out[sec.name] = d
    return out


class _PlainDumper(yaml.SafeDumper):
    """Writes no aliases (the strict loader refuses them)."""

    def ignore_aliases(self, data):  # noqa: ARG002
        return True


def config_yaml(cfg: Config) -> str:
    """The configuration as the YAML of a run directory's config.yaml."""
    return yaml.dump(config_to_dict(cfg), Dumper=_PlainDumper, sort_keys=False)


def config_json(cfg: Config) -> str:
    """The effective configuration as a JSON string (written into output files)."""
    return json.dumps(config_to_dict(cfg), sort_keys=True)


def describe_config(cfg: Config) -> str:
    """A table of every key: value, unit and doc."""
    lines = []
    for sec in dataclasses.fields(cfg):
        obj = getattr(cfg, sec.name)
        lines.append(f"{sec.name}:")
        for f in dataclasses.fields(obj):
            v = getattr(obj, f.name)
            if isinstance(v, float):
                v = f"{_to_yaml_units(v, f.metadata['scale']):.6g}"
            unit = f.metadata["unit"]
            lines.append(f"  {_yaml_key(f):28s} {v!s:>12s}  [{unit}]  {f.metadata['doc']}")
    return "\n".join(lines)
