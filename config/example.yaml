# A small cell for a first look (about 20 s here): 140 um polystyrene in air.
# Every key and its unit: `grt config config/example.yaml`.
grains:
  diameter_um: 140        # mean grain diameter d [um]
  density: 1050           # polystyrene [kg/m3]
  polydispersity: 0.1     # diameters uniform in [0.9 d, 1.1 d]
fluid:
  name: air
  density: 1.2            # [kg/m3] (buoyancy)
  viscosity_mPa_s: 0.018  # [mPa s]
  compressible: true      # ideal gas, absolute pressure from pressure_initial
  porosity_mapping: equivalent_3d          # 2D -> 3D: s3 = 0.8574 s2^1.5 (or hele_shaw)
  permeability_closure: carman_kozeny_stokes
  pressure_initial: 101325                 # [Pa]
domain:
  width_d: 100            # cell width [d]
  height_d: 80            # cell height [d]
  pack_height_d: 30       # settled pack height [d]
  periodic_x: false
contact:
  restitution: 0.5
  friction: 0.5
  overlap_target: 0.005   # k_n from a 0.5 % d maximal overlap under the pack's weight
numerics:
  steps_per_contact: 16   # dt = t_c / 16 of the lightest pair
  skin: 0.3               # Verlet skin [d]
  pressure_cell: 2        # pressure-grid cell [d]
  coupling_interval: null # DEM steps per fluid solve (null: adaptive, see docs/fluid.md)
run:
  seed: 0
  t_end: 0.06             # [s] after release: grains detach and fall in fingers
