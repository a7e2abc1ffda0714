# An animal runs at the point of a leg where the drone should be when it passes
# (timed from the path length and cruise speed), and on through: the companion
# must give way in time.
description: "animals charging the drone's path as it passes"
origin: {lat_deg: 61.0000, lon_deg: 24.5000, alt_m: 120}
time_limit_s: 500
flavor: both
survey:
  leg_length_m: {min: 800, max: 1100}
  legs: {min: 1, max: 2}
  leg_spacing_m: {min: 150, max: 220}
  altitude_m: {min: 30, max: 50}
  cruise_speed_m_s: {min: 4, max: 7}
species: {moose: 2, black_bear: 1, african_elephant: 1}
herds: {count: {min: 1, max: 2}, size: {min: 1, max: 2}, spread_m: 6, jitter_m: 0.5}
motion: {charging: 4, static: 1}
speeds:
  walk_m_s: {min: 0.5, max: 1.0}
  charge_m_s: {min: 4, max: 8}
placement:
  offset_from_path_m: {min: 20, max: 80}
  charge_start_m: {min: 300, max: 450}
detector:
  position_sigma_m: {min: 1, max: 3}
  latency_s: {min: 0.1, max: 0.4}
  dropout_probability: {min: 0.0, max: 0.1}
wind:
  speed_m_s: {min: 0, max: 5}
  gust_sigma_m_s: {min: 0, max: 0.8}
clearance_margin_m: 20
