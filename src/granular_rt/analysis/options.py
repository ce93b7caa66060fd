"""The analysis's options: each with its default, unit, range and meaning, one home for the
library's defaults (:data:`OPTIONS`), the ``grt`` flags' defaults and help, the workflow
schema's ``analysis`` section (:func:`schema_properties`, which a test holds the schema to)
and ``docs/config.md`` (:func:`reference_markdown`).

    python -m granular_rt.analysis.options     # the schema's entries, as YAML
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field

__all__ = ["AnalysisOptions", "OPTIONS", "option", "schema_properties", "reference_markdown"]


def option(
    default,
    unit: str,
    doc: str,
    *,
    flag: str | None = None,
    workflow: bool = False,
    gt=None,
    ge=None,
    lt=None,
    le=None,
    pair: bool = False,
):
    """A field of :class:`AnalysisOptions`: its unit, its meaning, the ``grt`` flag that
    sets it (None: a library option only), whether a sweep's ``analysis:`` section sets it
    (``workflow``), its bounds, and ``pair``: a [lo, hi] window (null: none)."""
    meta = dict(unit=unit, doc=doc, flag=flag, workflow=workflow, pair=pair)
    meta |= dict(gt=gt, ge=ge, lt=lt, le=le)
    return field(default=default, metadata=meta)


@dataclass(frozen=True)
class AnalysisOptions:
    """The analysis's options (lengths in grain diameters d, times in s)."""

    band_d: float = option(
        10.0,
        "d",
        "band height under the detachment front whose row means are the profile",
        flag="--band",
        workflow=True,
        gt=0,
    )
    threshold: float = option(
        0.5,
        "1",
        "the front: where the row mean first falls below this fraction of the pack's "
        "solid fraction",
        flag="--threshold",
        workflow=True,
        gt=0,
        lt=1,
    )
    cell_d: float | None = option(
        None,
        "d",
        "analysis cell, a multiple of the runs' output.analysis_cell (block means); "
        "null: the runs' own",
        flag="--cell",
        workflow=True,
        gt=0,
    )
    k_window: tuple | None = option(
        None,
        "1",
        "zeta fit window in d k ([lo, hi]; null: automatic)",
        flag="--k-window",
        workflow=True,
        gt=0,
        pair=True,
    )
    t_window: tuple | None = option(
        None,
        "s",
        "times the scaling fit uses ([lo, hi]; null: all), inside each run's living front "
        "(from its band's filling to its front's end)",
        flag="--t-window",
        workflow=True,
        ge=0,
        pair=True,
    )
    n_boot: int = option(
        100,
        "1",
        "bootstrap resamples of the replicates for the statistical errors (100 give "
        "errors to ~7 %)",
        flag="--n-boot",
        workflow=True,
        ge=0,
        le=10_000,
    )
    band_fill: float = option(
        0.75,
        "1",
        "a run's front is alive once its band holds this fraction of its median solid "
        "fraction up to the front's end",
        gt=0,
        le=1,
    )
    front_fall: float = option(
        5.0,
        "d",
        "a front this far below its highest rise (at two records in a row) has ended: "
        "the pack sliding down as a plug",
        flag="--fall",
        gt=0,
    )
    front_jump: float = option(
        25.0,
        "d",
        "a front jumping this far up in one record has ended: the pack broken through",
        flag="--jump",
        gt=0,
    )
    front_skin: float = option(
        2.0,
        "d",
        "dense rows thinner than this at the top of the pack, over a dilute row, are not "
        "the pack: the ragged top of a pack sunk from the lid is not its front",
        gt=0,
    )
    top_band: float = option(
        20.0,
        "d",
        "the pack's top rows whose emptying (below half its solid fraction) ends its "
        "hanging from the lid",
        gt=0,
    )
    window_below: float = option(
        25.0, "d", "rows a reduced field keeps under the front", flag="--below", gt=0
    )
    window_above: float = option(
        5.0, "d", "rows a reduced field keeps over the front", flag="--above", gt=0
    )

    @classmethod
    def fields(cls) -> tuple[dataclasses.Field, ...]:
        return dataclasses.fields(cls)

    @classmethod
    def meta(cls, name: str) -> dict:
        """An option's unit, doc, flag, bounds (:func:`option`)."""
        return {f.name: f.metadata for f in cls.fields()}[name]

    @classmethod
    def help(cls, name: str) -> str:
        """The ``grt`` flag's help: the option's meaning and unit."""
        m = cls.meta(name)
        unit = "" if m["unit"] == "1" else f" [{m['unit']}]"
        return m["doc"] + unit


#: the defaults
OPTIONS = AnalysisOptions()


def _bounds(m: dict) -> dict:
    keys = {"gt": "exclusiveMinimum", "ge": "minimum", "lt": "exclusiveMaximum", "le": "maximum"}
    return {keys[k]: m[k] for k in keys if m[k] is not None}


def schema_properties() -> dict:
    """The workflow schema's entries of the options a sweep's ``analysis:`` sets (JSON
    schema, as ``workflow/schemas/config.schema.yaml`` holds them)."""
    out = {}
    for f in AnalysisOptions.fields():
        m = f.metadata
        if not m["workflow"]:
            continue
        kind = "integer" if f.type in ("int", int) else "number"
        doc = AnalysisOptions.help(f.name)
        if m["pair"]:
            pair = {"type": "array", "items": {"type": kind, **_bounds(m)}}
            out[f.name] = {
                "description": doc,
                "oneOf": [{"type": "null"}, {**pair, "minItems": 2, "maxItems": 2}],
            }
        elif f.default is None:
            out[f.name] = {
                "description": doc,
                "oneOf": [{"type": "null"}, {"type": kind, **_bounds(m)}],
            }
        else:
            out[f.name] = {"description": doc, "type": kind, **_bounds(m), "default": f.default}
    return out


def _range_text(m: dict) -> str:
    words = {"gt": ">", "ge": ">=", "lt": "<", "le": "<="}
    parts = [f"{words[k]} {m[k]:g}" for k in words if m[k] is not None]
    return " and ".join(parts)


def reference_markdown() -> str:
    """docs/config.md's table of the analysis's options."""
    lines = [
        "## The analysis's options",
        "",
        "The analysis's defaults (`granular_rt.analysis.options`): the `grt` flags that set",
        "them, and the keys of a sweep's `analysis:` section (`config/config.yaml`), which",
        "the workflow's schema checks; windows are [lo, hi] or null.",
        "",
        "| option | default | unit | allowed | flag | sweep | meaning |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for f in AnalysisOptions.fields():
        m = f.metadata
        default = "null" if f.default is None else f"{f.default:g}"
        sweep = f"`analysis.{f.name}`" if m["workflow"] else ""
        flag = f"`{m['flag']}`" if m["flag"] else ""
        unit = "" if m["unit"] == "1" else m["unit"]
        lines.append(
            f"| `{f.name}` | {default} | {unit} | {_range_text(m)} | {flag} | {sweep} | "
            f"{m['doc']} |"
        )
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    import yaml

    print(yaml.safe_dump(json.loads(json.dumps(schema_properties())), sort_keys=False))
