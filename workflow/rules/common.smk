# The config is validated against workflow/schemas/config.schema.yaml before any job, and the
# sweep table (fluid, viscosity, diameter, seed) is built as a Paramspace: integer values
# (viscosity in uPa s) so that the paths are stable.
import os

import pandas as pd
from snakemake.utils import Paramspace, validate

# studies: null and air: {subgroups: null} in a later config file leave them out
if "studies" in config and config["studies"] is None:
    del config["studies"]
if isinstance(config.get("air"), dict) and config["air"].get("subgroups", {}) is None:
    del config["air"]["subgroups"]
validate(config, "../schemas/config.schema.yaml")

OUT = config["output"]
AN = config.get("analysis", {}) or {}
RES = config.get("resources", {}) or {}


def upas(mpa_s):
    """A viscosity in mPa s (a number or a config key) as the integer uPa s of the run and
    group names."""
    return int(round(float(mpa_s) * 1000))


def _rows():
    rows = []
    for d in config["air"]["diameters_um"]:
        for s in range(config["seeds"]):
            rows.append(dict(fluid="air", viscosity=18, diameter=int(d), seed=s))
    liq = config["liquids"]
    for mu in liq["viscosities_mPa_s"]:
        for s in range(config["seeds"]):
            rows.append(dict(fluid="liquid", viscosity=upas(mu),
                             diameter=int(liq["diameter_um"]), seed=s))
    return pd.DataFrame(rows, columns=["fluid", "viscosity", "diameter", "seed"])


SWEEP = _rows()
_names = {}
for _mu in config["liquids"]["viscosities_mPa_s"]:
    if upas(_mu) in _names:
        _first = _names[upas(_mu)]
        raise ValueError(f"liquids.viscosities_mPa_s: {_first} and {_mu} mPa s name one run")
    _names[upas(_mu)] = _mu
PARAMS = Paramspace(SWEEP, filename_params="*", param_sep="~")
RUNS = list(PARAMS.instance_patterns)

# studies: variants of one point of the sweep (a width, a closure, a band height ...), each a
# group of its own in tables/sensitivity.*, beside the point itself ("base"). A variant that
# sets only analysis.* keys re-analyses the point's own runs; any other key gets runs of its own
# (study~NAME_<point>_seed~S).
STUDY = config.get("studies") or {}
VARIANTS = dict(STUDY.get("variants", {}) or {})
# studies.set (overrides of the base and of every variant, e.g. a narrower cell): then the base
# is a variant of its own, "base", with runs of its own
STUDY_SET = STUDY.get("set", {}) or {}
if STUDY_SET:
    VARIANTS = {"base": {}, **VARIANTS}
VARIANT_ANALYSIS_KEYS = ("band_d", "cell_d", "threshold", "k_window", "t_window")
for _v, _keys in VARIANTS.items():
    for _k in _keys:
        if _k.startswith("analysis.") and _k[9:] not in VARIANT_ANALYSIS_KEYS:
            raise ValueError(f"studies.variants.{_v}: {_k} cannot differ between variants "
                             f"(allowed: {', '.join('analysis.' + k for k in VARIANT_ANALYSIS_KEYS)})")


def _point_name(spec):
    if spec["fluid"] == "air":
        return f"fluid~air_viscosity~18_diameter~{int(spec['diameter_um'])}"
    mu = upas(spec["viscosity_mPa_s"])
    return f"fluid~liquid_viscosity~{mu}_diameter~{int(spec['diameter_um'])}"


def analysis_only(variant):
    if variant == "base":
        return False
    return all(k.startswith("analysis.") for k in VARIANTS[variant])


STUDY_BASE = _point_name(STUDY["point"]) if STUDY else None
if STUDY:
    _base_runs = [r for r in RUNS if r.rsplit("_seed~", 1)[0] == STUDY_BASE]
    if not _base_runs:
        raise ValueError(f"studies.point {STUDY['point']} is not a point of the sweep "
                         f"({STUDY_BASE} is not among its runs)")
    for _v in VARIANTS:
        RUNS += [f"study~{_v}_{STUDY_BASE}_seed~{s}" for s in range(STUDY.get("seeds", 1))]
POINTS = sorted({r.rsplit("_seed~", 1)[0] for r in RUNS})


def study_of(name):
    """(variant or None, name without the study prefix) of a run or point name."""
    if name.startswith("study~"):
        prefix, rest = name.split("_", 1)
        return prefix[6:], rest
    return None, name


def source_run(run):
    """The run whose fields a run's profiles come from: an analysis-only variant reads its
    base's, a variant that repeats a sweep run reads that run's, any other run its own."""
    if run in ALIAS:
        return ALIAS[run]
    variant, rest = study_of(run)
    if variant is not None and analysis_only(variant):
        return f"{'study~base_' if STUDY_SET else ''}{rest}"
    return run


def fields_of(run):
    return f"{OUT}/runs/{source_run(run)}/fields.nc"


# reduced_data: analyse the reduced fields of a folder (DIR/NAME/RUN.nc, NAME the last part
# of the output folder) instead of simulating; else each run's own, reduced from its fields
REDUCED_DATA = config.get("reduced_data")


def reduced_of(run):
    if REDUCED_DATA:
        return os.path.join(REDUCED_DATA, os.path.basename(os.path.normpath(OUT)),
                            f"{source_run(run)}.nc")
    return f"{OUT}/reduced/{source_run(run)}.nc"


def analysis_value(run, key, default):
    """analysis.<key> for a run: its variant's, else the sweep's."""
    variant, _ = study_of(run)
    if variant is not None and f"analysis.{key}" in VARIANTS[variant]:
        return VARIANTS[variant][f"analysis.{key}"]
    return AN.get(key, default)


def _tag(value):
    """A number as part of a name: 0.5 -> 0p5."""
    return f"{float(value):g}".replace(".", "p").replace("-", "m")


# analysis.systematics: the same runs analysed otherwise (profiles/ALT/, spectra/ALT/), each
# an entry of every group's systematic error: ALT -> (choice, analysis overrides)
_SYS = AN.get("systematics") or {}
SYSTEMATICS = {}
for _key, _choice in (("band_d", "band"), ("cell_d", "cell")):
    for _v in _SYS.get(_key, []) or []:
        SYSTEMATICS[f"{_choice}{_tag(_v)}"] = (_choice, {_key: _v})


def alt_value(alt, run, key, default):
    """analysis.<key> of a run's alternative analysis ALT (nominal for alt None)."""
    if alt is not None and key in SYSTEMATICS[alt][1]:
        return SYSTEMATICS[alt][1][key]
    return analysis_value(run, key, default)


def profile_options(run, alt=None):
    """grt profiles' options of a run (alt: one of its alternative analyses), as arguments."""
    cell = alt_value(alt, run, "cell_d", None)
    return (["--band", alt_value(alt, run, "band_d", 10),
             "--threshold", alt_value(alt, run, "threshold", 0.5)]
            + (["--cell", cell] if cell is not None else []))


def point_runs(point):
    return [r for r in RUNS if r.rsplit("_seed~", 1)[0] == point]


# groups for the scaling: air across grain sizes, each viscosity across its runs, the liquids
GROUPS = {}
air = [p for p in POINTS if p.startswith("fluid~air")]
if air:
    GROUPS["air"] = air
for _name, _sizes in (config["air"].get("subgroups", {}) or {}).items():
    _missing = sorted(set(_sizes) - set(config["air"]["diameters_um"]))
    if _missing:
        raise ValueError(f"air.subgroups.{_name}: {_missing} um are not among "
                         f"air.diameters_um {config['air']['diameters_um']}")
    GROUPS[f"air_{_name}"] = [p for p in air
                              if int(p.split("diameter~")[1]) in set(_sizes)]
liquid = [p for p in POINTS if p.startswith("fluid~liquid")]
for p in liquid:
    mu = p.split("viscosity~")[1].split("_")[0]
    GROUPS[f"liquid_{mu}uPas"] = [p]
if len(liquid) > 1:
    GROUPS["liquids"] = liquid
# liquids.t_window_by_viscosity: the fit's times of one viscosity's group
LIQUID_T_WINDOWS = {}
for _key, _window in ((config["liquids"].get("t_window_by_viscosity") or {}).items()):
    _mu = upas(_key)
    if _mu not in {upas(m) for m in config["liquids"]["viscosities_mPa_s"]}:
        raise ValueError(f"liquids.t_window_by_viscosity: {_key} mPa s is not among "
                         f"liquids.viscosities_mPa_s {config['liquids']['viscosities_mPa_s']}")
    LIQUID_T_WINDOWS[f"liquid_{_mu}uPas"] = list(_window)
# groups whose points differ in grain size: the size-invariance figure (front rise and finger
# wavelength in units of d)
SIZE_GROUPS = [g for g in ("air",) if len(GROUPS.get(g, [])) > 1]
# the studies' groups: the point itself and each variant
STUDY_GROUPS = {}
if STUDY:
    if not STUDY_SET:
        STUDY_GROUPS["study_base"] = [STUDY_BASE]
    for _v in VARIANTS:
        STUDY_GROUPS[f"study_{_v}"] = [f"study~{_v}_{STUDY_BASE}"]
ALL_GROUPS = {**GROUPS, **STUDY_GROUPS}
# analysis.window_scan: the exponents of some groups over several fit windows
# (window_scan.by_group: further groups, each with windows of its own where it sets them)
WINDOW_SCAN = AN.get("window_scan") or {}
WINDOW_SCAN_BY_GROUP = dict(WINDOW_SCAN.get("by_group", {}) or {})
WINDOW_SCAN_GROUPS = list(WINDOW_SCAN.get("groups", []))
WINDOW_SCAN_GROUPS += [g for g in WINDOW_SCAN_BY_GROUP if g not in WINDOW_SCAN_GROUPS]
for _key, _groups in (("groups", WINDOW_SCAN.get("groups", [])),
                      ("by_group", WINDOW_SCAN_BY_GROUP)):
    for _g in _groups:
        if _g not in ALL_GROUPS:
            raise ValueError(f"analysis.window_scan.{_key}: {_g!r} is not a group (the "
                             f"groups: {', '.join(sorted(ALL_GROUPS))})")


# analysis.seed_scatter: groups whose seeds are also fitted one at a time
SEED_GROUPS = list(AN.get("seed_scatter", []) or [])
for _g in SEED_GROUPS:
    if _g not in ALL_GROUPS:
        raise ValueError(f"analysis.seed_scatter: {_g!r} is not a group (the groups: "
                         f"{', '.join(sorted(ALL_GROUPS))})")


def scan_windows(group):
    """grt windows' --k-window and --t-window options for a group of the window scan."""
    own = WINDOW_SCAN_BY_GROUP.get(group, {}) or {}
    k_windows = own.get("k_windows", WINDOW_SCAN.get("k_windows", []))
    t_windows = own.get("t_windows", WINDOW_SCAN.get("t_windows", []))
    return ([a for lo, hi in k_windows for a in ("--k-window", lo, hi)]
            + [a for lo, hi in t_windows for a in ("--t-window", lo, hi)])


wildcard_constraints:
    alt=r"(band|cell)[0-9p]+",
    run=r"(study~[A-Za-z0-9]+_)?fluid~[a-z]+_viscosity~\d+_diameter~\d+_seed~\d+",
    point=r"(study~[A-Za-z0-9]+_)?fluid~[a-z]+_viscosity~\d+_diameter~\d+",
    group=r"[A-Za-z0-9_]+",
    name=r"[A-Za-z0-9_]+",


def sets(wc):
    """grt --set options of a run, as arguments (each quoted in the shell command)."""
    return [a for k, v in run_settings(wc.run).items() for a in ("--set", f"{k}={v}")]


def run_settings(name):
    """The section.key -> value overrides of a run (sweep, fluid, point, study, variant)."""
    base = dict(config.get("set", {}) or {})
    variant, run = study_of(name)
    fluid, mu, d, seed = run.split("_")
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
            if upas(key) == int(mu):
                base.update(extra or {})
    if variant is not None:
        base.update(STUDY_SET)
        base.update({k: v for k, v in VARIANTS[variant].items()
                     if not k.startswith("analysis.")})
    return base


def res(rule, key, default):
    return (RES.get(rule, {}) or {}).get(key, default)


# a study run whose settings equal a sweep run's (say a width variant at the sweep's own width)
# reuses that run instead of repeating it
SWEEP_RUNS = [r for r in RUNS if not r.startswith("study~")]
ALIAS = {}
for _r in RUNS:
    if _r.startswith("study~"):
        _variant, _rest = study_of(_r)
        _target = source_run(_r)
        if _target != _r:
            ALIAS[_r] = _target  # analysis-only: the base's runs
            continue
        _mine = run_settings(_r)
        for _s in SWEEP_RUNS:
            if _s == _rest and run_settings(_s) == _mine:
                ALIAS[_r] = _s
SIMULATED = [r for r in RUNS if r not in ALIAS]

# every run's settings checked as grt simulate will check them (types, ranges, consistency),
# before any job: a bad value stops the workflow naming the run and the key
from granular_rt.config import ConfigError, load_config  # noqa: E402

for _r in SIMULATED:
    try:
        load_config(config["base_config"],
                    overrides=[f"{k}={v}" for k, v in run_settings(_r).items()])
    except ConfigError as exc:
        raise ValueError(f"run {_r}: {exc}") from None


def group_variant_value(group, key):
    """A study group's own analysis.<key> (None: not set by its variant)."""
    if group.startswith("study_"):
        return VARIANTS.get(group[6:], {}).get(f"analysis.{key}")
    return None


def group_t_window(group):
    """--t-window of a group's scaling fit: its variant's analysis.t_window, else its fluid's
    t_window, else analysis.t_window."""
    if group.startswith("study_"):
        fluid = "air" if STUDY["point"]["fluid"] == "air" else "liquids"
    else:
        fluid = "liquids" if group.startswith("liquid") else "air"
    window = group_variant_value(group, "t_window")
    if window is None and group in LIQUID_T_WINDOWS:
        window = LIQUID_T_WINDOWS[group]
    window = window or (config.get(fluid, {}) or {}).get("t_window") or AN.get("t_window")
    return ["--t-window", *window] if window else []


def group_systematics(group):
    """--systematic options of a group's fit: one per alternative analysis, its spectra."""
    return [a for alt in SYSTEMATICS
            for a in ("--systematic", SYSTEMATICS[alt][0],
                      *(f"{OUT}/spectra/{alt}/{p}.nc" for p in ALL_GROUPS[group]))]


def group_test():
    """--test-exponents of every group's fit: analysis.reference's zeta and z (and beta)."""
    ref = AN.get("reference") or {}
    if "zeta" not in ref or "z" not in ref:
        return []
    values = [ref["zeta"], ref["z"]] + ([ref["beta"]] if "beta" in ref else [])
    return ["--test-exponents", *values, "--test-name", ref["name"]]


def reference_option():
    """grt table --reference of analysis.reference (none without it)."""
    ref = AN.get("reference")
    if not ref:
        return []
    values = ",".join(f"{k}={ref[k]}" for k in ("zeta", "z", "beta") if k in ref)
    return ["--reference", f"{ref['name']}:{values}"]


def sensitivity_changes():
    """grt table --change of every study variant: what it changes."""
    return [a for v in VARIANTS if v != "base"
            for a in ("--change", "study_{}={}".format(
                v, ", ".join(f"{k} = {val}" for k, val in VARIANTS[v].items())))]


def group_k_window(group):
    """--k-window of a group's scaling fit: its variant's analysis.k_window, else the sweep's
    (none: automatic)."""
    window = group_variant_value(group, "k_window") or AN.get("k_window")
    return ["--k-window", *window] if window else []


# stages: figures of one run at chosen times (figures/stages/NAME.png), e.g. the stages of a
# study's longer run; the run is any of the sweep's or the studies' runs
STAGES = dict(config.get("stages", {}) or {})
for _name, _stage in STAGES.items():
    if _stage["run"] not in RUNS:
        raise ValueError(f"stages.{_name}.run: {_stage['run']!r} is not a run of this sweep "
                         f"(its runs: {', '.join(RUNS[:3])}, ...; a study's runs are "
                         f"study~VARIANT_<point>_seed~S)")
    _t_end = run_settings(_stage["run"]).get("run.t_end")  # (None: the base config's)
    if _t_end is not None and max(_stage["times"]) > float(_t_end):
        raise ValueError(f"stages.{_name}.times: {max(_stage['times']):g} s is after the "
                         f"end of its run ({float(_t_end):g} s)")


# companion: a second sweep (its own config file) made by the same command, its rules named
# companion_* and its outputs in <output>_<name> (config/paper.yaml: the periodic cells)
COMPANION = config.get("companion")
COMPANION_CONFIG = None
if COMPANION:
    import yaml

    from snakemake.utils import update_config

    try:
        with open(COMPANION["configfile"]) as _f:
            _companion = yaml.safe_load(_f)
    except OSError as exc:
        raise ValueError(f"companion.configfile: cannot read {COMPANION['configfile']!r} "
                         f"({exc.strerror}; the path is relative to the working "
                         f"directory)") from None
    if not isinstance(_companion, dict):
        raise ValueError(f"companion.configfile: {COMPANION['configfile']} is not a "
                         f"mapping of sweep keys (config/config.yaml)")
    if "companion" in _companion:
        raise ValueError(f"companion.configfile: {COMPANION['configfile']} has a companion "
                         f"of its own (one level only)")
    # as `snakemake --configfile` reads it: the file, the workflow's default config merged
    # in, and the file again over that (the same keys in the same order, so the companion's
    # jobs are exactly those of the file alone)
    import copy

    COMPANION_CONFIG = copy.deepcopy(_companion)
    with open(DEFAULT_CONFIGFILE) as _f:
        update_config(COMPANION_CONFIG, yaml.safe_load(_f))
    update_config(COMPANION_CONFIG, _companion)
    COMPANION_CONFIG["output"] = f"{os.path.normpath(OUT)}_{COMPANION['name']}"
    if REDUCED_DATA:
        COMPANION_CONFIG["reduced_data"] = REDUCED_DATA

# analysing reduced data: every run's file must be there (a missing one would otherwise ask
# for the simulation)
if REDUCED_DATA:
    _missing = sorted({reduced_of(r) for r in RUNS if not os.path.exists(reduced_of(r))})
    if _missing:
        raise ValueError(f"reduced_data: {len(_missing)} run(s) have no reduced field, e.g. "
                         f"{_missing[0]} (make them with the sweep itself, or drop "
                         f"reduced_data)")
