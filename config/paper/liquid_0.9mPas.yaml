# The paper's liquid runs: glass grains of 140 um in a liquid of water density and
# viscosity 0.9 mPa s (incompressible), in a cell the size of the experiment's.
# ~1e5 grains: hours of one core; meant for a cluster or a long local run.
# t_end is a first estimate (the pack permeates more slowly the more viscous the liquid).
grains:
  diameter_um: 140
  density: 2500           # glass [kg/m3]
  polydispersity: 0.1
fluid:
  name: liquid_0.9mPas
  density: 1000           # [kg/m3]
  viscosity_mPa_s: 0.9
  compressible: false
domain:
  width_d: 400
  height_d: 490
  pack_height_d: 250
  periodic_x: false
contact:
  # grains reach ~4x their Stokes speed (0.018 m/s) in the Darcy model, not free fall
  # across the gap (0.81 m/s): contacts stiff for 0.1 m/s impacts are enough (3x larger dt)
  impact_speed: 0.1       # [m/s]
run:
  seed: 0
  t_end: 1.0              # [s]
output:
  field_interval: 0.02    # [s]
