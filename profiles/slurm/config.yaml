# snakemake --profile profiles/slurm : a SLURM cluster through the executor plugin
#   pip install -e ".[cluster]"          (snakemake-executor-plugin-slurm)
# Per-rule resources come from the rules: threads (-> cpus_per_task), mem_mb and runtime [min];
# the sweep config's `resources:` section sets simulate's and scaling's (config/paper.yaml: one
# thread, 4 GB, 24 h per run). Set your account and partition with
#   --default-resources slurm_account=ACCOUNT slurm_partition=PARTITION
# A cluster on this machine to try it: profiles/slurm/local-cluster.sh (docs/workflow.md).
executor: slurm
jobs: 100
rerun-incomplete: true
retries: 1
latency-wait: 60
default-resources:
  mem_mb: 2000
  runtime: 60
