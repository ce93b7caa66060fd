"""granular-rt: the granular Rayleigh-Taylor instability, simulated and analysed.

The public API (each name loads its module on first use)::

    import granular_rt as grt

    cfg = grt.load_config("config/example.yaml", overrides=["grains.diameter_um=210"])
    fields = grt.run(cfg, "results/runs/example")          # simulate: fields.nc
    profiles = grt.profiles_from_fields(xarray.open_dataset(fields))
    spectra = grt.spectra_dataset([profiles])              # S(k, t) of one point
    result = grt.fit_group([spectra])                      # zeta, z, beta, ... with errors

``Simulation`` is the run object behind ``run`` (start, resume, extend); ``DEM`` and
``FluidCoupling`` the engines; ``granular_rt.testing`` makes interfaces of known exponents.
"""

from importlib import import_module
from importlib.metadata import PackageNotFoundError, version

from . import kernel_cache as _kernel_cache

_kernel_cache.refresh()  # numba's cache, in step with the source (see kernel_cache)

try:
    __version__ = version("granular-rt")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0+unknown"

#: public name -> the module that defines it
_API = {
    "Config": "config",
    "load_config": "config",
    "Simulation": "simulation",
    "run": "simulation",
    "DEM": "dem",
    "Box": "dem",
    "ContactLaw": "dem",
    "FluidModel": "fluid.model",
    "Derived": "model",
    "derive": "model",
    "FluidCoupling": "coupling",
    "PressureSolver": "fluid",
    "reduce_fields": "analysis.reduced",
    "profiles_from_fields": "analysis.profiles",
    "profiles_from_images": "analysis.images",
    "spectra_dataset": "analysis.spectra",
    "fit_group": "analysis.scaling",
    "GrtError": "errors",
    "InputError": "errors",
    "ConfigError": "errors",
    "FileError": "errors",
    "AnalysisError": "errors",
    "RunError": "errors",
    "DEMError": "errors",
    "FluidError": "errors",
}

__all__ = ["__version__", *_API]


def __getattr__(name):
    if name in _API:
        value = getattr(import_module(f".{_API[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(__all__)
