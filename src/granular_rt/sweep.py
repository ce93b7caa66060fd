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

from __future__ import annotations

import copy
import os
import re
from dataclasses import dataclass

from .analysis import defaults
from .config import AIR
from .errors import SweepError

# analysis keys a study's variant may change (they re-analyse the point's runs)
VARIANT_ANALYSIS_KEYS = ("band_d", "cell_d", "threshold", "k_window", "t_window")
# rows a reduced field keeps over the widest band analysed [d]
REDUCE_MARGIN = 5.0
# the resources of the rules whose cost grows with the sweep's runs, unless its config's
# resources: section sets them (every other rule's come from the profiles)
RESOURCES = {
    "simulate": {"threads": 1, "mem_mb": 2000, "runtime": 60},
    "scaling": {"mem_mb": 2000, "runtime": 30},
}

# the grammar of the names (the workflow's wildcard constraints are these patterns)
POINT_PATTERN = r"(?:study~[A-Za-z0-9]+_)?fluid~[a-z]+_viscosity~\d+_diameter~\d+"
RUN_PATTERN = POINT_PATTERN + r"_seed~\d+"
_NAME = re.compile(
    r"(?:study~(?P<study>[A-Za-z0-9]+)_)?fluid~(?P<fluid>[a-z]+)"
    r"_viscosity~(?P<viscosity>\d+)_diameter~(?P<diameter>\d+)"
    r"(?:_seed~(?P<seed>\d+))?"
)


def upas(mpa_s) -> int:
    """A viscosity in mPa s as the integer uPa s of the run and group names."""
    return int(round(float(mpa_s) * 1000))


@dataclass(frozen=True)
class RunName:
    """The parts of a run's (or, without its seed, a point's) name."""

    fluid: str  # air | liquid
    viscosity: int  # [uPa s]
    diameter: int  # [um]
    seed: int | None = None
    study: str | None = None  # the variant of a study

    @classmethod
    def parse(cls, name: str) -> RunName:
        m = _NAME.fullmatch(name)
        if m is None:
            raise SweepError(
                f"{name!r} is not a run or point name (fluid~F_viscosity~MU_diameter~D[_seed~S])"
            )
        seed = m["seed"]
        return cls(
            m["fluid"],
            int(m["viscosity"]),
            int(m["diameter"]),
            None if seed is None else int(seed),
            m["study"],
        )

    @property
    def point(self) -> str:
        return str(RunName(self.fluid, self.viscosity, self.diameter, None, self.study))

    @property
    def unprefixed(self) -> str:
        """The name without the study's prefix."""
        return str(RunName(self.fluid, self.viscosity, self.diameter, self.seed))

    def __str__(self) -> str:
        name = f"fluid~{self.fluid}_viscosity~{self.viscosity}_diameter~{self.diameter}"
        if self.seed is not None:
            name += f"_seed~{self.seed}"
        return name if self.study is None else f"study~{self.study}_{name}"


def drop_nulls(config: dict) -> None:
    """``studies: null`` and ``air: {subgroups: null}`` in a later config file leave an
    earlier file's studies and subgroups out (before the schema is checked)."""
    if "studies" in config and config["studies"] is None:
        del config["studies"]
    if isinstance(config.get("air"), dict) and config["air"].get("subgroups", {}) is None:
        del config["air"]["subgroups"]


def _tag(value) -> str:
    """A number as part of a name: 0.5 -> 0p5."""
    return f"{float(value):g}".replace(".", "p").replace("-", "m")


class Sweep:
    """The runs, groups and job options of one sweep config (checked against the schema)."""

    def __init__(self, config: dict):
        self.config = config
        self.out = config["output"]
        self.analysis = config.get("analysis", {}) or {}
        self.reduced_data = config.get("reduced_data")
        self.study = config.get("studies") or {}
        self.study_set = self.study.get("set", {}) or {}
        variants = dict(self.study.get("variants", {}) or {})
        # with studies.set the base is a variant of its own, with runs of its own
        self.variants = {"base": {}, **variants} if self.study_set else variants
        self._check_variants()
        self.runs = self._sweep_runs()
        self.study_base = self._point_name(self.study["point"]) if self.study else None
        if self.study:
            if not any(RunName.parse(r).point == self.study_base for r in self.runs):
                raise SweepError(
                    f"studies.point {self.study['point']} is not a point of the "
                    f"sweep ({self.study_base} is not among its runs)"
                )
            for v in self.variants:
                self.runs += [
                    f"study~{v}_{self.study_base}_seed~{s}"
                    for s in range(self.study.get("seeds", 1))
                ]
        self.points = sorted({RunName.parse(r).point for r in self.runs})
        systematics = self.analysis.get("systematics") or {}
        self.systematic_bands = list(systematics.get("band_d", []) or [])
        # the same runs analysed otherwise: ALT -> (choice, analysis overrides)
        self.systematics = {
            f"{choice}{_tag(v)}": (choice, {key: v})
            for key, choice in (("band_d", "band"), ("cell_d", "cell"))
            for v in systematics.get(key, []) or []
        }
        self.groups = self._groups()
        self.liquid_t_windows = self._liquid_t_windows()
        # groups whose points differ in grain size: the size-invariance figures
        self.size_groups = [g for g in ("air",) if len(self.groups.get(g, [])) > 1]
        self.study_groups = {}
        if self.study:
            if not self.study_set:
                self.study_groups["study_base"] = [self.study_base]
            for v in self.variants:
                self.study_groups[f"study_{v}"] = [f"study~{v}_{self.study_base}"]
        self.all_groups = {**self.groups, **self.study_groups}
        scan = self.analysis.get("window_scan") or {}
        self.window_scan = scan
        self.window_scan_by_group = dict(scan.get("by_group", {}) or {})
        self.window_scan_groups = list(scan.get("groups", []))
        self.window_scan_groups += [
            g for g in self.window_scan_by_group if g not in self.window_scan_groups
        ]
        for key, groups in (
            ("groups", scan.get("groups", [])),
            ("by_group", self.window_scan_by_group),
        ):
            self._check_groups(f"analysis.window_scan.{key}", groups)
        self.seed_groups = list(self.analysis.get("seed_scatter", []) or [])
        self._check_groups("analysis.seed_scatter", self.seed_groups)
        self.alias = self._aliases()
        self.simulated = [r for r in self.runs if r not in self.alias]
        self.stages = dict(config.get("stages", {}) or {})

    # -- the runs ----------------------------------------------------------------------
    def _sweep_runs(self) -> list[str]:
        seeds = range(self.config["seeds"])
        runs = [
            f"fluid~air_viscosity~{upas(AIR['viscosity_mPa_s'])}_diameter~{int(d)}_seed~{s}"
            for d in self.config["air"]["diameters_um"]
            for s in seeds
        ]
        liquids = self.config["liquids"]
        named = {}
        for mu in liquids["viscosities_mPa_s"]:
            if upas(mu) in named:
                raise SweepError(
                    f"liquids.viscosities_mPa_s: {named[upas(mu)]} and {mu} mPa s name one run"
                )
            named[upas(mu)] = mu
            runs += [
                f"fluid~liquid_viscosity~{upas(mu)}_diameter~{int(liquids['diameter_um'])}_seed~{s}"
                for s in seeds
            ]
        return runs

    @staticmethod
    def _point_name(spec: dict) -> str:
        mu = AIR["viscosity_mPa_s"] if spec["fluid"] == "air" else spec["viscosity_mPa_s"]
        return str(RunName(spec["fluid"], upas(mu), int(spec["diameter_um"])))

    def _check_variants(self) -> None:
        allowed = ", ".join("analysis." + k for k in VARIANT_ANALYSIS_KEYS)
        for v, keys in self.variants.items():
            for k in keys:
                if k.startswith("analysis.") and k[9:] not in VARIANT_ANALYSIS_KEYS:
                    raise SweepError(
                        f"studies.variants.{v}: {k} cannot differ between "
                        f"variants (allowed: {allowed})"
                    )

    def analysis_only(self, variant: str) -> bool:
        """Whether a study's variant only re-analyses its point's runs."""
        return variant != "base" and all(k.startswith("analysis.") for k in self.variants[variant])

    def _aliases(self) -> dict[str, str]:
        """Study runs that are another run: an analysis-only variant's are its base's, and a
        variant whose settings equal a sweep run's (a width variant at the sweep's own
        width) reuses that run."""
        alias = {}
        sweep_runs = [r for r in self.runs if not r.startswith("study~")]
        for r in self.runs:
            name = RunName.parse(r)
            if name.study is None:
                continue
            if self.analysis_only(name.study):
                alias[r] = f"{'study~base_' if self.study_set else ''}{name.unprefixed}"
                continue
            mine = self.run_settings(r)
            for s in sweep_runs:
                if s == name.unprefixed and self.run_settings(s) == mine:
                    alias[r] = s
        return alias

    def source_run(self, run: str) -> str:
        """The run whose fields a run's profiles come from."""
        return self.alias.get(run, run)

    def point_runs(self, point: str) -> list[str]:
        return [r for r in self.runs if RunName.parse(r).point == point]

    def fields_of(self, run: str) -> str:
        return f"{self.out}/runs/{self.source_run(run)}/fields.nc"

    def reduced_of(self, run: str) -> str:
        """A run's reduced field: in reduced_data (DIR/NAME/RUN.nc, NAME the output folder's
        last part) when set, else the sweep's own."""
        if self.reduced_data:
            return os.path.join(
                self.reduced_data,
                os.path.basename(os.path.normpath(self.out)),
                f"{self.source_run(run)}.nc",
            )
        return f"{self.out}/reduced/{self.source_run(run)}.nc"

    def missing_reduced_data(self) -> list[str]:
        """The reduced fields reduced_data lacks (none when it is not set)."""
        if not self.reduced_data:
            return []
        return sorted(
            {self.reduced_of(r) for r in self.runs if not os.path.exists(self.reduced_of(r))}
        )

    def run_settings(self, name: str) -> dict:
        """The section.key -> value overrides of a run (sweep, fluid, point, study, variant),
        as grt simulate --set takes them."""
        settings = dict(self.config.get("set", {}) or {})
        run = RunName.parse(name)
        settings["grains.diameter_um"] = run.diameter
        settings["run.seed"] = run.seed
        if run.fluid == "air":
            settings.update(
                {
                    "fluid.name": AIR["name"],
                    "fluid.compressible": True,
                    "fluid.viscosity_mPa_s": AIR["viscosity_mPa_s"],
                    "fluid.density": AIR["density"],
                    "grains.density": self.config["air"]["grain_density"],
                }
            )
            settings.update(self.config["air"].get("set", {}) or {})
        else:
            liquids = self.config["liquids"]
            settings.update(
                {
                    "fluid.name": f"liquid_{run.viscosity}uPas",
                    "fluid.compressible": False,
                    "fluid.viscosity_mPa_s": run.viscosity / 1000,
                    "fluid.density": liquids["fluid_density"],
                    "grains.density": liquids["grain_density"],
                }
            )
            settings.update(liquids.get("set", {}) or {})
            for key, extra in (liquids.get("set_by_viscosity", {}) or {}).items():
                if upas(key) == run.viscosity:
                    settings.update(extra or {})
        if run.study is not None:
            settings.update(self.study_set)
            settings.update(
                {k: v for k, v in self.variants[run.study].items() if not k.startswith("analysis.")}
            )
        return settings

    def set_options(self, run: str) -> list[str]:
        """grt simulate's --set options of a run, as arguments."""
        return [a for k, v in self.run_settings(run).items() for a in ("--set", f"{k}={v}")]

    def check(self, base_config: str) -> None:
        """What needs the runs' settings: every simulated run's checked as grt simulate
        checks them (from ``base_config``), then the stages' times against their runs' ends,
        then the files reduced_data must hold."""
        from .config import load_config
        from .errors import ConfigError

        for r in self.simulated:
            try:
                load_config(
                    base_config, overrides=[f"{k}={v}" for k, v in self.run_settings(r).items()]
                )
            except ConfigError as exc:
                raise SweepError(f"run {r}: {exc}") from None
        self._check_stages()
        missing = self.missing_reduced_data()
        if missing:
            raise SweepError(
                f"reduced_data: {len(missing)} run(s) have no reduced field, e.g. "
                f"{missing[0]} (make them with the sweep itself, or drop "
                f"reduced_data)"
            )

    # -- the analysis of each run --------------------------------------------------------
    def analysis_value(self, run: str, key: str, default):
        """analysis.<key> of a run: its variant's, else the sweep's, else ``default``."""
        variant = RunName.parse(run).study
        if variant is not None and f"analysis.{key}" in self.variants[variant]:
            return self.variants[variant][f"analysis.{key}"]
        return self.analysis.get(key, default)

    def profile_options(self, run: str, alt: str | None = None) -> list:
        """grt profiles' options of a run (alt: one of its alternative analyses)."""

        def value(key, default):
            if alt is not None and key in self.systematics[alt][1]:
                return self.systematics[alt][1][key]
            return self.analysis_value(run, key, default)

        cell = value("cell_d", None)
        return [
            "--band",
            value("band_d", defaults.BAND),
            "--threshold",
            value("threshold", defaults.THRESHOLD),
        ] + (["--cell", cell] if cell is not None else [])

    def reduce_below(self) -> float:
        """grt reduce --below: the reduced window reaches past the widest band analysed."""
        bands = [self.analysis.get("band_d", defaults.BAND)] + self.systematic_bands
        return max([defaults.WINDOW_BELOW] + [float(b) + REDUCE_MARGIN for b in bands])

    @property
    def n_boot(self) -> int:
        return self.analysis.get("n_boot", defaults.N_BOOT)

    # -- the groups ----------------------------------------------------------------------
    def _groups(self) -> dict[str, list[str]]:
        groups = {}
        air = [p for p in self.points if p.startswith("fluid~air")]
        if air:
            groups["air"] = air
        sizes = self.config["air"]["diameters_um"]
        for name, chosen in (self.config["air"].get("subgroups", {}) or {}).items():
            missing = sorted(set(chosen) - set(sizes))
            if missing:
                raise SweepError(
                    f"air.subgroups.{name}: {missing} um are not among air.diameters_um {sizes}"
                )
            groups[f"air_{name}"] = [p for p in air if RunName.parse(p).diameter in set(chosen)]
        liquid = [p for p in self.points if p.startswith("fluid~liquid")]
        for p in liquid:
            groups[f"liquid_{RunName.parse(p).viscosity}uPas"] = [p]
        if len(liquid) > 1:
            groups["liquids"] = liquid
        return groups

    def _liquid_t_windows(self) -> dict[str, list]:
        """liquids.t_window_by_viscosity: the fit's times of one viscosity's group."""
        liquids = self.config["liquids"]
        windows = {}
        for key, window in (liquids.get("t_window_by_viscosity") or {}).items():
            if upas(key) not in {upas(m) for m in liquids["viscosities_mPa_s"]}:
                raise SweepError(
                    f"liquids.t_window_by_viscosity: {key} mPa s is not among "
                    f"liquids.viscosities_mPa_s {liquids['viscosities_mPa_s']}"
                )
            windows[f"liquid_{upas(key)}uPas"] = list(window)
        return windows

    def _check_groups(self, key: str, groups) -> None:
        for g in groups:
            if g not in self.all_groups:
                raise SweepError(
                    f"{key}: {g!r} is not a group (the groups: "
                    f"{', '.join(sorted(self.all_groups))})"
                )

    def _variant_value(self, group: str, key: str):
        """A study group's own analysis.<key> (None: not set by its variant)."""
        if group.startswith("study_"):
            return self.variants.get(group[6:], {}).get(f"analysis.{key}")
        return None

    def t_window_options(self, group: str) -> list:
        """--t-window of a group's fit: its variant's analysis.t_window, else its
        viscosity's or fluid's t_window, else analysis.t_window."""
        if group.startswith("study_"):
            fluid = "air" if self.study["point"]["fluid"] == "air" else "liquids"
        else:
            fluid = "liquids" if group.startswith("liquid") else "air"
        window = self._variant_value(group, "t_window")
        if window is None and group in self.liquid_t_windows:
            window = self.liquid_t_windows[group]
        window = (
            window
            or (self.config.get(fluid, {}) or {}).get("t_window")
            or self.analysis.get("t_window")
        )
        return ["--t-window", *window] if window else []

    def k_window_options(self, group: str) -> list:
        """--k-window of a group's fit: its variant's analysis.k_window, else the sweep's
        (none: automatic)."""
        window = self._variant_value(group, "k_window") or self.analysis.get("k_window")
        return ["--k-window", *window] if window else []

    def systematic_options(self, group: str) -> list[str]:
        """--systematic options of a group's fit: one per alternative analysis."""
        return [
            a
            for alt, (choice, _) in self.systematics.items()
            for a in (
                "--systematic",
                choice,
                *(f"{self.out}/spectra/{alt}/{p}.nc" for p in self.all_groups[group]),
            )
        ]

    def test_options(self) -> list:
        """--test-exponents of every group's fit: analysis.reference's zeta, z (and beta)."""
        ref = self.analysis.get("reference") or {}
        if "zeta" not in ref or "z" not in ref:
            return []
        values = [ref["zeta"], ref["z"]] + ([ref["beta"]] if "beta" in ref else [])
        return ["--test-exponents", *values, "--test-name", ref["name"]]

    def reference_options(self) -> list[str]:
        """grt table --reference of analysis.reference (none without it)."""
        ref = self.analysis.get("reference")
        if not ref:
            return []
        values = ",".join(f"{k}={ref[k]}" for k in ("zeta", "z", "beta") if k in ref)
        return ["--reference", f"{ref['name']}:{values}"]

    def change_options(self) -> list[str]:
        """grt table --change of every study variant: what it changes."""
        return [
            a
            for v in self.variants
            if v != "base"
            for a in (
                "--change",
                "study_{}={}".format(
                    v, ", ".join(f"{k} = {val}" for k, val in self.variants[v].items())
                ),
            )
        ]

    def scan_options(self, group: str) -> list:
        """grt windows' --k-window and --t-window options of a group of the window scan."""
        own = self.window_scan_by_group.get(group, {}) or {}
        k_windows = own.get("k_windows", self.window_scan.get("k_windows", []))
        t_windows = own.get("t_windows", self.window_scan.get("t_windows", []))
        return [a for lo, hi in k_windows for a in ("--k-window", lo, hi)] + [
            a for lo, hi in t_windows for a in ("--t-window", lo, hi)
        ]

    def resource(self, rule: str, key: str):
        """resources.<rule>.<key> of the sweep config, else :data:`RESOURCES`'s
        (``rule``: simulate or scaling; mem_mb [MB], runtime [min], threads)."""
        own = (self.config.get("resources") or {}).get(rule, {}) or {}
        return own.get(key, RESOURCES[rule][key])

    # -- figures and the companion -------------------------------------------------------
    def _check_stages(self) -> None:
        for name, stage in self.stages.items():
            if stage["run"] not in self.runs:
                raise SweepError(
                    f"stages.{name}.run: {stage['run']!r} is not a run of this "
                    f"sweep (its runs: {', '.join(self.runs[:3])}, ...; a "
                    f"study's runs are study~VARIANT_<point>_seed~S)"
                )
            t_end = self.run_settings(stage["run"]).get("run.t_end")  # (None: the base's)
            if t_end is not None and max(stage["times"]) > float(t_end):
                raise SweepError(
                    f"stages.{name}.times: {max(stage['times']):g} s is after "
                    f"the end of its run ({float(t_end):g} s)"
                )

    def companion_config(self, default_configfile: str) -> dict | None:
        """The companion's config (a second sweep made by the same command, in
        <output>_<name>), read as ``snakemake --configfile`` reads a file: the file, the
        workflow's default config merged in, and the file again over that."""
        companion = self.config.get("companion")
        if not companion:
            return None
        import yaml
        from snakemake.utils import update_config

        path = companion["configfile"]
        try:
            with open(path) as f:
                own = yaml.safe_load(f)
        except OSError as exc:
            raise SweepError(
                f"companion.configfile: cannot read {path!r} ({exc.strerror}; "
                f"the path is relative to the working directory)"
            ) from None
        if not isinstance(own, dict):
            raise SweepError(
                f"companion.configfile: {path} is not a mapping of sweep keys (config/config.yaml)"
            )
        if "companion" in own:
            raise SweepError(
                f"companion.configfile: {path} has a companion of its own (one level only)"
            )
        merged = copy.deepcopy(own)
        with open(default_configfile) as f:
            update_config(merged, yaml.safe_load(f))
        update_config(merged, own)
        merged["output"] = f"{os.path.normpath(self.out)}_{companion['name']}"
        if self.reduced_data:
            merged["reduced_data"] = self.reduced_data
        return merged
