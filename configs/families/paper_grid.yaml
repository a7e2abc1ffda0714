# The paper's grid cases (seed/paper.md §4): lone animals standing on and
# beside a straight transect, planned on coarse 10 m cells like the paper's
# map, so that its n (cells of inflation round each animal: n = 0 classic,
# 1, 2 with the cross footprint) is a real distance (10 and 20 m). Sweep with
# --configs classic,paper1,paper2,ours for its Table 1 trend (path length and
# planning time against n); ours keeps the species' keep-outs, the paper's
# configs only their n cells. Calm air and a clean detector: the geometry is
# what is under test.
description: "the paper's grid cases: lone standing animals on a transect, 10 m cells"
origin: {lat_deg: -19.2850, lon_deg: 23.4370, alt_m: 945}
time_limit_s: 600
flavor: both
grid_cell_m: 10
survey:
  leg_length_m: {min: 500, max: 800}
  legs: {min: 1, max: 1}
  leg_spacing_m: {min: 100, max: 100}
  altitude_m: {min: 30, max: 40}
  cruise_speed_m_s: {min: 5, max: 5}
species: {zebra: 1, impala: 1, giraffe: 1}
herds: {count: {min: 2, max: 5}, size: {min: 1, max: 1}, spread_m: 5, jitter_m: 0.2}
motion: {static: 1}
speeds:
  walk_m_s: {min: 0.5, max: 0.5}
  charge_m_s: {min: 4, max: 4}
placement:
  offset_from_path_m: {min: 0, max: 30}
  crossing_half_width_m: {min: 100, max: 100}
  random_walk_half_box_m: 10
detector:
  position_sigma_m: {min: 0.5, max: 1}
  latency_s: {min: 0.1, max: 0.1}
  dropout_probability: {min: 0.0, max: 0.0}
wind:
  speed_m_s: {min: 0, max: 1}
  gust_sigma_m_s: {min: 0, max: 0.2}
clearance_margin_m: 20
