# A coastal transect at 40 m above the animals: a grey-seal haul-out, a bottlenose
# dolphin pod and a weddell-type seal on the ice edge, plus a detection the
# classifier is unsure of (confidence 0.4 -> the precautionary unknown row,
# 150 m / 120 m). At 40 m the weddell_seal row (overflight allowed above 30 m,
# Laborie et al. 2021) may be flown over; the others keep their cylinders.
#
#   companion plan configs/plans/coast.yaml --png out/coast.png
name: coastal transect at 40 m
coords: metres
grid:
  rows: 200
  cols: 300
  cell_m: 3.0
start: [30.0, 30.0]
goal: [570.0, 870.0]
obstacles:
  - rect: [[0.0, 0.0], [15.0, 899.0]]          # the cliff foot along the south edge
animals:
  - {name: haul-out, species: grey_seal, at: [200.0, 250.0]}
  - {name: dolphin pod, species: bottlenose_dolphin, at: [420.0, 520.0]}
  - {name: ice-edge seal, species: weddell_seal, at: [300.0, 700.0]}
  - {name: unsure, species: harbour_seal, confidence: 0.4, at: [520.0, 300.0]}
inflation:
  footprint: disk
  mode: octile
  height_above_m: 40.0
