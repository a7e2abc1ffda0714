# A tiny family for the end-to-end sweep test: one short leg, one animal well off the path.
name: tiny
description: "one short leg, one animal well clear"
origin: {lat_deg: -35.2800, lon_deg: 149.1300, alt_m: 580}
time_limit_s: 60
flavor: px4
survey:
  leg_length_m: {min: 60, max: 60}
  legs: {min: 1, max: 1}
  leg_spacing_m: {min: 50, max: 50}
  altitude_m: {min: 30, max: 30}
  cruise_speed_m_s: {min: 6, max: 6}
species: {kangaroo: 1}
herds: {count: {min: 1, max: 1}, size: {min: 1, max: 1}, spread_m: 5}
motion: {static: 1}
speeds:
  walk_m_s: {min: 0.2, max: 0.2}
  charge_m_s: {min: 3, max: 3}
placement:
  offset_from_path_m: {min: 400, max: 400}
  crossing_half_width_m: {min: 150, max: 150}
  random_walk_half_box_m: 40
detector:
  position_sigma_m: {min: 1, max: 1}
  latency_s: {min: 0.1, max: 0.1}
  dropout_probability: {min: 0.0, max: 0.0}
wind:
  speed_m_s: {min: 0, max: 0}
  gust_sigma_m_s: {min: 0, max: 0}
clearance_margin_m: 10
