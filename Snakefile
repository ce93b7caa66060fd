# granular-rt: from one command to the exponent table and the master-curve figures.
#   snakemake --cores 2                               (the default sweep, config/config.yaml)
#   snakemake --cores 2 --configfile config/smoke.yaml
from snakemake.utils import min_version

min_version("9.0")


DEFAULT_CONFIGFILE = (
    "config/config.yaml"  # under every --configfile (snakemake merges them)
)


configfile: DEFAULT_CONFIGFILE


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/analyze.smk"
include: "workflow/rules/figures.smk"


rule all:
    input:
        expand("{out}/tables/exponents.{ext}", out=OUT, ext=["csv", "md", "tex"]),
        expand("{out}/figures/master_{group}.png", out=OUT, group=SWEEP.groups),
        expand("{out}/tables/fronts.{ext}", out=OUT, ext=["csv", "md"]),
        expand("{out}/tables/dependence.{ext}", out=OUT, ext=["csv", "md"]),
        # (the figures of the fields themselves need the runs, not their reduced data)
        expand(
            "{out}/figures/snapshots/{run}.png",
            out=OUT,
            run=[] if SWEEP.reduced_data else SWEEP.simulated,
        ),
        expand(
            "{out}/figures/size_invariance_{group}.png",
            out=OUT,
            group=SWEEP.size_groups,
        ),
        expand(
            "{out}/figures/sizes_{group}.png",
            out=OUT,
            group=[] if SWEEP.reduced_data else SWEEP.size_groups,
        ),
        expand("{out}/tables/sensitivity.{ext}", out=OUT, ext=["csv", "md", "tex"])
        if SWEEP.study_groups
        else [],
        expand(
            "{out}/tables/windows_{group}.md", out=OUT, group=SWEEP.window_scan_groups
        ),
        expand("{out}/tables/seeds_{group}.md", out=OUT, group=SWEEP.seed_groups),
        expand(
            "{out}/figures/stages/{name}.png",
            out=OUT,
            name=[] if SWEEP.reduced_data else SWEEP.stages,
        ),
        # every run's reduced field (kept, to re-analyse without simulating)
        expand(
            "{out}/reduced/{run}.nc",
            out=OUT,
            run=[] if SWEEP.reduced_data else SWEEP.simulated,
        ),
        # (the companion's targets, once its module below has defined them)
        *([lambda wc: list(rules.companion_all.input)] if COMPANION_CONFIG else []),


# companion: a second sweep of its own config (config/paper.yaml's periodic cells), with all
# its rules (named companion_*) and outputs in <output>_<name>; `snakemake` with this
# config makes both sweeps' tables and figures
if COMPANION_CONFIG:

    module companion:
        snakefile:
            "Snakefile"
        config:
            COMPANION_CONFIG

    use rule * from companion as companion_*
