# The walled sweep of config/paper.yaml (air and liquids) without its studies, from the
# reduced fields of data/paper/ (docs/reproduction.md, "Walled air", "The liquids"): no
# studies (whose 100 d runs data/paper/ does not hold), no stages, no companion.
#   snakemake --cores 2 --configfile config/paper.yaml config/reanalysis/paper.yaml \
#     --config reduced_data=data/paper
output: results/reanalysis/paper   # (the last part names data/paper/paper/)
studies: null
stages: null
companion: null
