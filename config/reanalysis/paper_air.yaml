# The walled air sweep of config/paper.yaml alone, from the reduced fields of data/paper/
# (docs/reproduction.md, "Walled air"): no liquids, no studies, no stages, no companion.
#   snakemake --cores 2 --configfile config/paper.yaml config/reanalysis/paper_air.yaml \
#     --config reduced_data=data/paper
output: results/reanalysis/paper   # (the last part names data/paper/paper/)
liquids: {viscosities_mPa_s: [], t_window_by_viscosity: null, set_by_viscosity: null}
studies: null
stages: null
companion: null
analysis:
  seed_scatter: [air_fingering, air]
  window_scan: {groups: [air_fingering, air], by_group: null}
