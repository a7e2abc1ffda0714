"""The MAVLink-speaking autopilot stand-in: PX4 and ArduPilot Copter flight
logic (`px4`, `ardupilot`, shared `modes`), command answers, parameters,
the FENCE / RALLY mission protocol (`mission_server`), fences, rally points and
ArduPilot's OA Dijkstra (`geofence`, `ardupilot_fence`), setpoint handling,
telemetry and its streams.
May import: `sim.physics`, `companion.core`, `companion.mavlink` (the dialect).
"""
