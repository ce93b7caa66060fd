"""The names a config chooses among where a kernel takes a code: the porosity mappings and
the permeability closures (``docs/fluid.md``). Light: the config imports these names
without the kernels that use the codes (``granular_rt.fluid.closures``)."""

__all__ = ["MAPPINGS", "CLOSURES"]

#: porosity mapping name -> code (see granular_rt.fluid.closures._solid_fraction_3d)
MAPPINGS = {"equivalent_3d": 0, "hele_shaw": 1}
#: closure name -> code (see granular_rt.fluid.closures._permeability)
CLOSURES = {"carman_kozeny_stokes": 0, "carman_kozeny": 1}
