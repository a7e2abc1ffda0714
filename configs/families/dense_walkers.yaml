# Stresses: many tracks at once. 20-60 penguins (50 m keep-outs) amble
# (slow random walks in small boxes) over and beside the legs' interiors, so
# the detector reports dozens of tracks, the planner's grid is crowded and
# every replan must thread the gaps or go round the flock. The corners
# (waypoints) stay clear by the placement (along_leg_fraction) and the rule;
# the `corridors:` block adds the rule that a keep-out-free path links every
# consecutive pair of mission points at every check (it may lead round the
# flock rather than through it).
description: "a crowd of slow penguins scattered over and beside the survey"
origin: {lat_deg: -62.1600, lon_deg: -58.4500, alt_m: 10}
time_limit_s: 600
flavor: both
survey:
  leg_length_m: {min: 800, max: 950}
  legs: {min: 2, max: 3}
  leg_spacing_m: {min: 150, max: 220}
  altitude_m: {min: 30, max: 45}        # below the penguins' 50-70 m lids: every keep-out holds
  cruise_speed_m_s: {min: 4, max: 6}
species: {adelie_penguin: 3, gentoo_penguin: 2}
herds: {count: {min: 20, max: 60}, size: {min: 1, max: 1}, spread_m: 0, jitter_m: 0.3}
motion: {random_walk: 5, static: 1}
speeds:
  walk_m_s: {min: 0.2, max: 0.6}
  charge_m_s: {min: 2, max: 2}          # unused (no charging)
placement:
  offset_from_path_m: {min: 0, max: 160}
  along_leg_fraction: {min: 0.22, max: 0.78}
  random_walk_half_box_m: 20
  random_walk_segment_s: 6              # a penguin turns every 6 s (the model's 2 s would triple the events)
detector:
  position_sigma_m: {min: 1, max: 3}
  latency_s: {min: 0.1, max: 0.4}
  dropout_probability: {min: 0.0, max: 0.15}
wind:
  speed_m_s: {min: 0, max: 6}
  gust_sigma_m_s: {min: 0, max: 1}
clearance_margin_m: 15
corridors: {step_s: 10, cell_m: 10}
