# The smoke sweep (CI): the whole chain at the smallest sizes, ~1 minute on 2 cores.
# Every key is explained in config/config.yaml.
base_config: config/example.yaml
output: results/smoke
set:
  domain.width_d: 48
  domain.height_d: 40
  domain.pack_height_d: 15
  run.t_end: 0.03
  output.field_interval: 0.003
  output.analysis_cell: 0.5
  domain.periodic_x: false   # (config/config.yaml's cells are periodic)
seeds: 2
air:
  diameters_um: [140, 210]
liquids:
  viscosities_mPa_s: [0.9]
  diameter_um: 140
analysis:
  band_d: 5
  cell_d: 1
  t_window: null
  dependence: {band_d: [8], cell_d: [0.5]}
  k_window: [0.2, 1.0]   # too small a cell for the automatic window
  n_boot: 10
  seed_scatter: [air]
  size_times: [0.015, 0.03]
  window_scan:  # tables/windows_GROUP.*: the exponents over several fit windows
    groups: [air]
    k_windows: [[0.2, 1.0]]
    t_windows: [[0.0, 0.03], [0.01, 0.03]]
    by_group: {liquid_900uPas: {t_windows: [[0.01, 0.03]]}}
# one run at chosen times (figures/stages/NAME.png)
stages:
  early: {run: fluid~air_viscosity~18_diameter~140_seed~0, times: [0.01, 0.02, 0.03]}
