# snakemake --profile profiles/default : a laptop or a workstation
cores: 2
rerun-incomplete: true
keep-going: false
printshellcmds: false
latency-wait: 5
retries: 1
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
