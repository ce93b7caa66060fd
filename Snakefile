# granular-rt: from one command to the exponent table and the master-curve figures.
#   snakemake --cores 2                               (the default sweep, config/config.yaml)
#   snakemake --cores 2 --configfile config/smoke.yaml
from snakemake.utils import min_version

min_version("9.0")


configfile: "config/config.yaml"


include: "workflow/rules/common.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/analyze.smk"
include: "workflow/rules/figures.smk"


rule all:
    input:
        expand("{out}/tables/exponents.{ext}", out=OUT, ext=["csv", "md", "tex"]),
        expand("{out}/figures/master_{group}.png", out=OUT, group=GROUPS),
        expand("{out}/figures/snapshots/{run}.png", out=OUT, run=SIMULATED),
        expand("{out}/figures/size_invariance_{group}.png", out=OUT, group=SIZE_GROUPS),
        expand("{out}/figures/sizes_{group}.png", out=OUT, group=SIZE_GROUPS),
        expand("{out}/tables/sensitivity.{ext}", out=OUT, ext=["csv", "md", "tex"])
        if STUDY_GROUPS else [],
        expand("{out}/tables/windows_{group}.md", out=OUT,
               group=WINDOW_SCAN.get("groups", [])),
