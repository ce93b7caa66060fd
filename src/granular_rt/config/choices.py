"""The names a config chooses among for the code that uses them: the porosity mappings and
the permeability closures (``docs/fluid.md``), the coupling's force predictors and
force-change measures. Light: the config imports these names without the kernels and
classes that use them (``granular_rt.fluid.closures``, ``granular_rt.coupling_control``)."""

__all__ = ["MAPPINGS", "CLOSURES", "PREDICTORS", "FORCE_MEASURES"]

#: porosity mapping name -> code (see granular_rt.fluid.closures._solid_fraction_3d)
MAPPINGS = {"equivalent_3d": 0, "hele_shaw": 1}
#: closure name -> code (see granular_rt.fluid.closures._permeability)
CLOSURES = {"carman_kozeny_stokes": 0, "carman_kozeny": 1}
#: how the seepage force is carried between two pressure solves (granular_rt.coupling_control)
PREDICTORS = ("hold", "trend")
#: how the force-change bound measures a change: over the grains, or over occupied cells
FORCE_MEASURES = ("grains", "cells")
