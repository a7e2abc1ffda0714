# A survey leg across a Botswana-style floodplain: an elephant family, a giraffe
# and a herd of impala between the launch point and the next survey transect.
# Everything is in metres in the local NED frame (north, east). Radii come from
# configs/species.yaml (Bennitt et al. 2019: < 100 m horizontally triggers
# responses); a 10 m margin stands for position uncertainty, and a cost band
# keeps the route further out where that is cheap.
#
#   companion plan configs/plans/savanna.yaml --png out/savanna.png
name: savanna survey leg
coords: metres
grid:
  rows: 300
  cols: 400
  cell_m: 2.0
  origin_m: [0.0, 0.0]
start: [60.0, 40.0]
goal: [520.0, 760.0]
obstacles:
  - rect: [[200.0, 300.0], [420.0, 330.0]]     # a riverine thicket (no line of sight)
  - rect: [[0.0, 560.0], [120.0, 600.0]]
animals:
  - {name: elephant cow, species: african_elephant, at: [300.0, 200.0]}
  - {name: elephant calf, species: african_elephant, at: [280.0, 230.0]}
  - {name: giraffe, species: giraffe, at: [120.0, 420.0]}
  - {name: impala herd, species: impala, at: [460.0, 520.0], confidence: 0.8}
inflation:
  footprint: disk
  mode: octile
  margin_m: 10.0
  cost_band: {band_m: 40.0, weight: 0.5}
