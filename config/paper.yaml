# The paper's sweep (issue 7): cells the size of the experiment's (400 d wide, 490 d tall,
# pack 250 d: ~1e5 grains a run), air at four grain sizes, glass in three liquids, four seeds.
# Hours of one core per run (docs/runs.md): meant for a cluster,
#   snakemake --profile profiles/slurm --configfile config/paper.yaml
# or, slowly, snakemake --cores N --configfile config/paper.yaml. Keys: config/config.yaml.
base_config: config/example.yaml
output: results/paper
set:
  domain.width_d: 400
  domain.height_d: 490
  domain.pack_height_d: 250
  output.field_interval: 0.005
seeds: 4
air:
  diameters_um: [80, 140, 210, 570]
  grain_density: 1050
  set:
    run.t_end: 0.25              # the paper analyses t <= 0.23 s
liquids:
  viscosities_mPa_s: [0.018, 0.073, 0.9]
  diameter_um: 140
  grain_density: 2500
  fluid_density: 1000
  set:
    run.t_end: 1.0               # a first estimate: viscous packs permeate slowly
    output.field_interval: 0.02
  set_by_viscosity:
    "0.9":
      contact.impact_speed: 0.1  # grains stay slow in the viscous liquid (config/paper/)
analysis:
  band_d: 10
  threshold: 0.5
  k_window: null                 # automatic: cells this wide have a scaling range
  n_boot: 100
resources:
  simulate: {threads: 1, mem_mb: 4000, runtime: 1440}
  scaling: {mem_mb: 4000, runtime: 60}
