# Stresses: speed. Cruise 8-10 m/s (under guidance.max_speed_m_s, 12 m/s)
# along long legs (900-1300 m) with herds crossing and grazing beside them:
# braking distances to each caution ring are long (v^2 / 2a is 33 m at
# 10 m/s and 1.5 m/s2), detections arrive later in the leg, and replans
# must keep up. The time limit still follows the survey (3x + 120 s).
description: "a 8-10 m/s survey along long legs past savanna herds"
origin: {lat_deg: -19.2850, lon_deg: 23.4370, alt_m: 945}
time_limit_s: 400
flavor: both
survey:
  leg_length_m: {min: 900, max: 1300}
  legs: {min: 2, max: 3}
  leg_spacing_m: {min: 150, max: 250}
  altitude_m: {min: 30, max: 50}
  cruise_speed_m_s: {min: 8, max: 10}
species: {african_elephant: 2, giraffe: 1, zebra: 2, impala: 1}
herds: {count: {min: 1, max: 3}, size: {min: 2, max: 5}, spread_m: 15, jitter_m: 1}
motion: {static: 1, waypoints: 3, random_walk: 1}
speeds:
  walk_m_s: {min: 0.8, max: 2.0}
  charge_m_s: {min: 4, max: 6}          # unused (no charging)
placement:
  offset_from_path_m: {min: 0, max: 100}
  crossing_half_width_m: {min: 250, max: 400}
  random_walk_half_box_m: 50
detector:
  position_sigma_m: {min: 1, max: 4}
  latency_s: {min: 0.1, max: 0.5}
  dropout_probability: {min: 0.0, max: 0.15}
wind:
  speed_m_s: {min: 0, max: 6}
  gust_sigma_m_s: {min: 0, max: 1}
clearance_margin_m: 20
