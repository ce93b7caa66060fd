# The sweep config is checked against workflow/schemas/config.schema.yaml (which fills its
# defaults) before any job; granular_rt.sweep makes the runs, groups and every job's options
# from it, and checks what the schema cannot (names that must refer to each other, every
# run's settings as grt simulate checks them, the files reduced_data must hold).
from snakemake.utils import validate

from granular_rt.sweep import POINT_PATTERN, RUN_PATTERN, Sweep, drop_nulls

drop_nulls(config)
validate(config, "../schemas/config.schema.yaml")

SWEEP = Sweep(config)
SWEEP.check(config["base_config"])
OUT = SWEEP.out
AN = SWEEP.analysis
# a second sweep made by the same command (the Snakefile's module companion)
COMPANION_CONFIG = SWEEP.companion_config(DEFAULT_CONFIGFILE)


wildcard_constraints:
    alt=r"(band|cell)[0-9p]+",
    run=RUN_PATTERN,
    point=POINT_PATTERN,
    group=r"[A-Za-z0-9_]+",
    name=r"[A-Za-z0-9_]+",
