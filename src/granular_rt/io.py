"""Reading granular-rt's NetCDF files (docs/design.md, section 5): their attributes, whether
a run's file is complete, what a file holds (``grt info``), an input opened with its units
read (:func:`open_input`), and writing a dataset atomically. A run's record files are
written by :mod:`granular_rt.records`."""

from __future__ import annotations

import os
from pathlib import Path

import netCDF4

from .atomic import atomic_path
from .errors import FileError
from .inputfile import check_input_file

__all__ = [
    "FileError",
    "is_complete",
    "describe",
    "allow_concurrent_access",
    "read_attrs",
    "open_input",
    "write_atomic",
]


def allow_concurrent_access() -> None:
    """Switch HDF5's advisory file locks off in this process (HDF5 reads the variable at
    every file open): a reader (xarray, ncdump) holding fields.nc.part open must not stop a
    run from appending to it, nor a run stop a reader. Called by the grt command and by a
    Simulation; a program that only imports the library keeps its environment."""
    os.environ.setdefault("HDF5_USE_FILE_LOCKING", "FALSE")


def read_attrs(path: Path) -> dict:
    """A NetCDF file's global attributes; FileError if it is not a readable NetCDF file."""
    try:
        with netCDF4.Dataset(path, "r") as ds:
            return {k: ds.getncattr(k) for k in ds.ncattrs()}
    except OSError as exc:
        raise FileError(f"{path}: not a readable NetCDF file ({exc})") from None


def is_complete(path: Path) -> bool:
    """Whether ``path`` opens as NetCDF and is marked complete (a finished run's file)."""
    try:
        with netCDF4.Dataset(path, "r") as ds:
            return int(getattr(ds, "complete", 0)) == 1
    except (OSError, ValueError, TypeError):
        return False


#: the derived parameters ``grt info`` prints, with their units
_DERIVED_UNITS = {"normal_stiffness": "N/m", "contact_time": "s", "dem_time_step": "s"}


def describe(path: Path) -> str:
    """What a file holds, its provenance and whether it is complete (``grt info``)."""
    path = check_input_file(path, "a NetCDF file of granular-rt")
    try:
        ds = netCDF4.Dataset(path, "r")
    except OSError as exc:
        raise FileError(
            f"{path}: not a readable NetCDF file ({exc.strerror or exc}); it may "
            "be truncated or of another format"
        ) from None
    with ds:
        attrs = {k: ds.getncattr(k) for k in ds.ncattrs()}
        if "granular_rt_version" not in attrs:
            raise FileError(
                f"{path}: a NetCDF file, but not one written by granular-rt (no "
                "granular_rt_version attribute)"
            )
        lines = [f"{path}"]
        n_time = len(ds.dimensions["time"]) if "time" in ds.dimensions else 0
        state = (
            "complete"
            if int(attrs.get("complete", 1)) == 1
            else ("INCOMPLETE (a run still going, or interrupted: resume it with grt resume)")
        )
        lines.append(f"  state: {state}")
        if n_time and "time" in ds.variables:
            t = ds["time"][:]
            lines.append(f"  records: {n_time}, t = {float(t[0]):.6g} .. {float(t[-1]):.6g} s")
        lines.append(
            "  dimensions: " + ", ".join(f"{k} = {len(v)}" for k, v in ds.dimensions.items())
        )
        lines.append("  variables:")
        for name, var in ds.variables.items():
            units = getattr(var, "units", "")
            lines.append(
                f"    {name}({', '.join(var.dimensions)}) [{units}] {getattr(var, 'long_name', '')}"
            )
        lines.append("  provenance:")
        for key in (
            "run_id",
            "granular_rt_version",
            "created",
            "finished",
            "fluid",
            "viscosity",
            "compressible",
            "grain_diameter",
            "porosity_mapping",
            "permeability_closure",
            "seed",
            "coupling",
            "grid_pressure",
            "grid_analysis",
            "normal_stiffness",
            "contact_time",
            "dem_time_step",
        ):
            if key in attrs:
                value = attrs[key]
                if key in _DERIVED_UNITS:
                    value = f"{float(value):.4g} {_DERIVED_UNITS[key]}"
                lines.append(f"    {key}: {value}")
        if "wall_time_total" in attrs:
            wall = float(attrs["wall_time_total"])
            cost = (
                f"  cost: {wall:.1f} s wall, {int(attrs.get('n_dem_steps', 0))} DEM steps, "
                f"{int(attrs.get('n_fluid_solves', 0))} fluid solves"
            )
            if "fluid_wall_time" in attrs:  # (runs of older versions lack it)
                fluid = float(attrs["fluid_wall_time"])
                cost += f" taking {fluid:.1f} s ({100 * fluid / max(wall, 1e-9):.0f} %)"
            lines.append(cost)
    return "\n".join(lines)


def write_atomic(ds, path: Path, encoding: dict | None = None) -> Path:
    """Write an xarray Dataset to NetCDF under a temporary name, then rename it; ``encoding``
    overrides the default (zlib 4) per variable."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    own = encoding or {}
    encoding = {name: own.get(name, {"zlib": True, "complevel": 4}) for name in ds.data_vars}
    for name in ds.coords:
        encoding[name] = {"_FillValue": None}
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, format="NETCDF4", encoding=encoding)
    return path


def open_input(path: Path, what: str):
    """Open a NetCDF input with xarray (loaded into memory, every variable in SI units:
    :func:`granular_rt.units.in_si`), or raise FileError / AnalysisError."""
    import xarray as xr

    from .units import in_si

    path = check_input_file(path, what)
    try:  # (times stay numbers: their units are read below, not decoded)
        with xr.open_dataset(path, decode_times=False, decode_timedelta=False) as ds:
            ds = ds.load()
    except (OSError, ValueError) as exc:
        why = (str(exc).splitlines() or [type(exc).__name__])[0][:160]
        raise FileError(f"{path}: not a readable NetCDF file ({why}); {what} expected") from None
    return in_si(ds, str(path))
