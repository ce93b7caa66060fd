# The paper's air runs: polystyrene grains of 570 um falling in air (compressible), in a
# cell the size of the experiment's (~400 d wide, ~490 d tall), pack 250 d high.
# ~1e5 grains: hours of one core; meant for a cluster or a long local run.
grains:
  diameter_um: 570
  density: 1050           # polystyrene [kg/m3]
  polydispersity: 0.1
fluid:
  name: air
  density: 1.2            # [kg/m3]
  viscosity_mPa_s: 0.018
  compressible: true
domain:
  width_d: 400
  height_d: 490
  pack_height_d: 250
  periodic_x: false
run:
  seed: 0
  t_end: 0.25             # [s]; the paper analyses t <= 0.23 s
output:
  field_interval: 0.005   # [s]
