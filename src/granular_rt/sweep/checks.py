"""What a sweep config may hold, checked before any :class:`~.core.Sweep` exists: the run
settings a run's name carries (:data:`NAMED_SETTINGS`), the analysis keys a study's variant
may change, its ``set:`` blocks, its output folder and the whole numbers of its names."""

from __future__ import annotations

import os

from ..errors import SweepError

__all__ = ["NAMED_SETTINGS", "VARIANT_ANALYSIS_KEYS", "set_blocks", "check_output", "whole"]

# analysis keys a study's variant may change (they re-analyse the point's runs)
VARIANT_ANALYSIS_KEYS = ("band_d", "cell_d", "threshold", "k_window", "t_window")

#: the run settings that a run's name carries, and the part of the name that carries each:
#: they come from the name alone, and no ``set:`` may touch them
NAMED_SETTINGS = {
    "fluid.name": "fluid",
    "fluid.compressible": "fluid",
    "fluid.viscosity_mPa_s": "viscosity",
    "grains.diameter_um": "diameter",
    "run.seed": "seed",
}


def set_blocks(config: dict):
    """(key path, mapping) of every ``set:``-like block of a sweep config, whose keys
    become a run's ``--set`` options."""
    yield "set", config.get("set") or {}
    for group in ("air", "liquids"):
        section = config.get(group) or {}
        yield f"{group}.set", section.get("set") or {}
        by = "set_by_diameter" if group == "air" else "set_by_viscosity"
        for key, block in (section.get(by) or {}).items():
            yield f"{group}.{by}.{key}", block or {}
    study = config.get("studies") or {}
    yield "studies.set", study.get("set") or {}
    for variant, block in (study.get("variants") or {}).items():
        yield f"studies.variants.{variant}", block or {}


def check_output(out) -> None:
    """The output folder: a path that is not empty and not a filesystem root."""
    text = str(out).strip() if out is not None else ""
    if not text:
        raise SweepError("output: empty (give the sweep's folder, e.g. results/default)")
    full = os.path.abspath(text)
    if os.path.dirname(full) == full:
        raise SweepError(f"output: {out!r} is a filesystem root (give a folder of its own)")


def whole(value: float, key: str, unit: str, scale: float = 1.0) -> int:
    """``value * scale`` as the whole number a run name carries, or a one-line refusal."""
    scaled = float(value) * scale
    whole = round(scaled)
    if abs(scaled - whole) > 1e-9 * max(1.0, abs(scaled)) or whole <= 0:
        raise SweepError(
            f"{key}: {value:g} cannot be carried by a run's name, which holds a whole, "
            f"positive number of {unit}"
        )
    return int(whole)
