# The default sweep: `snakemake --cores 2` runs the whole chain (simulations, profiles,
# spectra, exponents, figures) in under 15 minutes on a 2-core laptop: the two air grain
# sizes of the paper's that finger and are cheapest, two seeds each, in cells periodic in x
# (no side walls for the pack to slide down: its front lasts to ~0.17 s), fitted once the
# fingers have formed. The paper's sweep is config/paper.yaml (hours; meant for a cluster).

# run configuration every sweep point starts from (grt simulate's CONFIG.yaml)
base_config: config/example.yaml
# folder of all results (runs/, reduced/, profiles/, spectra/, scaling/, tables/, figures/,
# logs/)
output: results
# reduced fields to analyse instead of simulating (DIR/NAME/RUN.nc; data/paper holds the
# paper's sweeps); null = simulate
reduced_data: null
# overrides applied to every run (section.key: value, as grt simulate --set)
set:
  domain.width_d: 100         # cell width [d]
  domain.height_d: 160        # cell height [d]
  domain.pack_height_d: 95    # settled pack height [d], over a gap of 65 d
  domain.periodic_x: true     # no side walls
  run.t_end: 0.17             # [s] simulated after the release
  output.field_interval: 0.005  # [s] between records of fields.nc
  output.analysis_cell: 0.5     # [d] cells of the fields' solid fraction
# replicates per parameter point: seeds 0 .. seeds - 1
seeds: 2
# grains falling in air (compressible), polystyrene
air:
  diameters_um: [140, 210]            # grain diameters [um], 50-570
  grain_density: 1050                 # [kg/m3]
  # subgroups: {fingering: [80, 140, 210]}   # further groups air_NAME of these sizes
  # set_by_diameter: {"140": {plates.gap_d: 7.14}}   # overrides for one size [um]
# glass grains in liquids of water density (incompressible); config/paper.yaml has three
liquids:
  viscosities_mPa_s: []                   # [mPa s], 0.018-0.9
  diameter_um: 140                        # [um]
  grain_density: 2500                     # [kg/m3]
  fluid_density: 1000                     # [kg/m3]
# the analysis (docs/analysis.md)
analysis:
  # band_d (the band under the detachment front [d]), threshold (the front, as a fraction
  # of the pack's solid fraction) and n_boot (bootstrap resamples): the package's defaults
  # unless set here (docs/config.md, "The analysis's options")
  cell_d: 1           # analysis cell [d]: a multiple of output.analysis_cell; null = it
  # the same runs with another observable (band, cell): each group fitted with each, beside
  # the nominal fit (tables/dependence.md), not in its errors
  dependence: {band_d: [5, 20], cell_d: [0.5]}
  k_window: null      # zeta_s's window in d k ([lo, hi]); null = from 3 k_c(t) to the cut
  # [lo, hi] s: the times the fit uses (the fingers have detached by 0.03 s; the front
  # is found until the pack's bubbles reach the top wall, ~0.17 s)
  t_window: [0.03, 0.16]
  size_times: [0.05, 0.1, 0.15]  # [s] rows of figures/sizes_air.png (sizes side by side)
  # published values: tested against every group, set beside ours in tables/exponents.md
  reference: {name: paper, zeta: 0.75, z: 1.0, beta: 0.75}
# studies: variants of one point, each a row of tables/sensitivity.* (none here; see
# config/paper.yaml):
# studies:
#   point: {fluid: air, diameter_um: 140}   # a point of the sweep above
#   set: {domain.width_d: 100}              # overrides of the study's base and all variants
#   seeds: 2                                # runs per variant
#   variants:                               # NAME -> overrides; analysis.band_d,
#     heleshaw: {fluid.porosity_mapping: hele_shaw}   # .cell_d, .threshold, .k_window and
#     band5: {analysis.band_d: 5}                     # .t_window only re-analyse
# per-rule resources (threads, mem_mb, runtime [min]); used by the SLURM profile
resources:
  simulate: {threads: 1, mem_mb: 2000, runtime: 60}
