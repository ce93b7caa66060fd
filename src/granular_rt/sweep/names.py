"""The names of a sweep's runs and points, their grammar, and the config's null keys."""

from __future__ import annotations

import re
from dataclasses import dataclass

from ..errors import SweepError

__all__ = ["RunName", "upas", "drop_nulls", "tag", "RUN_PATTERN", "POINT_PATTERN"]

# the grammar of the names (the workflow's wildcard constraints are these patterns)
POINT_PATTERN = r"(?:study~[A-Za-z0-9]+_)?fluid~[a-z]+_viscosity~\d+_diameter~\d+"
RUN_PATTERN = POINT_PATTERN + r"_seed~\d+"
_NAME = re.compile(
    r"(?:study~(?P<study>[A-Za-z0-9]+)_)?fluid~(?P<fluid>[a-z]+)"
    r"_viscosity~(?P<viscosity>\d+)_diameter~(?P<diameter>\d+)"
    r"(?:_seed~(?P<seed>\d+))?"
)


def upas(mpa_s) -> int:
    """A viscosity in mPa s as the integer uPa s of the run and group names."""
    return int(round(float(mpa_s) * 1000))


@dataclass(frozen=True)
class RunName:
    """The parts of a run's (or, without its seed, a point's) name."""

    fluid: str  # air | liquid
    viscosity: int  # [uPa s]
    diameter: int  # [um]
    seed: int | None = None
    study: str | None = None  # the variant of a study

    @classmethod
    def parse(cls, name: str) -> RunName:
        m = _NAME.fullmatch(name)
        if m is None:
            raise SweepError(
                f"{name!r} is not a run or point name (fluid~F_viscosity~MU_diameter~D[_seed~S])"
            )
        seed = m["seed"]
        return cls(
            m["fluid"],
            int(m["viscosity"]),
            int(m["diameter"]),
            None if seed is None else int(seed),
            m["study"],
        )

    @property
    def point(self) -> str:
        return str(RunName(self.fluid, self.viscosity, self.diameter, None, self.study))

    @property
    def unprefixed(self) -> str:
        """The name without the study's prefix."""
        return str(RunName(self.fluid, self.viscosity, self.diameter, self.seed))

    def __str__(self) -> str:
        name = f"fluid~{self.fluid}_viscosity~{self.viscosity}_diameter~{self.diameter}"
        if self.seed is not None:
            name += f"_seed~{self.seed}"
        return name if self.study is None else f"study~{self.study}_{name}"


# keys that a later config file may set to null to leave an earlier file's value out
NULLABLE = (
    ("studies",),
    ("stages",),
    ("companion",),
    ("air", "subgroups"),
    ("liquids", "t_window_by_viscosity"),
    ("liquids", "set_by_viscosity"),
    ("analysis", "window_scan"),
    ("analysis", "window_scan", "by_group"),
)


def drop_nulls(config: dict) -> None:
    """``studies: null``, ``air: {subgroups: null}`` and the other keys of ``NULLABLE`` set
    to null in a later config file leave an earlier file's value out (before the schema is
    checked): a second file analyses part of a sweep."""
    for path in NULLABLE:
        parent = config
        for key in path[:-1]:
            parent = parent.get(key) if isinstance(parent, dict) else None
        if isinstance(parent, dict) and path[-1] in parent and parent[path[-1]] is None:
            del parent[path[-1]]


def tag(value) -> str:
    """A number as part of a name: 0.5 -> 0p5."""
    return f"{float(value):g}".replace(".", "p").replace("-", "m")
