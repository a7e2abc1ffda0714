# Stresses: tracking error and the approach-speed cap in wind. A steady
# 5-10 m/s wind from any direction with gusts up to 2 m/s sigma, while moose
# and bears stand, wander or cross close to the legs (0-50 m off): the
# vehicle must hold the 2 m/s approach cap and its keep-out margin while the
# wind pushes it off the path and the braking curves run long downwind.
description: "strong gusty wind with animals close to the legs"
origin: {lat_deg: 61.0000, lon_deg: 24.5000, alt_m: 120}
time_limit_s: 600
flavor: both
survey:
  leg_length_m: {min: 700, max: 1000}
  legs: {min: 2, max: 3}
  leg_spacing_m: {min: 120, max: 200}
  altitude_m: {min: 30, max: 50}
  cruise_speed_m_s: {min: 4, max: 7}
species: {moose: 2, black_bear: 1}
herds: {count: {min: 1, max: 3}, size: {min: 1, max: 3}, spread_m: 8, jitter_m: 0.5}
motion: {static: 2, random_walk: 1, waypoints: 2}
speeds:
  walk_m_s: {min: 0.5, max: 1.5}
  charge_m_s: {min: 4, max: 4}          # unused (no charging)
placement:
  offset_from_path_m: {min: 0, max: 50}
  crossing_half_width_m: {min: 200, max: 300}
  random_walk_half_box_m: 30
detector:
  position_sigma_m: {min: 1, max: 3}
  latency_s: {min: 0.1, max: 0.4}
  dropout_probability: {min: 0.0, max: 0.1}
wind:
  speed_m_s: {min: 5, max: 10}
  gust_sigma_m_s: {min: 0.5, max: 2}
clearance_margin_m: 20
