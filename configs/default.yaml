# Companion configuration (companion.core.config.CompanionConfig).
#
#   companion run --config configs/default.yaml --mavlink udpin:0.0.0.0:14540
#
# Every key is optional: a key left out takes the code's default, which is the
# value shown here except in the mission section and tracks.species_max_speed_m_s
# (the demo's values; the code's mission defaults: no waypoints, hold, wait for
# the pilot) and autopilot_guard.enabled (off in the code). An empty file is therefore a config with no mission: it loads
# (companion replay / plan read its tables), but `companion run` and `demo`
# refuse it before anything flies ("mission.waypoints: no mission waypoints").
# Every waypoint must lie inside guidance.geofence, its altitude within
# altitude_min_m .. altitude_max_m. A key
# that is not listed here is an error naming this file and the dotted key
# (e.g. "configs/default.yaml: planner.cel_m: unknown key"). Units are in the
# names: _m metres, _s seconds, _hz hertz, _m_s metres per second.
# Positions are local NED (x north, y east, z down) about the autopilot's EKF
# origin; altitudes (altitude_*, takeoff_alt_m) are metres above it, up positive.

# Species keep-out table; null = the repository's configs/species.yaml.
species_file: null

link:
  # pymavlink connection strings: udpin:HOST:PORT, udpout:HOST:PORT, tcp:HOST:PORT,
  # or a serial device "DEV,BAUD" (e.g. /dev/ttyAMA0,921600). 14540 is PX4's
  # offboard API port (--mavlink on the command line overrides this).
  autopilot: "udpin:0.0.0.0:14540"
  # Extra links on which a detector talks to the companion directly (repeatable
  # --detector CONN on the command line adds to these).
  detectors: []
  system_id: 1                  # a companion shares its autopilot's system id
  component_id: 191             # MAV_COMP_ID_ONBOARD_COMPUTER: our HEARTBEAT (MAV_TYPE_ONBOARD_CONTROLLER)
  autopilot_component_id: 1     # MAV_COMP_ID_AUTOPILOT1: commands and SET_MESSAGE_INTERVAL go here
  # ANIMAL_TRACK is accepted only from these components: MAV_COMP_ID_CAMERA (100),
  # MAV_COMP_ID_ONBOARD_COMPUTER2 (192), MAV_COMP_ID_OBSTACLE_AVOIDANCE (196).
  detector_component_ids: [100, 192, 196]
  heartbeat_hz: 1.0
  # MAVLink 2 signing (https://mavlink.io/en/guide/message_signing.html). null:
  # no signing. Otherwise a file holding the 32-byte secret shared with the
  # autopilot, as 32 raw bytes or 64 hex characters (chmod 600; a relative path
  # is relative to this file), e.g. signing_key_file: /etc/companion/signing.key
  # With a key every packet we send is signed; a packet signed with another key
  # is always dropped, and an unsigned one too unless accept_unsigned is true
  # (RADIO_STATUS, injected unsigned by radios, always passes). Drops are
  # counted and logged. PX4: once signing is on, all its links require it.
  signing_key_file: null
  signing_link_id: 0            # the link id our signatures carry (0..255)
  accept_unsigned: false        # true: accept unsigned packets too (migration only)

planner:
  cell_m: 2.0                   # grid cell size (m): radii are >= 50 m, so 2 m cells cost little detour
  window_margin_m: 250.0        # the grid covers vehicle and goal padded by this ...
  max_window_cells: 1000        # ... at most this many cells a side (farther goals: via the window's edge)
  footprint: disk               # disk (Euclidean; keeps the distance on diagonals) | diamond | cross (the paper's)
  mode: octile                  # octile (optimal) | paper (diagonal 1.4, Manhattan heuristic, as the paper)
  horizon_s: 20.0               # animals are predicted this far ahead; their swept region is blocked
  max_horizon_s: 300.0          # a walking animal is swept as long as the drone needs to cross its caution ring
  escape_commit_s: 30.0         # after an escape, for this long ...
  escape_margin_m: 20.0         # ... the drone is kept this much farther out than the zones (no escape/wait flips)
  margin_m: 5.0                 # added to every keep-out
  sigma_scale: 2.0              # keep-out grows by this many position sigmas (sigma grows with track age)
  max_decel_m_s2: 2.0           # stopping distance v^2 / (2 a) at cruise speed is added to every keep-out
  group_link_m: 30.0            # animals this close (transitively) are one group: most sensitive member rules
  ring_speed_cost: true         # caution rings cost their slow flight (approach speed): the search minimises time
  pass_behind: false            # true: a walker's swept discs block only a route that gets there before it has left
                                # them (off as shipped: with keep_route it stalled enclosed_goal seeds 1-6; README)
  keep_route: false             # true: a replan keeps the route being flown while it stays free and within 3 % + 10 m
                                # of the new best (off as shipped: it cost 1-3.5 % on flights that never dithered)
  cost_band: false              # Nav2-style soft cost beyond the hard radius (extra clearance when cheap)
  cost_band_m: 30.0
  cost_band_weight: 2.0
  replan_hz: 10.0               # replan this often, and at once on a material track change
  classic: false                # true: the paper's classic A* (n = 0): animals block only their own cell
  paper_n: null                 # n: the paper's improved A*: animals block the cross of n cells about theirs
  # Static no-go areas: circles {name, north_m, east_m, radius_m} or boxes
  # {name, north_min_m, north_max_m, east_min_m, east_max_m}.
  static_zones: []

guidance:
  cruise_speed_m_s: 5.0         # mission.cruise_speed_m_s, when set, overrides this
  # No setpoint is ever faster (3-D). 12 m/s is the autopilots' own default ceiling:
  # PX4 MPC_XY_VEL_MAX = 12 m/s (PX4-Autopilot src/modules/mc_pos_control/
  # multicopter_position_control_limits_params.c, "absolute maximum for all velocity
  # controlled modes"); ArduPilot WPNAV_SPEED = 1000 cm/s (libraries/AC_WPNav/AC_WPNav.cpp,
  # WPNAV_WP_SPEED_CMS, range 10..2000). A 10 m/s survey (mission.cruise_speed_m_s) fits under it.
  max_speed_m_s: 12.0
  lookahead_m: 10.0             # the carrot: the feed-forward points at the path this far ahead
  lead_time_s: 0.1              # the position setpoint leads the vehicle by speed x this
  acceptance_radius_m: 2.0      # mission.acceptance_radius_m, when set, overrides this
  approach_speed_fraction: 0.7  # inside a caution ring fly at this fraction of the species' max approach speed (room for gusts and transients)
  ring_memory_s: 3.0            # a caution ring stays in force this long after the vehicle was in it (dropouts)
  max_accel_m_s2: 1.5           # braking curves (path end, caution rings, keep-outs)
  max_climb_m_s: 2.0
  max_descent_m_s: 1.0
  altitude_tolerance_m: 0.5
  yaw_mode: along_track         # along_track | toward_animal (keep the nearest animal in view)
  max_yaw_rate_deg_s: 45.0      # the yaw command turns no faster (PX4 MPC_YAWRAUTO_MAX default)
  geofence:                     # no setpoint leaves this box; outside it is blocked for the planner
    enabled: true
    north_min_m: -1000.0
    north_max_m: 1000.0
    east_min_m: -1000.0
    east_max_m: 1000.0
    altitude_min_m: 0.0
    altitude_max_m: 120.0

safety:
  telemetry_timeout_s: 0.5      # no LOCAL_POSITION_NED for longer: stop path setpoints, hold
  climb_descent_standoff_m: 100.0   # climbs and descents only this far from every animal
  plan_timeout_s: 1.0           # a plan older than this is not followed: hold
  keepout_emergency_s: 15.0     # an animal would reach its keep-out this soon although the drone backs
                                # away at the caution ring's speed: leave at cruise (counted apart)

stream:
  setpoint_rate_hz: 20.0        # sent whether or not a replan happened; never below 5
  offboard_warmup_s: 1.0        # PX4: stream this long before requesting OFFBOARD

tracks:
  track_timeout_s: 20.0         # a track without a report for this long is forgotten
  max_speed_m_s: 30.0           # a faster report (or jump) is implausible and rejected ...
  species_max_speed_m_s:        # ... unless the species has its own cap
    african_elephant: 12.0
  max_position_sigma_m: 200.0   # a report less certain than this is rejected
  max_range_m: 50000.0          # a report farther from the origin is rejected
  max_future_s: 1.0             # a report stamped further in the future is rejected
  sigma_growth_m_s: 0.5         # how fast uncertainty grows with age (at least the reported velocity sigma)
  replan_move_m: 5.0            # material change: a track off its predicted position by this much ...
  replan_velocity_m_s: 1.0      # ... or its velocity changed by this much (also: new or lost tracks)
  velocity_smoothing_s: 4.0     # a track's velocity: reports averaged over about this long (0: the last report) ...
  velocity_reset_sigmas: 5.0    # ... restarted from a report this many sigmas off the average (a charge, a turn;
                                # noise passes 3.5 in 0.2 % of reports and made resting animals walkers)
  roam_window_s: 0.0            # > 0 (e.g. 60): an animal that walked this long without getting far meanders,
                                # predicted as the area it roams, not swept along its velocity. Off until a
                                # sweep has judged it (0: off)
  lost_memory_s: 300.0          # a lost or timed-out track is remembered, standing where it was last predicted,
                                # this long (or until it, or a new track at its place, is seen again): turning
                                # away from an animal at the detector's range must not make its route look free

# The survey of the demo scenario (configs/scenarios/default.yaml): a 700 m
# east-west line at 40 m across an elephant herd's path, then home and land.
mission:
  takeoff_alt_m: 40.0
  cruise_speed_m_s: 5.0
  acceptance_radius_m: 3.0
  final_action: land            # hold | land | rtl
  arm_and_takeoff: true         # false: wait for the pilot to switch to OFFBOARD / GUIDED
  # Started with the vehicle already armed (a restart mid-flight): never arm,
  # take off or switch modes; once the vehicle is in OFFBOARD / GUIDED,
  # hold (keep station, keeping animals out) | continue (the survey, from the
  # nearest waypoint) | never (stay out, only report).
  resume: hold
  # Waypoints in local NED metres ({north_m, east_m}) or geodetic ({lat_deg,
  # lon_deg}, converted about GPS_GLOBAL_ORIGIN / HOME); altitude_m is optional
  # (default takeoff_alt_m).
  waypoints:
    - {north_m: 0.0, east_m: 100.0}
    - {north_m: 0.0, east_m: 800.0}
    - {north_m: 0.0, east_m: 0.0}

recording:
  enabled: true
  log_dir: logs                 # one .tlog per run (--log-dir overrides)
  flush_interval_s: 0.5         # at most 1 s: a crash loses under a second

# The autopilot's own failsafes, set while the companion flies so that a
# companion that dies silently (SIGKILL, power, a hang) leaves a vehicle that
# keeps out of every keep-out without it (companion.core.autopilot_guard is
# the per-flavor table; README "MAVLink contract" lists every write). Every
# parameter is read first and put back, and the fence and rally points the
# vehicle had are restored, on a clean hand-back (SIGTERM / SIGINT, the end of
# the mission). A refused write or transfer is reported (STATUSTEXT, log,
# counter), never fatal. Arming waits for the setup (at most setup_timeout_s).
autopilot_guard:
  enabled: true
  loss_action: true             # PX4: COM_OBL_RC_ACT and NAV_RCL_ACT = Hold (a silent companion: hold, not Return)
  return_altitude: true         # RTL_RETURN_ALT / RTL_ALT above the lid of every species seen that may be overflown
  fence: true                   # keep-outs as exclusion zones; PX4 GF_ACTION Hold, ArduPilot FENCE_* Brake or Land
  rally: true                   # rally points at mission waypoints beyond every caution ring
  fence_margin_m: 5.0           # added to each keep-out radius in the fence
  move_threshold_m: 5.0         # a zone that moved or grew this much is uploaded again ...
  min_upload_interval_s: 3.0    # ... at most this often (static zones ride along unchanged)
  vehicle_clearance_m: 15.0     # no fence edge nearer the vehicle than this (a breach hands it to the autopilot)
  max_fence_circles: 20
  return_alt_margin_m: 5.0      # the return flies this far above the highest lid it may cross
  max_return_alt_m: 120.0       # never higher (above home); a lid above this goes into the fence instead
  rally_clearance_m: 20.0       # rally points this far beyond every caution ring and the climb/descent stand-off
  max_rally_points: 4
  setup_timeout_s: 15.0         # arming waits at most this long for the setup
  update_period_s: 1.0          # in flight: zones, rally points, return altitude looked at this often
