"""granular-rt: the granular Rayleigh-Taylor instability, simulated and analysed."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("granular-rt")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0+unknown"

from .config import Config, ConfigError, load_config  # noqa: E402
from .dem import DEM, Box, ContactLaw, DEMError  # noqa: E402

__all__ = ["__version__", "Config", "ConfigError", "load_config", "DEM", "Box", "ContactLaw",
           "DEMError"]
