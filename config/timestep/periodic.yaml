# The time step's paired validation (docs/dem.md): the 140 um point of config/paper_periodic.yaml
# alone, its three seeds, analysed as that sweep analyses them, from the reduced fields made
# with stiffer contacts (impact_overlap 2 % d, 20 steps per contact: data/paper/paper_periodic/)
# or at the defaults (data/timestep/paper_periodic/):
#   snakemake --cores 2 --configfile config/timestep/periodic.yaml --config reduced_data=data/paper \
#     output=results/timestep/stiff/paper_periodic
#   snakemake --cores 2 --configfile config/timestep/periodic.yaml --config reduced_data=data/timestep
# (the output folder's last part names the folder of reduced_data the runs are read from)
base_config: config/example.yaml
output: results/timestep/default/paper_periodic
set: {domain.width_d: 200, domain.height_d: 245, domain.pack_height_d: 125, domain.periodic_x: true,
  output.field_interval: 0.005, output.analysis_cell: 0.5}
seeds: 3
air:
  diameters_um: [140]
  grain_density: 1050
  set: {run.t_end: 0.25}
  t_window: [0.03, 0.23]
liquids:
  viscosities_mPa_s: []
  diameter_um: 140
analysis:
  cell_d: 1
  t_window: null
  dependence:
    band_d: [5, 20]
    cell_d: [0.5]
  k_window: null
  seed_scatter: [air]
  reference: {name: paper, zeta: 0.75, z: 1.0, beta: 0.75}
  window_scan:
    groups: [air]
    k_windows:
    - [0.3, 1.05]
    - [0.2, 1.05]
    t_windows:
    - [0.03, 0.1]
    - [0.03, 0.16]
    - [0.03, 0.23]
    - [0.05, 0.23]
resources:
  simulate: {threads: 1, mem_mb: 4000, runtime: 1440}
  scaling: {mem_mb: 4000, runtime: 60}
