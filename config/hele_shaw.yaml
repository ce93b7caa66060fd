# The walled air sweep in the experiment's own cell (docs/reproduction.md, "The Hele-Shaw
# cell"): config/paper.yaml's walled cells (200 d wide, a 125 d pack over a 120 d gap) with
# the two plates of a Hele-Shaw cell, their friction on the grains and on the pore gas
# (docs/dem.md, docs/fluid.md). The three sizes that finger with walls, three seeds, to
# the paper's 0.25 s; a sensitivity study of the plates' friction and gap in 100 d cells.
#   snakemake --cores 2 --configfile config/hele_shaw.yaml
# Keys: config/config.yaml.
base_config: config/example.yaml
output: results/hele_shaw
set:
  domain.width_d: 200
  domain.height_d: 245
  domain.pack_height_d: 125
  domain.periodic_x: false
  output.field_interval: 0.005
  output.analysis_cell: 0.5
  # the plates: glass. mu_p = 0.16, the measured static friction of glass beads on dry
  # clear glass (0.6-5 mm beads, "Experimental determinations of contact friction for
  # spherical glass particles", Soils and Foundations; 0.28 flooded with water); no
  # measured value of polystyrene on glass was found (docs/dem.md). The gap: 1 mm, the
  # thin-cell benchmark's (MFIX-Exa's 56 x 68 x 1 mm granular RT cell), one cell for all
  # sizes as in an experiment: 1 mm / d (air.set_by_diameter)
  plates.friction: 0.16
  plates.redirection: 0.5
  plates.gap_flow: true
seeds: 3
air:
  diameters_um: [80, 140, 210]
  grain_density: 1050
  set:
    run.t_end: 0.25
  set_by_diameter:
    "80": {plates.gap_d: 12.5}
    "140": {plates.gap_d: 7.14}
    "210": {plates.gap_d: 4.76}
  # the frictionless walled sweep's window (config/paper.yaml), to compare like with like;
  # the window scan below runs it to the paper's 0.23 s
  t_window: [0.03, 0.1]
liquids:
  viscosities_mPa_s: []
  diameter_um: 140
analysis:
  cell_d: 1
  t_window: null       # (air.t_window above)
  dependence: {band_d: [5, 20], cell_d: [0.5]}   # (config/paper.yaml)
  k_window: null
  seed_scatter: [air]
  size_times: [0.05, 0.1, 0.15, 0.2]
  reference: {name: paper, zeta: 0.75, z: 1.0, beta: 0.75}
  window_scan:
    groups: [air]
    k_windows: [[0.3, 1.05], [0.2, 1.05]]
    t_windows: [[0.03, 0.1], [0.03, 0.16], [0.03, 0.23], [0.05, 0.23]]
# the plates' friction and gap, half and twice the sweep's (0.5 and 2 mm at 140 um), and
# the cell without plates (the frictionless walled one): variants of the 140 um point in
# 100 d cells, two seeds
studies:
  point: {fluid: air, diameter_um: 140}
  set: {domain.width_d: 100}
  seeds: 2
  variants:
    friction008: {plates.friction: 0.08}
    friction032: {plates.friction: 0.32}
    gap05mm: {plates.gap_d: 3.57}
    gap2mm: {plates.gap_d: 14.3}
    noplates: {plates.friction: 0, plates.gap_flow: false}
# the stages of a Hele-Shaw run beside those of the frictionless walled one
# (config/paper.yaml's walled_late)
stages:
  hele_shaw:
    run: fluid~air_viscosity~18_diameter~140_seed~0
    times: [0.05, 0.1, 0.13, 0.16, 0.19, 0.22, 0.25]
resources:
  simulate: {threads: 1, mem_mb: 4000, runtime: 1440}
  scaling: {mem_mb: 4000, runtime: 60}
