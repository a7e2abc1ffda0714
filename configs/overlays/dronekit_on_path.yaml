# Replay overlay: animals placed ON the flown path of the dronekit tlog.
#
#   companion replay /work/shared/data/logs/arducopter_quad_flight_dronekit.tlog \
#       --scenario configs/overlays/dronekit_on_path.yaml --png replay.png
#
# The log (dronekit/dronekit-python examples/flight_replay/flight.tlog, a real
# ArduCopter quad, Apache-2.0) flies inside about 40 m x 47 m and below 13 m
# relative altitude, LOCAL_POSITION_NED from t = 462 s to 1037 s. Positions
# here are in that log's local NED (metres from the EKF origin, x north,
# y east); times are seconds since the log's first record.
#
# A koala sits where the track passes at t ~ 545 s (north 22.6, east -2.1):
# its keep-out is 50 m below 30 m (configs/species.yaml), so the flight, never
# above 13 m, disturbs it. A kangaroo walks in from the west at 1 m/s from
# t = 600 s and flees (4 m/s for 20 s) when the drone comes inside 100 m.
name: dronekit_on_path
log: arducopter_quad_flight_dronekit.tlog
seed: 1
animals:
  - id: koala-1
    species: koala
    north_m: 22.6
    east_m: -2.1
  - id: roo-1
    species: eastern_grey_kangaroo
    north_m: 15
    east_m: -250
    motion: {model: waypoints, waypoints: [[15, 0]], speed_m_s: 1.0, start_time_s: 600}
    flee: {speed_m_s: 4, duration_s: 20}
