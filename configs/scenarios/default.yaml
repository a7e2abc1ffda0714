# THE demo scenario: a 700 m survey line at 40 m over the Okavango Delta
# (Botswana) while a herd of six African elephants walks slowly across it.
#
#   companion demo                      # flies this file
#   sim --scenario configs/scenarios/default.yaml --flavor px4
#
# Local NED metres about the origin (x north, y east). Keep-outs come from
# configs/species.yaml: elephants and giraffes 100 m below 60 m (caution ring
# 200 m, 2 m/s, no descent); geese 300 m below 100 m (ring 600 m).
#
#                 geese (random walk, north 1100-1200): their 600 m caution ring
#                 ends 500 m north of the line, beyond any detour around the herd
#
#                       elephants start (150, 450)      giraffes (150-175, 830-860)
#                              |  1.2 m/s south
#   H(0,0) ---- W1(0,100) =====|===================== W2(0,800)      survey line, 40 m
#                              |   (crosses the line at t ~ 125 s)
#               impala (random walk, north -420..-300, east 80..260)
#                              v  herd stops at (-700, 430)
#
# Solvable at all times: the area is open; the herd crosses the line once and
# walks on south; W2 is 163 m from the nearest giraffe (outside its 100 m
# keep-out, inside its caution ring); take-off/landing at H is >= 300 m from
# every animal (outside every caution ring) for the whole flight; by t = 350 s
# the herd is 250 m south of the line (outside its caution ring) for the return
# leg. tests/sim/test_scenario.py checks all of this along the animals' motion.
name: default
description: "Survey line across an elephant herd's path, giraffes near the far waypoint (Okavango Delta, Botswana)"
flavor: px4
seed: 7
time_limit_s: 900

origin: {lat_deg: -19.2850, lon_deg: 23.4370, alt_m: 945}   # Okavango Delta, Botswana
vehicle: {north_m: 0, east_m: 0, down_m: 0, yaw_deg: 90}
# The air moves toward the west at 2 m/s with light gusts.
wind: {north_m_s: 0, east_m_s: -2, down_m_s: 0, gust_sigma_m_s: 0.5, gust_time_constant_s: 2}

detector:
  range_m: 400              # slant; a thermal zoom camera sees far further (research §5)
  rate_hz: 5
  position_sigma_m: 3
  velocity_sigma_m_s: 0.3
  latency_s: 0.3
  dropout_probability: 0.1
  lost_timeout_s: 2
  false_track_rate_hz: 0
  species_confidence: 0.9

animals:
  - herd: elephants
    north_m: 150
    east_m: 450
    motion: {model: waypoints, waypoints: [[-700, 430]], speed_m_s: 1.2}
    jitter_m: 2
    jitter_period_s: 6
    flee: {speed_m_s: 4, duration_s: 30}          # a disturbed herd runs off
    members:
      - {id: elephant-1, species: african_elephant, offset_north_m: 0, offset_east_m: 0}
      - {id: elephant-2, species: african_elephant, offset_north_m: 10, offset_east_m: 8}
      - {id: elephant-3, species: african_elephant, offset_north_m: -9, offset_east_m: 10}
      - {id: elephant-4, species: african_elephant, offset_north_m: 12, offset_east_m: -10}
      - {id: elephant-5, species: african_elephant, offset_north_m: -12, offset_east_m: -6}
      - {id: elephant-6, species: african_elephant, offset_north_m: 2, offset_east_m: -15}   # calf

  - {id: giraffe-1, species: giraffe, north_m: 160, east_m: 830}
  - {id: giraffe-2, species: giraffe, north_m: 175, east_m: 845}
  - {id: giraffe-3, species: giraffe, north_m: 150, east_m: 860}

  - herd: impala
    north_m: -360
    east_m: 170
    motion:
      model: random_walk
      speed_m_s: 0.8
      turn_rate_deg_s: 20
      segment_s: 3
      bounds: {north_min_m: -420, north_max_m: -300, east_min_m: 80, east_max_m: 260}
    jitter_m: 3
    members:
      - {id: impala-1, species: impala, offset_north_m: 0, offset_east_m: 0}
      - {id: impala-2, species: impala, offset_north_m: 5, offset_east_m: 4}
      - {id: impala-3, species: impala, offset_north_m: -4, offset_east_m: 6}

  - herd: geese                                   # 300 m below 100 m, caution ring 600 m
    north_m: 1150
    east_m: 300
    motion:
      model: random_walk
      speed_m_s: 0.4
      bounds: {north_min_m: 1100, north_max_m: 1200, east_min_m: 200, east_max_m: 400}
    jitter_m: 4
    members:
      - {id: goose-1, species: geese}
      - {id: goose-2, species: geese, offset_north_m: 3, offset_east_m: 2}
      - {id: goose-3, species: geese, offset_north_m: -2, offset_east_m: 4}
      - {id: goose-4, species: geese, offset_north_m: 1, offset_east_m: -4}

# The companion's mission (companion.core.config.MissionConfig schema).
mission:
  takeoff_alt_m: 40
  cruise_speed_m_s: 5
  acceptance_radius_m: 3
  arm_and_takeoff: true
  resume: hold
  final_action: land
  waypoints:
    - {north_m: 0, east_m: 100}
    - {north_m: 0, east_m: 800}
    - {north_m: 0, east_m: 0}
