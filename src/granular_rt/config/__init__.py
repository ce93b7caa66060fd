"""Run configuration: frozen dataclasses in SI units, loaded from YAML and validated.

Every field carries its unit, a one-line description, the YAML key it is read from (which may
name a non-SI unit, e.g. ``diameter_um``, converted once here) and its allowed range. Unknown
keys, wrong types and out-of-range values raise :class:`ConfigError` with a message naming the
key, the value and what is allowed; a typo never falls back to a default.

>>> cfg = load_config({"grains": {"diameter_um": 80}})
>>> round(cfg.grains.diameter, 12)
8e-05
"""

from ..errors import ConfigError
from .choices import FORCE_MEASURES, PREDICTORS
from .loading import (
    config_json,
    config_to_dict,
    config_yaml,
    describe_config,
    load_config,
    parse_yaml,
    reference_markdown,
)
from .sections import (
    AIR,
    Config,
    Contact,
    Domain,
    Fluid,
    Grains,
    Numerics,
    Output,
    Packing,
    Run,
    param,
)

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
    "AIR",
    "PREDICTORS",
    "FORCE_MEASURES",
    "param",
    "load_config",
    "parse_yaml",
    "config_to_dict",
    "config_yaml",
    "config_json",
    "describe_config",
    "reference_markdown",
]
