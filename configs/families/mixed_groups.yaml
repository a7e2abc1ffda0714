# Stresses: groups whose members have different keep-outs. Savanna herds
# where each member is, with probability mix_within_herd, drawn on its own
# from the species weights: elephants (100 m keep-out) graze among zebra and
# impala (100 m) and grey crowned cranes (50 m), so the planner's grouping
# (group_link_m: the most sensitive member rules the group) and the
# per-species rings meet in one herd. Herds cross, graze or wander by the legs.
description: "savanna herds mixing species of different keep-outs"
origin: {lat_deg: -19.2850, lon_deg: 23.4370, alt_m: 945}
time_limit_s: 600
flavor: both
survey:
  leg_length_m: {min: 800, max: 1200}
  legs: {min: 2, max: 3}
  leg_spacing_m: {min: 120, max: 200}
  altitude_m: {min: 30, max: 45}        # below every member's lid (cranes: 50 m)
  cruise_speed_m_s: {min: 4, max: 7}
species: {african_elephant: 2, zebra: 2, impala: 1, grey_crowned_crane: 2}
herds: {count: {min: 1, max: 3}, size: {min: 3, max: 8}, spread_m: 20, jitter_m: 1, mix_within_herd: 0.5}
motion: {static: 1, waypoints: 3, random_walk: 1}
speeds:
  walk_m_s: {min: 0.8, max: 2.0}
  charge_m_s: {min: 4, max: 6}          # unused (no charging)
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
