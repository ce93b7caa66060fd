# The experiment's own cell (docs/reproduction.md, "The experiment's cell"): the Hele-Shaw
# cell of Vinningland et al. (2007) for 140 um polystyrene in air, 56 mm wide, 68 mm tall
# and 1 mm deep, in units of d: 400 d x 486 d. Its pack: 1.12 million grains settled in
# it (MFIX-Exa's granular Rayleigh-Taylor benchmark of that experiment), at a random
# packing fraction of 0.60, fill 1.12e6 (pi/6) d^3 / (0.60 x 56 mm x 1 mm) = 47.9 mm =
# 342 d of the cell: a pack 340 d thick over a 146 d gap. Two variants, three seeds each:
# closed by side walls with the plates of config/hele_shaw.yaml (the sweep: mu_p 0.16, a
# 1 mm gap, the gap's flow), and periodic in x without plates (the study's variant
# periodic, the paper's own model as config/paper_periodic.yaml runs it). ~140,000 grains
# a run, to 0.3 s: hours of one core each.
#   snakemake --cores 2 --configfile config/experiment.yaml
#   snakemake --cores 2 --configfile config/experiment.yaml --config reduced_data=data/paper
# Keys: config/config.yaml.
base_config: config/example.yaml
output: results/experiment
set:
  domain.width_d: 400
  domain.height_d: 486
  domain.pack_height_d: 340
  domain.periodic_x: false
  output.field_interval: 0.005
  output.analysis_cell: 0.5
  # the plates of config/hele_shaw.yaml: glass, mu_p 0.16 (glass beads on dry glass), the
  # Janssen redirection 0.5, the pore gas's flow in the gap; the gap: 1 mm / d
  # (air.set_by_diameter)
  plates.friction: 0.16
  plates.redirection: 0.5
  plates.gap_flow: true
seeds: 3
air:
  diameters_um: [140]
  grain_density: 1050
  set:
    run.t_end: 0.3
  # the cell's 1 mm gap in units of d (12.5 d at 80 um, 4.76 d at 210 um)
  set_by_diameter:
    "140": {plates.gap_d: 7.14}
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
  seed_scatter: [air, study_periodic]
  size_times: [0.05, 0.1, 0.15, 0.2, 0.25]
  reference: {name: paper, zeta: 0.75, z: 1.0, beta: 0.75}
  # do zeta, z and kappa stop moving as the window's end moves out (inside the fronts'
  # lives: each run's own window bounds these)?
  window_scan:
    groups: [air, study_periodic]
    k_windows: [[0.3, 1.05]]
    t_windows: [[0.03, 0.1], [0.03, 0.13], [0.03, 0.16], [0.03, 0.2], [0.03, 0.23], [0.03, 0.3]]
# the same cell periodic in x, without plates: three seeds
studies:
  point: {fluid: air, diameter_um: 140}
  seeds: 3
  in_exponents: true   # a system of its own: its row in tables/exponents, with the verdict
  variants:
    periodic: {domain.periodic_x: true, plates.friction: 0, plates.gap_flow: false}
stages:
  experiment:
    run: fluid~air_viscosity~18_diameter~140_seed~0
    times: [0.05, 0.1, 0.15, 0.2, 0.25, 0.3]
  experiment_periodic:
    run: study~periodic_fluid~air_viscosity~18_diameter~140_seed~0
    times: [0.05, 0.1, 0.15, 0.2, 0.25, 0.3]
resources:
  simulate: {threads: 1, mem_mb: 6000, runtime: 1440}
  scaling: {mem_mb: 6000, runtime: 60}
