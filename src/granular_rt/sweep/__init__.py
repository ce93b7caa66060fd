"""A workflow sweep: its runs, groups and each job's options, from a sweep config.

The sweep config is the workflow's (``config/config.yaml`` documents its keys; the schema
``workflow/schemas/config.schema.yaml`` checks them and fills their defaults). A run is one
(fluid, viscosity, grain diameter, seed) of the sweep, or of a study's variant; its name is
its path in the workflow's folders::

    fluid~air_viscosity~18_diameter~140_seed~0                 (viscosity in uPa s)
    study~width400_fluid~air_viscosity~18_diameter~210_seed~1  (a study's variant)

A *point* is a run's name without its seed, a *group* the points fitted together (``air``
across grain sizes, ``air_NAME`` for ``air.subgroups``, ``liquid_<mu>uPas`` per viscosity,
``liquids``, ``study_<variant>``). Everything the workflow's rules need is a method or an
attribute here, so that ``workflow/rules/common.smk`` only builds a :class:`Sweep`.
"""

from .checks import VARIANT_ANALYSIS_KEYS
from .core import Sweep
from .names import POINT_PATTERN, RUN_PATTERN, RunName, drop_nulls, upas
from .options import RESOURCES

__all__ = [
    "Sweep",
    "RunName",
    "upas",
    "drop_nulls",
    "RUN_PATTERN",
    "POINT_PATTERN",
    "RESOURCES",
    "VARIANT_ANALYSIS_KEYS",
]
