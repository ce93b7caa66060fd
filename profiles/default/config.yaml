# snakemake --profile profiles/default : a laptop or a workstation
cores: 2
rerun-incomplete: true
keep-going: false
printshellcmds: false
latency-wait: 5
