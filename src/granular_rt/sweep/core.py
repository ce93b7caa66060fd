"""A sweep's runs, aliases and groups, and the checks that they fit together."""

from __future__ import annotations

import copy
import os

from ..config import AIR
from ..errors import SweepError
from .checks import NAMED_SETTINGS, VARIANT_ANALYSIS_KEYS, check_output, set_blocks, whole
from .names import RunName, tag, upas
from .options import JobOptions

__all__ = ["Sweep"]


class Sweep(JobOptions):
    """The runs, groups and job options of one sweep config (checked against the schema)."""

    def __init__(self, config: dict):
        self.config = config
        check_output(config["output"])
        self._check_named_settings()
        self.out = config["output"]
        self.analysis = config.get("analysis", {}) or {}
        self.reduced_data = config.get("reduced_data")
        self.study = config.get("studies") or {}
        self.study_set = self.study.get("set", {}) or {}
        variants = dict(self.study.get("variants", {}) or {})
        # with studies.set the base is a variant of its own, with runs of its own
        self.variants = {"base": {}, **variants} if self.study_set else variants
        self._check_variants()
        self._check_set_by_diameter()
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
        dependence = self.analysis.get("dependence") or {}
        self.dependence_bands = list(dependence.get("band_d", []) or [])
        # the same runs with another observable: ALT -> (choice, analysis overrides)
        self.dependences = {
            f"{choice}{tag(v)}": (choice, {key: v})
            for key, choice in (("band_d", "band"), ("cell_d", "cell"))
            for v in dependence.get(key, []) or []
        }
        self.groups, fluids = self._groups()
        by_viscosity = self._liquid_t_windows()
        # groups whose points differ in grain size: the size-invariance figures
        self.size_groups = [g for g in ("air",) if len(self.groups.get(g, [])) > 1]
        self.study_groups = {}
        variant_of, viscosity_of = {}, {}  # study group -> its variant, its point's liquid
        if self.study:
            if not self.study_set:
                self.study_groups["study_base"] = [self.study_base]
            for v in self.variants:
                self.study_groups[f"study_{v}"] = [f"study~{v}_{self.study_base}"]
                variant_of[f"study_{v}"] = v
            study_fluid = "air" if self.study["point"]["fluid"] == "air" else "liquids"
            fluids |= {g: study_fluid for g in self.study_groups}
            # (a study of a liquid's point takes that viscosity's window where it has one)
            point = RunName.parse(self.study_base)
            viscosity_group = f"liquid_{point.viscosity}uPas"
            if point.fluid != "air" and viscosity_group in by_viscosity:
                by_viscosity |= {g: by_viscosity[viscosity_group] for g in self.study_groups}
                viscosity_of = dict.fromkeys(self.study_groups, viscosity_group)
        self.all_groups = {**self.groups, **self.study_groups}
        # the groups of tables/exponents: the sweep's, and with studies.in_exponents each
        # variant's (a base without studies.set is a point of the sweep's groups already)
        self.exponent_groups = list(self.groups)
        if self.study.get("in_exponents", False):
            self.exponent_groups += [
                g for g in self.study_groups if self.study_set or g != "study_base"
            ]
        self.variant_of = variant_of
        self.t_window_layers = {
            g: self._t_window_layers(
                viscosity_of.get(g, g), fluids[g], variant_of.get(g), by_viscosity.get(g)
            )
            for g in self.all_groups
        }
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
    def _check_named_settings(self) -> None:
        """What a run's name says is what it runs: no ``set:`` touches a named setting, each
        diameter and viscosity is a whole number of the name's units, no point twice."""
        for where, block in set_blocks(self.config):
            for key in block:
                part = NAMED_SETTINGS.get(str(key).strip())
                if part is not None:
                    raise SweepError(
                        f"{where}: {key} is set by each run's name (its {part}); "
                        "choose it with the sweep's lists, not with set"
                    )
        air = self.config["air"]
        sizes = [whole(d, "air.diameters_um", "um") for d in air["diameters_um"]]
        twice = sorted({d for d in sizes if sizes.count(d) > 1})
        if twice:
            raise SweepError(f"air.diameters_um: {twice[0]} um is listed twice")
        liquids = self.config["liquids"]
        whole(liquids["diameter_um"], "liquids.diameter_um", "um")
        for mu in liquids["viscosities_mPa_s"]:
            whole(mu, "liquids.viscosities_mPa_s", "uPa s (0.001 mPa s)", 1000.0)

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
            for key, extra in (self.config["air"].get("set_by_diameter", {}) or {}).items():
                if int(key) == run.diameter:  # (keys checked in __init__)
                    settings.update(extra or {})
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
        from ..config import load_config
        from ..errors import ConfigError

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

    def _check_set_by_diameter(self) -> None:
        """air.set_by_diameter's keys must be sizes of air.diameters_um."""
        air = self.config.get("air") or {}
        sizes = air.get("diameters_um", [])
        for key in air.get("set_by_diameter", {}) or {}:
            try:
                size = int(key)
            except (TypeError, ValueError):
                size = None
            if size not in sizes or str(size) != str(key).strip():
                raise SweepError(
                    f"air.set_by_diameter: {key!r} is not among air.diameters_um {sizes} (keys "
                    "are grain diameters in um)"
                )

    # -- the groups ----------------------------------------------------------------------
    def _groups(self) -> tuple[dict[str, list[str]], dict[str, str]]:
        """The sweep's groups (name -> points) and each one's fluid section (air, liquids)."""
        groups, fluids = {}, {}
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
        fluids |= {g: "air" for g in groups}
        liquid = [p for p in self.points if p.startswith("fluid~liquid")]
        for p in liquid:
            groups[f"liquid_{RunName.parse(p).viscosity}uPas"] = [p]
        if len(liquid) > 1:
            groups["liquids"] = liquid
        fluids |= {g: "liquids" for g in groups if g not in fluids}
        return groups, fluids

    def _check_groups(self, key: str, groups) -> None:
        for g in groups:
            if g not in self.all_groups:
                raise SweepError(
                    f"{key}: {g!r} is not a group (the groups: "
                    f"{', '.join(sorted(self.all_groups))})"
                )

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
