# The size question in the experiment's own cell (docs/reproduction.md, "The experiment's
# cell"): 80, 140 and 210 um polystyrene in air in the cell of config/experiment.yaml in units
# of d (400 d x 486 d, a 340 d pack over a 146 d gap, ~140,000 grains; the paper's cells
# scale with d), periodic in x without plates, one seed each, to 0.3 s. Do the fronts, the
# fingers and the spectra collapse in units of d at that scale, as they do in the 200 d cells?
# The 140 um run is config/experiment.yaml's periodic seed 0 (the same settings, so its
# reduced field in data/paper/experiment_sizes/ is a link to that one).
#   snakemake --cores 2 --configfile config/experiment_sizes.yaml
#   snakemake --cores 2 --configfile config/experiment_sizes.yaml --config reduced_data=data/paper
# Keys: config/config.yaml.
base_config: config/example.yaml
output: results/experiment_sizes
set:
  domain.width_d: 400
  domain.height_d: 486
  domain.pack_height_d: 340
  domain.periodic_x: true
  output.field_interval: 0.005
  output.analysis_cell: 0.5
  # config/experiment.yaml's periodic variant: no plates (their friction and the gap's flow
  # off; the redirection and the gap, set as there, act on nothing without them)
  plates.friction: 0
  plates.redirection: 0.5
  plates.gap_flow: false
seeds: 1
air:
  diameters_um: [80, 140, 210]
  grain_density: 1050
  set:
    run.t_end: 0.3
  # the experiment's 1 mm gap in units of d, as config/experiment.yaml sets it
  set_by_diameter:
    "80": {plates.gap_d: 12.5}
    "140": {plates.gap_d: 7.14}
    "210": {plates.gap_d: 4.76}
  # the paper's window, inside which each run is used over its living front only
  t_window: [0.03, 0.23]
liquids:
  viscosities_mPa_s: []
  diameter_um: 140
analysis:
  cell_d: 1
  t_window: null       # (air.t_window above)
  dependence: {band_d: [5, 20], cell_d: [0.5]}
  k_window: null
  seed_scatter: []
  size_times: [0.05, 0.1, 0.15, 0.2, 0.25]
  reference: {name: paper, zeta: 0.75, z: 1.0, beta: 0.75}
resources:
  simulate: {threads: 1, mem_mb: 6000, runtime: 1440}
  scaling: {mem_mb: 6000, runtime: 60}
