"""Units of an analysis input, read from each variable's ``units`` attribute: converted to
the SI unit the analysis works in where the conversion is a plain factor (mm, ms, %),
refused in one line otherwise (``docs/analysis.md``, "Units").

:func:`in_si` is applied to every file the analysis commands open
(:func:`granular_rt.io.open_input`); a library user holding a dataset calls it too.
"""

from __future__ import annotations

import xarray as xr

from .errors import AnalysisError

__all__ = ["in_si", "CANONICAL", "EXPECTED"]

_MICRO = ("um", "µm", "μm", "micron", "microns", "micrometre", "micrometer")
#: a unit -> (the SI unit it converts to, the factor)
CANONICAL: dict[str, tuple[str, float]] = {
    **{u: ("m", 1.0) for u in ("m", "metre", "meter", "metres", "meters")},
    **{u: ("m", 1e-3) for u in ("mm", "millimetre", "millimeter", "millimetres", "millimeters")},
    **{u: ("m", 1e-2) for u in ("cm", "centimetre", "centimeter")},
    **{u: ("m", 1e-6) for u in _MICRO},
    **{u: ("s", 1.0) for u in ("s", "second", "seconds", "sec")},
    **{u: ("s", 1e-3) for u in ("ms", "millisecond", "milliseconds")},
    **{u: ("s", 1e-6) for u in ("us", "µs", "μs", "microsecond", "microseconds")},
    **{u: ("1", 1.0) for u in ("1", "", "-", "fraction")},
    **{u: ("1", 1e-2) for u in ("%", "percent")},
    **{u: ("rad/m", 1.0) for u in ("rad/m", "rad m-1", "rad m^-1")},
    **{u: ("rad/m", 1e3) for u in ("rad/mm", "rad mm-1", "rad mm^-1")},
    **{u: ("Pa", 1.0) for u in ("Pa", "pascal")},
    "hPa": ("Pa", 1e2),
    "mbar": ("Pa", 1e2),
    "kPa": ("Pa", 1e3),
    "bar": ("Pa", 1e5),
    **{u: ("m/s", 1.0) for u in ("m/s", "m s-1", "m s^-1")},
    **{u: ("m/s", 1e-3) for u in ("mm/s", "mm s-1")},
    **{u: ("kg/m", 1.0) for u in ("kg/m", "kg m-1")},
    **{u: ("J m-1", 1.0) for u in ("J m-1", "J/m")},
}
#: a variable the analysis reads -> the SI unit it must convert to
EXPECTED = {
    **dict.fromkeys(("x", "y", "x_p", "y_p", "front_height", "front"), "m"),
    "time": "s",
    **dict.fromkeys(
        (
            "solid_fraction",
            "mean_solid_fraction",
            "solid_fraction_near_front",
            "density_profile",
            "max_overlap",
            "peak_overlap",
        ),
        "1",
    ),
    "k": "rad/m",
    "pressure": "Pa",
}


def _convert(ds: xr.Dataset, name: str, factor: float, unit: str) -> xr.Dataset:
    var = ds[name]
    attrs = {**var.attrs, "units": unit}
    values = var.values.astype(float) * factor if factor != 1.0 else var.values
    if name in ds.coords:
        ds = ds.assign_coords({name: (var.dims, values, attrs)})
        bounds = var.attrs.get("bounds")
        if factor != 1.0 and bounds in ds:
            ds[bounds] = ds[bounds] * factor
    else:
        ds[name] = (var.dims, values, attrs)
    return ds


def in_si(ds: xr.Dataset, source: str = "the dataset", *, require: bool = True) -> xr.Dataset:
    """``ds`` with every variable and coordinate that has a ``units`` attribute in SI
    (:data:`CANONICAL`; a unit it does not name is refused). ``require``: the variables of
    :data:`EXPECTED` must say their units (a file's must; a dataset built in memory may
    leave them out)."""
    ds = ds.copy()
    for name in [*ds.coords, *ds.data_vars]:
        var = ds[name]
        expected = EXPECTED.get(str(name))
        if "units" not in var.attrs:
            if require and expected is not None and var.dtype.kind in "fiu":
                raise AnalysisError(
                    f"{source}: {name} has no units attribute ({expected!r} expected)"
                )
            continue
        unit = " ".join(str(var.attrs["units"]).split())
        if unit not in CANONICAL:
            raise AnalysisError(
                f"{source}: {name} in units {unit!r}, which the analysis does not convert"
                + (f" (give it in {expected!r})" if expected else "")
            )
        si, factor = CANONICAL[unit]
        if expected is not None and si != expected:
            raise AnalysisError(
                f"{source}: {name} in units {unit!r}; it must be in {expected!r} or a "
                "multiple of it"
            )
        if factor != 1.0 or unit != si:
            ds = _convert(ds, str(name), factor, si)
    return ds
