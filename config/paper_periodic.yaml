# The paper's air sweep without side walls (docs/reproduction.md): the four grain sizes,
# three seeds, cells 200 d wide periodic in x, to 0.25 s, and a 400 d study for 210 um. With
# side walls our pack slides down them as a plug from ~0.11 s; without them the front lasts
# to ~0.2 s, the paper's window. A run takes 2,840 s (210 um) to 6,062 s (80 um) of one core.
#   snakemake --cores 2 --configfile config/paper_periodic.yaml
# (config/paper.yaml makes it as its companion). Keys: config/config.yaml. The coupling is
# the default (the trend predictor: within 1.0 +- 0.3 % of a solve at every step,
# docs/fluid.md).
base_config: config/example.yaml
output: results/paper_periodic
set:
  domain.width_d: 200
  domain.height_d: 245
  domain.pack_height_d: 125
  domain.periodic_x: true
  output.field_interval: 0.005
  # fields at half-diameter cells: the analysis re-bins them to 1 d (analysis.cell_d) and
  # the systematic error compares both cells on the same runs
  output.analysis_cell: 0.5
seeds: 3
air:
  diameters_um: [80, 140, 210, 570]
  grain_density: 1050
  set:
    run.t_end: 0.25
  # from the fingers' detachment to where the 100 d periodic probe kept its front (docs/
  # reproduction.md); the window scan below moves both ends
  t_window: [0.03, 0.23]
  subgroups: {fingering: [80, 140, 210]}
liquids:
  viscosities_mPa_s: []
  diameter_um: 140
analysis:
  cell_d: 1            # blocks of 2 x 2 of the runs' 0.5 d cells
  t_window: null       # (air.t_window above)
  dependence: {band_d: [5, 20], cell_d: [0.5]}   # (config/paper.yaml)
  k_window: null          # zeta_s from 3 k_c(t) to the cut (config/paper.yaml)
  seed_scatter: [air_fingering, air]   # tables/seeds_*: each seed alone, and the scatter
  size_times: [0.05, 0.1, 0.15, 0.2]
  reference: {name: paper, zeta: 0.75, z: 1.0, beta: 0.75}
  window_scan:
    groups: [air_fingering, air]
    k_windows: [[0.3, 1.05], [0.2, 1.05]]   # (the cut at 1 d cells: d k 1.05)
    t_windows: [[0.03, 0.1], [0.03, 0.16], [0.03, 0.23], [0.05, 0.23]]
# a periodic cell 400 d wide (the paper's are 350-400 d) for the 210 um air: does the
# spectrum's low-k part flatten as the cell holds more fingers? Two seeds (a run is ~51,000
# grains, 1-2 h of one core), against the sweep's three 200 d runs of the same size.
studies:
  point: {fluid: air, diameter_um: 210}
  seeds: 2
  variants:
    width400: {domain.width_d: 400}
resources:
  simulate: {threads: 1, mem_mb: 4000, runtime: 1440}
  scaling: {mem_mb: 4000, runtime: 60}
