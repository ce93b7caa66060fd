# The paper's sweep (docs/reproduction.md): air at four grain sizes, glass in three
# liquids, three seeds. Cells 200 d wide (the paper's are 350-400 d; the width study below
# tests that the exponents do not depend on it), a pack 125 d thick over a 120 d gap:
# ~25,600 grains a run, 45 min to 2 h of one core each on the project's 2-core machine.
#   snakemake --cores 2 --configfile config/paper.yaml
#   snakemake --profile profiles/slurm --configfile config/paper.yaml   (a cluster)
# Keys: config/config.yaml.
base_config: config/example.yaml
output: results/paper
set:
  domain.width_d: 200
  domain.height_d: 245
  domain.pack_height_d: 125
  output.field_interval: 0.005
  # fields at half-diameter cells: the analysis re-bins them to 1 d (analysis.cell_d) and
  # the systematic error compares both cells on the same runs
  output.analysis_cell: 0.5
  domain.periodic_x: false   # side walls (config/config.yaml's cells are periodic)
seeds: 3
air:
  diameters_um: [80, 140, 210, 570]
  grain_density: 1050
  set:
    run.t_end: 0.12              # (the paper analyses t <= 0.23 s; docs/reproduction.md)
  # the scaling fit's times: from the fingers' detachment (~0.03 s) to the pack's sliding
  # down the side walls (~0.11 s)
  t_window: [0.03, 0.1]
  # a second air group without 570 um, whose pack falls as a slab instead of fingering in
  # our model (docs/reproduction.md): the group air_fingering
  subgroups: {fingering: [80, 140, 210]}
liquids:
  viscosities_mPa_s: [0.018, 0.073, 0.9]
  diameter_um: 140
  grain_density: 2500
  fluid_density: 1000
  # the liquids follow the seepage force's trend between solves, with the force-change bound
  # that keeps them within error of a solve at every step (docs/fluid.md): 3x fewer solves
  # than holding it at the same accuracy
  set:
    numerics.coupling_predictor: trend
    numerics.coupling_max_force_change: 0.003
  # durations grow with the viscosity: in the 0.9 mPa s liquid the pack permeates at
  # u_D = kappa drho g / mu = 1.7 d/s, fingers appear only at ~0.25 s and rain ~60 d into
  # the gap by 0.37 s (a 100 d probe, docs/reproduction.md)
  # the scaling fit's times per viscosity, from the fingers' formation to the front's end:
  # in the 0.018 mPa s liquid fingers form by 40 ms and the pack, like the air runs',
  # channels along the side walls from ~0.1 s; in the 0.073 mPa s one the front starts to
  # rise at 0.06 s and jumps from 0.13 s as the pack slides (seed 1); in the 0.9 mPa s one
  # fingers appear at ~0.25 s and the pack collapses from ~0.44 s (docs/reproduction.md)
  t_window_by_viscosity:
    "0.018": [0.04, 0.1]
    "0.073": [0.06, 0.13]
    "0.9": [0.25, 0.44]
  set_by_viscosity:
    "0.018":
      run.t_end: 0.12
      output.field_interval: 0.005
    "0.073":
      # its fingers cross the gap by 0.13 s and the pack has fallen by ~0.27 s (seed 1, run
      # to 0.4 s first; the spectra use the times all seeds have)
      run.t_end: 0.2
      output.field_interval: 0.01
    "0.9":
      # fingers rain into the gap from ~0.3 s and the pack collapses from ~0.44 s, when its
      # falling grains outrun the soft contacts (seed 1 stopped at 0.482 s on a 5 % d
      # overlap); seed 2 was extended to 0.52 s (docs/reproduction.md)
      run.t_end: 0.48
      output.field_interval: 0.02
      contact.impact_speed: 0.1  # grains stay slow in the viscous liquid (config/paper/)
# The width study and the sensitivity study (docs/reproduction.md): variants of the 140 um
# air point, in cells 100 d wide (the width variants test that choice), two seeds each.
studies:
  point: {fluid: air, diameter_um: 140}
  set: {domain.width_d: 100}
  seeds: 2
  variants:
    width200: {domain.width_d: 200}            # = the sweep's own runs (reused)
    width400: {domain.width_d: 400}
    heleshaw: {fluid.porosity_mapping: hele_shaw}
    carmankozeny: {fluid.permeability_closure: carman_kozeny}
    cell1p5: {numerics.pressure_cell: 1.5}
    cell4: {numerics.pressure_cell: 4}
    stiff: {contact.overlap_target: 0.002}     # k_n from a 0.2 % d overlap (default 0.5 %)
    friction03: {contact.friction: 0.3}
    poly02: {grains.polydispersity: 0.2}
    # past 0.12 s: with side walls the pack slides down them as a plug and collapses
    # (docs/reproduction.md); without them (periodic in x), does it stay up?
    long: {run.t_end: 0.25}
    periodic: {domain.periodic_x: true, run.t_end: 0.25}
analysis:
  cell_d: 1            # the profiles' cells: blocks of 2 x 2 of the runs' 0.5 d cells
  t_window: null       # (each fluid's own, above)
  # the same runs with another observable (docs/analysis.md): bands of half and twice the
  # height, the runs' own 0.5 d cells; each group fitted with each (tables/dependence.md)
  dependence: {band_d: [5, 20], cell_d: [0.5]}
  # zeta_s's window in d k: null = from 3 k_c(t) (the collapse's crossover) to the cut at
  # wavelengths of 6 analysis cells (d k = 1.05); the window scan below also fits fixed ones
  k_window: null
  # tables/seeds_*: each seed alone, and the scatter
  seed_scatter: [air_fingering, air, liquid_18uPas, liquid_73uPas, liquid_900uPas]
  size_times: [0.05, 0.1]
  # tested against every group, and set beside ours in tables/exponents.md
  reference: {name: paper, zeta: 0.75, z: 1.0, beta: 0.75}
  # how the exponents move with the fit window (air, and the least viscous liquid): its start
  # in time (the first fingers detach at ~0.03 s, the front rises from ~0.04 s); the k
  # windows move the slope's zeta only
  window_scan:
    groups: [air_fingering, air, liquid_18uPas]
    k_windows: [[0.3, 1.05], [0.2, 1.05], [0.4, 1.05]]   # (the cut at 1 d cells: d k 1.05)
    t_windows: [[0.005, 0.1], [0.02, 0.1], [0.03, 0.1], [0.04, 0.1], [0.05, 0.1]]
    # windows of their own: the liquids' times without their early stage
    by_group:
      liquid_73uPas: {t_windows: [[0.01, 0.13], [0.04, 0.13], [0.06, 0.13]]}
      liquid_900uPas: {t_windows: [[0.02, 0.44], [0.2, 0.44], [0.3, 0.44]]}
# Runs at chosen times (docs/reproduction.md; figures/stages/NAME.png): the stages of the
# longer study runs, seed 0, with side walls (the variant long) and periodic in x
# (periodic), and those of the two more viscous liquids
stages:
  walled_early:
    run: study~long_fluid~air_viscosity~18_diameter~140_seed~0
    times: [0.03, 0.05, 0.075, 0.1]
  walled_late:
    run: study~long_fluid~air_viscosity~18_diameter~140_seed~0
    times: [0.1, 0.13, 0.16, 0.19, 0.22, 0.25]
  periodic:
    run: study~periodic_fluid~air_viscosity~18_diameter~140_seed~0
    times: [0.05, 0.1, 0.13, 0.16, 0.19, 0.21]
  # the 0.073 mPa s liquid, seed 1: fingers cross the gap, then the pack slides from 0.13 s
  liquid_73uPas:
    run: fluid~liquid_viscosity~73_diameter~140_seed~1
    times: [0.05, 0.1, 0.13, 0.16, 0.2]
  # the 0.9 mPa s liquid, seed 1: the front still, then dilute clouds, then the collapse
  liquid_900uPas:
    run: fluid~liquid_viscosity~900_diameter~140_seed~1
    times: [0.2, 0.3, 0.38, 0.46]
# The paper's air sweep without side walls (config/paper_periodic.yaml), made by the same
# command: its tables and figures in results/paper_periodic/
companion: {name: periodic, configfile: config/paper_periodic.yaml}
resources:
  simulate: {threads: 1, mem_mb: 4000, runtime: 1440}
  scaling: {mem_mb: 4000, runtime: 60}
