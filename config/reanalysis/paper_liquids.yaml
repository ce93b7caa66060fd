# The liquids of config/paper.yaml alone, from the reduced fields of data/paper/
# (docs/reproduction.md, "The liquids"): no air, no studies, no stages, no companion.
#   snakemake --cores 2 --configfile config/paper.yaml config/reanalysis/paper_liquids.yaml \
#     --config reduced_data=data/paper
output: results/reanalysis_liquids/paper   # (the last part names data/paper/paper/)
air: {diameters_um: [], subgroups: null}
studies: null
stages: null
companion: null
analysis:
  seed_scatter: [liquid_18uPas, liquid_73uPas, liquid_900uPas]
  window_scan: {groups: [liquid_18uPas]}
