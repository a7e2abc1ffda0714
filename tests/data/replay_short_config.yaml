# The companion config tests/test_node_replay.py flies tests/data/replay_short.yaml
# with (and replays with: `companion replay F.tlog --config THIS`): the defaults,
# a coarser and smaller planning grid so a test flight takes a few seconds, and
# the scenario's own mission (companion.app.lockstep.companion_config puts the scenario's
# mission into the config; a replay needs the same one).
planner:
  cell_m: 2.0
  window_margin_m: 100.0

mission:
  takeoff_alt_m: 20
  cruise_speed_m_s: 6
  acceptance_radius_m: 2
  arm_and_takeoff: true
  final_action: hold
  waypoints:
    - {north_m: 240, east_m: 0}
