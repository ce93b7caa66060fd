# snakemake --profile profiles/slurm : a SLURM cluster through the executor plugin
#   pip install -e ".[cluster]"          (snakemake-executor-plugin-slurm)
# Per-rule resources: threads (-> cpus_per_task), mem_mb and runtime [min] below; the sweep
# config's `resources:` section sets simulate's and scaling's (config/paper.yaml: one thread,
# 4 GB, 24 h per run). Set your account and partition with
#   --default-resources slurm_account=ACCOUNT slurm_partition=PARTITION mem_mb=1000 runtime=10
# (a --default-resources on the command line replaces the one below)
# A cluster on this machine to try it: profiles/slurm/local-cluster.sh (docs/workflow.md).
executor: slurm
jobs: 100
rerun-incomplete: true
retries: 1
latency-wait: 60
# every rule's memory [MB] and time [min] unless set here or by the rule (simulate and
# scaling, windows and seeds take the sweep config's resources: section)
default-resources:
  mem_mb: 1000
  runtime: 10
set-resources:
  reduce: {mem_mb: 2000}
  size_snapshots: {mem_mb: 2000}
  exponents: {mem_mb: 500, runtime: 5}
  fronts: {mem_mb: 500, runtime: 5}
  sensitivity: {mem_mb: 500, runtime: 5}
  dependence: {mem_mb: 500, runtime: 5}
  companion_reduce: {mem_mb: 2000}
  companion_size_snapshots: {mem_mb: 2000}
  companion_exponents: {mem_mb: 500, runtime: 5}
  companion_fronts: {mem_mb: 500, runtime: 5}
  companion_sensitivity: {mem_mb: 500, runtime: 5}
  companion_dependence: {mem_mb: 500, runtime: 5}
