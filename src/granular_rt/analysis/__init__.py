"""The measurement side: fronts, profiles, spectra, scaling (each a module of its own;
importing this package loads none of them until one is used)."""

__all__ = ["AnalysisError", "power_spectrum", "spectra_dataset"]


def __getattr__(name):
    if name == "AnalysisError":
        from ..errors import AnalysisError

        return AnalysisError
    if name in ("power_spectrum", "spectra_dataset"):
        from . import spectra

        return getattr(spectra, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
