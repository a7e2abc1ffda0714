# Savanna herds walking across a lawnmower survey (the drone must wait for or
# route around them); a few graze beside the legs.
description: "savanna herds crossing the survey legs"
origin: {lat_deg: -19.2850, lon_deg: 23.4370, alt_m: 945}
time_limit_s: 600
flavor: both
survey:
  leg_length_m: {min: 800, max: 1200}
  legs: {min: 2, max: 3}
  leg_spacing_m: {min: 120, max: 200}
  altitude_m: {min: 30, max: 50}
  cruise_speed_m_s: {min: 4, max: 7}
species: {african_elephant: 2, giraffe: 1, zebra: 2, impala: 1}
herds: {count: {min: 1, max: 3}, size: {min: 2, max: 6}, spread_m: 15, jitter_m: 1}
motion: {static: 1, waypoints: 4, random_walk: 1}
speeds:
  walk_m_s: {min: 0.8, max: 2.0}
  charge_m_s: {min: 4, max: 6}
placement:
  offset_from_path_m: {min: 0, max: 80}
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
