"""A run's record files, ``fields.nc`` and ``grains.nc`` (docs/design.md, section 5): their
schemas, appending records, copying them, atomic completion.

``fields.nc`` grows by one record (time step) per output: the writer opens, appends and
closes, so between records the file on disk is consistent and can be read while the run goes
on. While a run is going the file is ``fields.nc.part``; it is renamed to ``fields.nc`` only
when the run has finished, so a file under the final name is always complete (and carries
the attribute ``complete = 1``).
"""

from __future__ import annotations

import datetime as _dt
import os
import shutil
import time
from dataclasses import dataclass
from pathlib import Path

import netCDF4
import numba
import numpy as np

from .atomic import atomic_path
from .cf import TIME_ATTRS
from .config import Config, config_json
from .errors import FileError
from .provenance import history, provenance

__all__ = [
    "FieldsFile",
    "GrainsFile",
    "Grid",
    "complete",
    "mark_incomplete",
    "copy_records",
    "SCHEMA",
    "DIAGNOSTICS",
]

SCHEMA = "granular-rt fields 1"

#: diagnostics written per record: name -> (units, long_name, dtype)
DIAGNOSTICS = {
    "kinetic_energy": (
        "J m-1",
        "translational and rotational kinetic energy of the grains per metre of cell depth",
        "f8",
    ),
    "max_overlap": ("1", "largest contact overlap in mean grain diameters", "f8"),
    "peak_overlap": (
        "1",
        "largest contact overlap in mean grain diameters over every step since the last record",
        "f8",
    ),
    "peak_impact_speed": (
        "m/s",
        "largest normal approach speed of the grain-grain contacts that closed since the last "
        "record",
        "f8",
    ),
    "peak_wall_impact_speed": (
        "m/s",
        "largest normal approach speed of the grain-wall contacts that closed since the last "
        "record",
        "f8",
    ),
    "fluid_mass": (
        "kg/m",
        "gas mass per metre of cell depth (compressible runs; NaN for liquids)",
        "f8",
    ),
    "n_grains": ("1", "number of grains", "i4"),
    "wall_time": ("s", "wall-clock time of the run when the record was written", "f8"),
    "coupling_interval": ("1", "DEM steps per fluid solve at the record", "i4"),
}


def _open_for_append(path: Path, attempts: int = 20):
    """Open for appending, retrying for a while if another process holds the file."""
    for k in range(attempts):
        try:
            return netCDF4.Dataset(path, "a")
        except OSError:
            if k == attempts - 1:
                raise
            time.sleep(0.05 * (k + 1))
    raise AssertionError("unreachable")


@dataclass(frozen=True)
class Grid:
    """Cell centres of a regular grid [m]."""

    x: np.ndarray
    y: np.ndarray


def _attrs(cfg: Config, extra: dict) -> dict:
    f = cfg.fluid
    attrs = {
        "title": "granular Rayleigh-Taylor simulation (granular-rt)",
        "Conventions": "CF-1.8",
        "source": "granular-rt: 2D DEM coupled to a Darcy-scale pore fluid",
        "history": history("", "grt simulate"),
        "schema": SCHEMA,
        "grain_diameter": cfg.grains.diameter,
        "fluid": f.name,
        "viscosity": f.viscosity,
        "compressible": int(f.compressible),
        "porosity_mapping": f.porosity_mapping,
        "permeability_closure": f.permeability_closure,
        "seed": int(cfg.run.seed),
        "periodic_x": int(cfg.domain.periodic_x),
        "config_json": config_json(cfg),
        **provenance(threads=numba.get_num_threads()),
        "created": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "complete": 0,
    }
    attrs.update(extra)
    return attrs


def _coord(ds, name, values, units, long_name):
    """A cell-centre coordinate with its cells' bounds (CF: ``name_bounds``). No ``axis``
    attribute: CF readers (VTK, ParaView) take X and Y axes in metres for longitude and
    latitude and wrap the cell onto a sphere; plain coordinates in m are Cartesian."""
    v = ds.createVariable(name, "f8", (name,))
    v.units = units
    v.long_name = long_name
    v.bounds = f"{name}_bounds"
    v[:] = values
    if "nv" not in ds.dimensions:
        ds.createDimension("nv", 2)
    b = ds.createVariable(f"{name}_bounds", "f8", (name, "nv"))
    half = 0.5 * (values[1] - values[0]) if values.size > 1 else 0.5 * values[0]
    b[:] = np.stack([values - half, values + half], axis=1)


class FieldsFile:
    """Writer of ``fields.nc`` (as ``fields.nc.part`` until :func:`complete`)."""

    def __init__(self, path: Path):
        self.path = Path(path)

    @classmethod
    def create(
        cls, path: Path, cfg: Config, analysis: Grid, pressure: Grid, extra_attrs: dict
    ) -> FieldsFile:
        path = Path(path)
        with atomic_path(path) as tmp, netCDF4.Dataset(tmp, "w", format="NETCDF4") as ds:
            ds.createDimension("time", None)
            ds.createDimension("y", analysis.y.size)
            ds.createDimension("x", analysis.x.size)
            ds.createDimension("y_p", pressure.y.size)
            ds.createDimension("x_p", pressure.x.size)
            t = ds.createVariable("time", "f8", ("time",))
            t.setncatts({**TIME_ATTRS, "long_name": "time since the release of the pack"})
            _coord(ds, "y", analysis.y, "m", "height of the analysis cell centre")
            _coord(ds, "x", analysis.x, "m", "horizontal position of the analysis cell centre")
            _coord(ds, "y_p", pressure.y, "m", "height of the pressure cell centre")
            _coord(ds, "x_p", pressure.x, "m", "horizontal position of the pressure cell centre")
            ny, nx = analysis.y.size, analysis.x.size
            sf = ds.createVariable(
                "solid_fraction",
                "f4",
                ("time", "y", "x"),
                zlib=True,
                complevel=4,
                chunksizes=(1, ny, nx),
            )
            sf.units = "1"
            sf.long_name = "2D area fraction of grains (cloud-in-cell deposit of disk areas)"
            p = ds.createVariable(
                "pressure",
                "f4",
                ("time", "y_p", "x_p"),
                zlib=True,
                complevel=4,
                chunksizes=(1, pressure.y.size, pressure.x.size),
            )
            p.units = "Pa"
            p.long_name = (
                "absolute gas pressure"
                if cfg.fluid.compressible
                else "liquid pressure minus hydrostatic"
            )
            for name, (units, long_name, dtype) in DIAGNOSTICS.items():
                v = ds.createVariable(name, dtype, ("time",))
                v.units = units
                v.long_name = long_name
            ds.setncatts(_attrs(cfg, extra_attrs))
        return cls(path)

    def append(
        self, time: float, solid_fraction: np.ndarray, pressure: np.ndarray, diagnostics: dict
    ) -> int:
        """Append one record; returns the number of records now in the file."""
        with _open_for_append(self.path) as ds:
            k = len(ds.dimensions["time"])
            ds["time"][k] = time
            ds["solid_fraction"][k] = solid_fraction.astype(np.float32)
            ds["pressure"][k] = pressure.astype(np.float32)
            for name in DIAGNOSTICS:
                if name in ds.variables:  # (a run begun before a diagnostic existed)
                    ds[name][k] = diagnostics[name]
            return k + 1


class GrainsFile:
    """Writer of the optional ``grains.nc``: snapshots of every grain (time, grain)."""

    def __init__(self, path: Path):
        self.path = Path(path)

    @classmethod
    def create(cls, path: Path, cfg: Config, diameter: np.ndarray, extra_attrs: dict) -> GrainsFile:
        path = Path(path)
        with atomic_path(path) as tmp, netCDF4.Dataset(tmp, "w", format="NETCDF4") as ds:
            ds.createDimension("time", None)
            ds.createDimension("grain", diameter.size)
            t = ds.createVariable("time", "f8", ("time",))
            t.setncatts({**TIME_ATTRS, "long_name": "time since the release of the pack"})
            g = ds.createVariable("grain", "i4", ("grain",))
            g.long_name = "grain number (fixed at the start of the run)"
            g[:] = np.arange(diameter.size)
            d = ds.createVariable("diameter", "f8", ("grain",))
            d.units = "m"
            d.long_name = "grain diameter"
            d[:] = diameter
            for name, long_name, units in (
                ("x", "grain centre, horizontal", "m"),
                ("y", "grain centre, height", "m"),
                ("u", "grain velocity, horizontal", "m/s"),
                ("v", "grain velocity, vertical", "m/s"),
            ):
                v = ds.createVariable(
                    name,
                    "f4",
                    ("time", "grain"),
                    zlib=True,
                    complevel=4,
                    chunksizes=(1, diameter.size),
                )
                v.units = units
                v.long_name = long_name
            ds.setncatts(_attrs(cfg, extra_attrs))
        return cls(path)

    def append(self, time: float, pos: np.ndarray, vel: np.ndarray) -> int:
        """pos, vel in the original grain order, (N, 2)."""
        with _open_for_append(self.path) as ds:
            k = len(ds.dimensions["time"])
            ds["time"][k] = time
            ds["x"][k] = pos[:, 0].astype(np.float32)
            ds["y"][k] = pos[:, 1].astype(np.float32)
            ds["u"][k] = vel[:, 0].astype(np.float32)
            ds["v"][k] = vel[:, 1].astype(np.float32)
            return k + 1


def copy_records(src: Path, dst: Path, n: int) -> None:
    """Write to ``dst`` (atomically) the file ``src`` cut to its first n records."""
    src, dst = Path(src), Path(dst)
    try:
        with netCDF4.Dataset(src, "r") as a:
            have = len(a.dimensions["time"])
    except OSError as exc:
        raise FileError(f"{src}: not a readable NetCDF file ({exc})") from None
    if have < n:
        raise FileError(f"{src}: holds {have} records, the checkpoint needs {n}")
    if have == n:
        with atomic_path(dst) as tmp:
            shutil.copyfile(src, tmp)
        return
    with atomic_path(dst) as tmp, netCDF4.Dataset(src, "r") as a:
        with netCDF4.Dataset(tmp, "w", format="NETCDF4") as b:
            for name, dim in a.dimensions.items():
                b.createDimension(name, None if dim.isunlimited() else len(dim))
            for name, var in a.variables.items():
                filters = var.filters() or {}
                kw = {}
                if filters.get("zlib"):
                    kw = {"zlib": True, "complevel": filters.get("complevel", 4)}
                chunks = var.chunking()
                if isinstance(chunks, list):
                    kw["chunksizes"] = chunks
                v = b.createVariable(name, var.dtype, var.dimensions, **kw)
                v.setncatts({k: var.getncattr(k) for k in var.ncattrs()})
                if var.dimensions and var.dimensions[0] == "time":
                    v[:n] = var[:n]
                else:
                    v[:] = var[:]
            b.setncatts({k: a.getncattr(k) for k in a.ncattrs()})


def mark_incomplete(path: Path) -> None:
    """Mark a file as not finished (a finished run that is being extended)."""
    with netCDF4.Dataset(path, "a") as ds:
        ds.complete = 0
        for name in ("finished", "wall_time_total", "n_fluid_solves", "n_dem_steps"):
            if name in ds.ncattrs():
                ds.delncattr(name)


def complete(part: Path, final: Path, **attrs) -> None:
    """Mark a finished file complete and move it to its final name (atomically)."""
    with netCDF4.Dataset(part, "a") as ds:
        ds.complete = 1
        ds.finished = _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")
        for k, v in attrs.items():
            ds.setncattr(k, v)
    os.replace(part, final)
