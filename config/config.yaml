# The default sweep: `snakemake --cores 2` runs the whole chain (simulations, profiles,
# spectra, exponents, figures) at small sizes in a few minutes on a 2-core laptop.
# The paper's sweep is config/paper.yaml (issue 7; hours, meant for a cluster).

# run configuration every sweep point starts from (grt simulate's CONFIG.yaml)
base_config: config/example.yaml
# folder of all results (runs/, profiles/, spectra/, scaling/, tables/, figures/, logs/)
output: results
# overrides applied to every run (section.key: value, as grt simulate --set)
set:
  domain.width_d: 100         # cell width [d]
  domain.height_d: 80         # cell height [d]
  domain.pack_height_d: 30    # settled pack height [d]
  run.t_end: 0.06             # [s] simulated after the release
  output.field_interval: 0.003  # [s] between records of fields.nc
  output.analysis_cell: 0.5     # [d] cells of the fields' solid fraction
# replicates per parameter point: seeds 0 .. seeds - 1
seeds: 2
# grains falling in air (compressible), polystyrene
air:
  diameters_um: [80, 140, 210, 570]   # grain diameters [um], 50-570
  grain_density: 1050                 # [kg/m3]
# glass grains in liquids of water density (incompressible)
liquids:
  viscosities_mPa_s: [0.018, 0.073, 0.9]  # [mPa s], 0.018-0.9
  diameter_um: 140                        # [um]
  grain_density: 2500                     # [kg/m3]
  fluid_density: 1000                     # [kg/m3]
# the analysis
analysis:
  band_d: 10          # band under the detachment front [d]
  cell_d: 1           # analysis cell [d]: a multiple of output.analysis_cell; null = it
  threshold: 0.5      # front: fraction of the pack's solid fraction
  # the same runs analysed otherwise, each an entry of every exponent's systematic error
  systematics: {band_d: [5, 20], cell_d: [0.5]}
  k_window: [0.2, 1.0]  # the zeta slope's window in d k; null = from 3 k_c to the cut
  t_window: null      # [lo, hi] s: the times the scaling fit uses; null = all
  n_boot: 50          # bootstrap resamples for the errors
  size_times: [0.02, 0.05]  # [s] rows of figures/sizes_air.png (all grain sizes side by side)
  # published values: tested against every group, set beside ours in tables/exponents.md
  reference: {name: paper, zeta: 0.75, z: 1.0, beta: 0.75}
# studies: variants of one point, each a row of tables/sensitivity.* (none here; see
# config/paper.yaml):
# studies:
#   point: {fluid: air, diameter_um: 140}   # a point of the sweep above
#   set: {domain.width_d: 100}              # overrides of the study's base and all variants
#   seeds: 2                                # runs per variant
#   variants:                               # NAME -> overrides; analysis.band_d and
#     heleshaw: {fluid.porosity_mapping: hele_shaw}   # analysis.threshold only re-analyse
#     band5: {analysis.band_d: 5}
# per-rule resources (threads, mem_mb, runtime [min]); used by the SLURM profile
resources:
  simulate: {threads: 1, mem_mb: 2000, runtime: 60}
