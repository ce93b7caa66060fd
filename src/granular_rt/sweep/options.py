"""The options of a sweep's jobs: each profile's band, threshold and cell, each fit's
windows, the observable's other analyses (dependence) and reference test, each rule's
resources (the methods :class:`~granular_rt.sweep.Sweep` inherits)."""

from __future__ import annotations

from ..analysis.options import OPTIONS
from ..errors import SweepError
from .names import RunName, upas

__all__ = ["JobOptions", "RESOURCES", "REDUCE_MARGIN"]

# rows a reduced field keeps over the widest band analysed [d]
REDUCE_MARGIN = 5.0
# the resources of the rules whose cost grows with the sweep's runs, unless its config's
# resources: section sets them (every other rule's come from the profiles); a run may take
# 1 + resubmits jobs of `runtime` minutes, each continuing from the checkpoint the last one
# wrote when its time limit stopped it
RESOURCES = {
    "simulate": {"threads": 1, "mem_mb": 2000, "runtime": 60, "resubmits": 3},
    "scaling": {"mem_mb": 2000, "runtime": 30},
}


class JobOptions:
    """The per-job options of a :class:`~granular_rt.sweep.Sweep` (which sets the
    attributes these read: analysis, variants, variant_of, dependences, study,
    t_window_layers, ...)."""

    def analysis_value(self, run: str, key: str, default):
        """analysis.<key> of a run: its variant's, else the sweep's, else ``default``."""
        variant = RunName.parse(run).study
        if variant is not None and f"analysis.{key}" in self.variants[variant]:
            return self.variants[variant][f"analysis.{key}"]
        return self.analysis.get(key, default)

    def profile_options(self, run: str, alt: str | None = None) -> list:
        """grt profiles' options of a run (alt: one of its alternative analyses)."""

        def value(key, default):
            if alt is not None and key in self.dependences[alt][1]:
                return self.dependences[alt][1][key]
            return self.analysis_value(run, key, default)

        cell = value("cell_d", None)
        return [
            "--band",
            value("band_d", OPTIONS.band_d),
            "--threshold",
            value("threshold", OPTIONS.threshold),
        ] + (["--cell", cell] if cell is not None else [])

    def reduce_below(self) -> float:
        """grt reduce --below: the reduced window reaches past the widest band analysed."""
        bands = [self.analysis.get("band_d", OPTIONS.band_d)] + self.dependence_bands
        return max([OPTIONS.window_below] + [float(b) + REDUCE_MARGIN for b in bands])

    @property
    def n_boot(self) -> int:
        return self.analysis.get("n_boot", OPTIONS.n_boot)

    def _variant_value(self, group: str, key: str):
        """A study group's own analysis.<key> (None: not set by its variant)."""
        variant = self.variant_of.get(group)
        return None if variant is None else self.variants[variant].get(f"analysis.{key}")

    def _t_window_layers(self, group, fluid, variant, by_viscosity) -> list[tuple[str, list]]:
        """(key, window) of the settings that may give a group's fit its times, the most
        specific first: the study variant's analysis.t_window, the viscosity's
        liquids.t_window_by_viscosity, the fluid's air.t_window or liquids.t_window, then
        analysis.t_window; null entries are left out."""
        layers = [
            (
                f"studies.variants.{variant}.analysis.t_window",
                self.variants[variant].get("analysis.t_window") if variant else None,
            ),
            (f"liquids.t_window_by_viscosity ({group})", by_viscosity),
            (f"{fluid}.t_window", (self.config.get(fluid) or {}).get("t_window")),
            ("analysis.t_window", self.analysis.get("t_window")),
        ]
        return [(key, list(w)) for key, w in layers if w]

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

    def t_window(self, group: str) -> tuple[list | None, str | None]:
        """The times [s] a group's fit uses and the key that sets them: the first of its
        :attr:`t_window_layers` (the variant's, the viscosity's, the fluid's, the
        analysis's), or (None, None): every time of the runs' living fronts."""
        layers = self.t_window_layers[group]
        return (layers[0][1], layers[0][0]) if layers else (None, None)

    def t_window_options(self, group: str) -> list:
        """--t-window of a group's fit (:meth:`t_window`)."""
        window, _ = self.t_window(group)
        return ["--t-window", *window] if window else []

    def k_window_options(self, group: str) -> list:
        """--k-window of a group's fit: its variant's analysis.k_window, else the sweep's
        (none: automatic)."""
        window = self._variant_value(group, "k_window") or self.analysis.get("k_window")
        return ["--k-window", *window] if window else []

    def group_dependences(self, group: str) -> list[str]:
        """The other analyses of the observable a group is fitted with (ALT names): those
        of analysis.dependence but one that equals the group's own (a study's variant of
        the band at one of the dependence's bands)."""
        out = []
        for alt, (_, setting) in self.dependences.items():
            ((key, value),) = setting.items()
            own = self._variant_value(group, key)
            own = self.analysis.get(key, getattr(OPTIONS, key)) if own is None else own
            if own is None or float(own) != float(value):
                out.append(alt)
        return out

    def dependence_options(self, group: str) -> list[str]:
        """--dependence options of a group's fit: one per other analysis of the observable."""
        return [
            a
            for alt in self.group_dependences(group)
            for a in (
                "--dependence",
                self.dependences[alt][0],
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
        (``rule``: simulate or scaling; mem_mb [MB], runtime [min], threads, resubmits)."""
        own = (self.config.get("resources") or {}).get(rule, {}) or {}
        return own.get(key, RESOURCES[rule][key])
