# Replay overlay: the same species FAR from the dronekit tlog's flown path.
#
#   companion replay /work/shared/data/logs/arducopter_quad_flight_dronekit.tlog \
#       --scenario configs/overlays/dronekit_far.yaml
#
# The flight stays within north -2..40 m, east -26..23 m (local NED of the
# log). A koala 600 m north (keep-out 50 m) and a kangaroo herd grazing in a
# random walk 1.2 km east (keep-out 100 m) are never approached: the report
# must say no animal is disturbed, with margins of hundreds of metres.
name: dronekit_far
log: arducopter_quad_flight_dronekit.tlog
seed: 2
animals:
  - id: koala-far
    species: koala
    north_m: 600
    east_m: 0
  - herd: roos-east
    north_m: 0
    east_m: 1200
    motion:
      model: random_walk
      speed_m_s: 0.5
      bounds: {north_min_m: -100, north_max_m: 100, east_min_m: 1100, east_max_m: 1300}
    jitter_m: 2
    members:
      - {id: roo-a, species: eastern_grey_kangaroo, offset_north_m: 0, offset_east_m: 0}
      - {id: roo-b, species: eastern_grey_kangaroo, offset_north_m: 5, offset_east_m: 3}
      - {id: roo-c, species: eastern_grey_kangaroo, offset_north_m: -4, offset_east_m: 6}
