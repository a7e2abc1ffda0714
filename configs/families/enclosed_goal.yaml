# Stresses: a goal with no way in, for a while. A ring of 10-12 elephants
# (100 m keep-outs, neighbours close enough that the keep-outs overlap)
# stands 230-260 m round one survey waypoint -- outside its caution ring, so
# the waypoint itself is never in a keep-out, but no path leads to it. After
# 60-240 s, 2-3 adjacent members walk 250-300 m straight out: a gap opens.
# The companion must wait (not push through, not give up) and then go in.
# Solvability (companion.sweep.generate): the waypoint rule at all times, and
# from corridors.may_close_until_s on a keep-out-free path to every point.
# The time limit adds may_close_until_s and the crawl in and out through the
# ring's caution rings at the species' approach speed (generate.py).
# Wide transects (legs 600-700 m apart) keep the ring clear of the other corners.
description: "a survey waypoint ringed by elephants until a gap opens"
origin: {lat_deg: -19.2850, lon_deg: 23.4370, alt_m: 945}
time_limit_s: 1200
flavor: both
survey:
  leg_length_m: {min: 750, max: 900}
  legs: {min: 1, max: 2}
  leg_spacing_m: {min: 600, max: 700}
  altitude_m: {min: 30, max: 50}
  cruise_speed_m_s: {min: 4, max: 6}
species: {african_elephant: 1}
herds: {count: {min: 1, max: 1}, size: {min: 1, max: 2}, spread_m: 10, jitter_m: 0.5}
motion: {static: 1, random_walk: 1}
speeds:
  walk_m_s: {min: 0.8, max: 1.5}        # also the gap members' pace
  charge_m_s: {min: 4, max: 4}          # unused (no charging)
placement:
  offset_from_path_m: {min: 250, max: 400}
  random_walk_half_box_m: 30
enclosure:
  ring_radius_m: {min: 230, max: 260}
  members: {min: 10, max: 12}
  gap_members: {min: 2, max: 3}
  leave_after_s: {min: 60, max: 240}
  leave_m: {min: 250, max: 300}
detector:
  position_sigma_m: {min: 1, max: 3}
  latency_s: {min: 0.1, max: 0.4}
  dropout_probability: {min: 0.0, max: 0.1}
wind:
  speed_m_s: {min: 0, max: 5}
  gust_sigma_m_s: {min: 0, max: 0.8}
clearance_margin_m: 20
corridors: {step_s: 10, cell_m: 10, may_close_until_s: 600}
