# snakemake --profile profiles/slurm : a SLURM cluster through the executor plugin
#   pip install snakemake-executor-plugin-slurm
# Per-rule resources come from the rules (threads, mem_mb, runtime [min]; the sweep config's
# `resources:` section sets simulate's). Set your account and partition below or with
# --default-resources slurm_account=... slurm_partition=...
executor: slurm
jobs: 100
rerun-incomplete: true
retries: 1
latency-wait: 60
default-resources:
  mem_mb: 2000
  runtime: 60
set-resources:
  simulate:
    mem_mb: 4000
    runtime: 600
    cpus_per_task: 1
  scaling:
    mem_mb: 4000
    runtime: 60
