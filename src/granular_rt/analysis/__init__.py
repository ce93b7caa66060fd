"""The measurement side (DESIGN section 7): fronts, profiles, spectra, scaling."""

from .spectra import AnalysisError, power_spectrum, spectra_dataset

__all__ = ["AnalysisError", "power_spectrum", "spectra_dataset"]
