# The runs of config/hele_shaw.yaml that data/paper/hele_shaw/ holds, analysed from their
# reduced fields (docs/reproduction.md, "The Hele-Shaw cell"): the sweep's first two seeds
# of each size, and the whole study (seeds 0-1). No stages (they need the full fields).
#   snakemake --cores 2 --configfile config/hele_shaw.yaml config/reanalysis/hele_shaw.yaml \
#     --config reduced_data=data/paper
output: results/reanalysis/hele_shaw   # (the last part names data/paper/hele_shaw/)
seeds: 2
stages: null
