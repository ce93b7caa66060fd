# The config is validated against workflow/schemas/config.schema.yaml before any job, and the
# sweep table (fluid, viscosity, diameter, seed) is built as a Paramspace: integer values
# (viscosity in uPa s) so that the paths are stable.
import pandas as pd
from snakemake.utils import Paramspace, validate

validate(config, "../schemas/config.schema.yaml")

OUT = config["output"]
AN = config.get("analysis", {}) or {}
RES = config.get("resources", {}) or {}


def _rows():
    rows = []
    for d in config["air"]["diameters_um"]:
        for s in range(config["seeds"]):
            rows.append(dict(fluid="air", viscosity=18, diameter=int(d), seed=s))
    liq = config["liquids"]
    for mu in liq["viscosities_mPa_s"]:
        for s in range(config["seeds"]):
            rows.append(dict(fluid="liquid", viscosity=int(round(mu * 1000)),
                             diameter=int(liq["diameter_um"]), seed=s))
    return pd.DataFrame(rows, columns=["fluid", "viscosity", "diameter", "seed"])


SWEEP = _rows()
PARAMS = Paramspace(SWEEP, filename_params="*", param_sep="~")
RUNS = list(PARAMS.instance_patterns)
POINTS = sorted({r.rsplit("_seed~", 1)[0] for r in RUNS})


def point_runs(point):
    return [r for r in RUNS if r.rsplit("_seed~", 1)[0] == point]


# groups for the scaling: air across grain sizes, each viscosity across its runs, the liquids
GROUPS = {}
air = [p for p in POINTS if p.startswith("fluid~air")]
if air:
    GROUPS["air"] = air
liquid = [p for p in POINTS if p.startswith("fluid~liquid")]
for p in liquid:
    mu = p.split("viscosity~")[1].split("_")[0]
    GROUPS[f"liquid_{mu}uPas"] = [p]
if len(liquid) > 1:
    GROUPS["liquids"] = liquid
# groups whose points differ in grain size: the size-invariance figure (front rise and finger
# wavelength in units of d)
SIZE_GROUPS = [g for g in ("air",) if len(GROUPS.get(g, [])) > 1]


wildcard_constraints:
    run=r"fluid~[a-z]+_viscosity~\d+_diameter~\d+_seed~\d+",
    point=r"fluid~[a-z]+_viscosity~\d+_diameter~\d+",
    group=r"[A-Za-z0-9_]+",


def sets(wc):
    """grt --set options of a run."""
    base = dict(config.get("set", {}) or {})
    fluid, mu, d, seed = wc.run.split("_")
    fluid, mu, d, seed = (v.split("~")[1] for v in (fluid, mu, d, seed))
    base["grains.diameter_um"] = int(d)
    base["run.seed"] = int(seed)
    if fluid == "air":
        base.update({"fluid.name": "air", "fluid.compressible": True,
                     "fluid.viscosity_mPa_s": 0.018, "fluid.density": 1.2,
                     "grains.density": config["air"].get("grain_density", 1050)})
        base.update(config["air"].get("set", {}) or {})
    else:
        liq = config["liquids"]
        base.update({"fluid.name": f"liquid_{mu}uPas", "fluid.compressible": False,
                     "fluid.viscosity_mPa_s": int(mu) / 1000,
                     "fluid.density": liq.get("fluid_density", 1000),
                     "grains.density": liq.get("grain_density", 2500)})
        base.update(liq.get("set", {}) or {})
        for key, extra in (liq.get("set_by_viscosity", {}) or {}).items():
            if round(float(key) * 1000) == int(mu):
                base.update(extra or {})
    return " ".join(f"--set {k}={v}" for k, v in base.items())


def res(rule, key, default):
    return (RES.get(rule, {}) or {}).get(key, default)
