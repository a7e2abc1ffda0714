# Lone or paired animals ambling (random walk) or standing near the path:
# the detector and the predictor see slow, meandering tracks.
description: "slow, meandering animals beside the survey"
origin: {lat_deg: -35.2800, lon_deg: 149.1300, alt_m: 580}
time_limit_s: 600
flavor: both
survey:
  leg_length_m: {min: 700, max: 1000}
  legs: {min: 2, max: 4}
  leg_spacing_m: {min: 100, max: 160}
  altitude_m: {min: 25, max: 45}
  cruise_speed_m_s: {min: 3, max: 6}
species: {kangaroo: 3, wombat: 2, koala: 1}
herds: {count: {min: 1, max: 4}, size: {min: 1, max: 2}, spread_m: 8, jitter_m: 0.5}
motion: {static: 1, random_walk: 3, waypoints: 1}
speeds:
  walk_m_s: {min: 0.2, max: 0.8}
  charge_m_s: {min: 3, max: 5}
placement:
  offset_from_path_m: {min: 0, max: 60}
  crossing_half_width_m: {min: 150, max: 250}
  random_walk_half_box_m: 40
detector:
  position_sigma_m: {min: 1, max: 3}
  latency_s: {min: 0.1, max: 0.4}
  dropout_probability: {min: 0.0, max: 0.2}
wind:
  speed_m_s: {min: 0, max: 4}
  gust_sigma_m_s: {min: 0, max: 0.5}
clearance_margin_m: 15
