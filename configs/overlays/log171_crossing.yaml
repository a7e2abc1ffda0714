# Replay overlay for ArduPilot DataFlash log171.bin (dronekit/dronekit-la-testdata,
# a real ArduCopter 3.3 quad, CC BY-SA 3.0). Its track comes from EKF1 PN/PE/PD:
# north 0..79 m, east -26..8 m, up to 11 m above the origin, t = 0..243 s.
#
#   companion replay /work/shared/data/logs/arducopter_quad_flight_log171.bin \
#       --scenario configs/overlays/log171_crossing.yaml --dt 0.1
#
# A pair of grey crowned cranes (keep-out 50 m below 50 m) forages 77 m north
# of the take-off point, under the far end of the track (78 m from take-off,
# so the drone is outside their keep-out on the ground and inside it out there); a goose flock (300 m
# below 100 m) rests 1 km south-west and is never approached.
name: log171_crossing
log: arducopter_quad_flight_log171.bin
seed: 3
animals:
  - herd: cranes
    north_m: 75
    east_m: -20
    jitter_m: 1
    members:
      - {id: crane-1, species: grey_crowned_crane, offset_north_m: 0, offset_east_m: 0}
      - {id: crane-2, species: grey_crowned_crane, offset_north_m: 2, offset_east_m: 1}
  - id: geese-sw
    species: geese
    north_m: -800
    east_m: -700
