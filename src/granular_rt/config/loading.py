"""Reading, checking and writing run configurations: YAML (strict: no duplicate keys, no
aliases beyond a bound), ``section.key=value`` overrides, every value checked against its
field (:mod:`.sections`), the derived consistency checks, and the YAML / JSON / text forms
of a config."""

from __future__ import annotations

import dataclasses
import difflib
import json
import math
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import yaml

from ..analysis.options import reference_markdown as analysis_reference
from ..errors import ConfigError
from ..inputfile import check_input_file
from .sections import Config

__all__ = [
    "load_config",
    "parse_yaml",
    "config_to_dict",
    "config_yaml",
    "config_json",
    "describe_config",
    "reference_markdown",
]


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
    if cfg.plates.gap_flow and cfg.fluid.porosity_mapping == "hele_shaw" and cfg.plates.gap_d >= 2:
        raise ConfigError(
            f"plates.gap_d = {cfg.plates.gap_d:g}: the hele_shaw porosity mapping is a "
            "monolayer, which a gap of 2 d or more does not hold (use "
            "fluid.porosity_mapping = equivalent_3d, or gap_d < 2)"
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
            raise ConfigError(f"override {item!r}: must look like section.key=value")
        path, text = item.split("=", 1)
        parts = path.strip().split(".")
        if len(parts) != 2 or not all(parts):
            raise ConfigError(
                f"override {item!r}: the key must be section.key, e.g. grains.diameter_um=80"
            )
        section, key = parts
        try:
            value = parse_yaml(text)
        except yaml.YAMLError as exc:
            raise ConfigError(f"override {_short(item)}: value is not valid YAML ({exc})") from None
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


#: the largest config file read [bytes] (a run's config.yaml is ~3 kB)
CONFIG_MAX_BYTES = 1 << 20


def _read_yaml(path: Path) -> Mapping:
    """A config file's top-level mapping; unreadable, binary or empty files and bad YAML
    (duplicate keys, aliases) are ConfigErrors."""
    check_input_file(path, "a YAML config", CONFIG_MAX_BYTES, ConfigError)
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


def reference_markdown() -> str:
    """The configuration reference (docs/config.md): every section's keys with their default,
    unit, allowed values and doc, from the dataclasses themselves."""
    cfg = Config()
    lines = [
        "# Configuration reference",
        "",
        "Every key of a run's `CONFIG.yaml` (`grt simulate CONFIG.yaml`, `--set",
        "section.key=value`), made from the configuration's own fields",
        "(`granular_rt/config/sections.py`) by `python -m granular_rt.config > docs/config.md`;",
        "a test keeps it current. Defaults are in the key's unit; unknown keys and values out",
        "of range are refused naming the key. Last, the analysis's options.",
    ]
    for sec in dataclasses.fields(cfg):
        obj = getattr(cfg, sec.name)
        doc = (type(obj).__doc__ or "").strip().split("\n")[0]
        header = "| key | default | unit | allowed | meaning |\n| --- | --- | --- | --- | --- |"
        lines += ["", f"## `{sec.name}`", "", doc, "", header]
        for f in dataclasses.fields(obj):
            m = f.metadata
            v = getattr(obj, f.name)
            if isinstance(v, float):
                v = f"{_to_yaml_units(v, m['scale']):.6g}"
            elif v is None:
                v = "null"
            elif isinstance(v, bool):
                v = str(v).lower()
            allowed = (
                " or ".join(f"`{c}`" for c in m["choices"]) if m["choices"] else _range_text(m)
            )
            if m["optional"]:
                allowed = f"{allowed}, or null" if allowed else "null allowed"
            unit = "" if m["unit"] in ("-", "1") else m["unit"]
            lines.append(f"| `{_yaml_key(f)}` | {v} | {unit} | {allowed} | {m['doc']} |")
    return "\n".join(lines) + "\n\n" + analysis_reference()
