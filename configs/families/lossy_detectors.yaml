# Stresses: the track pipeline. Crossing savanna herds as in crossing_herds,
# seen through a poor detector: 30-60 % of reports dropped, 0.5-1.5 s
# latency, 3-8 m position noise, and phantom tracks (sim.detector's
# false_track_rate_hz: a low-confidence ghost within range for 3 s, which
# the companion must treat as the "unknown" row, 150 m keep-out).
# Track timeouts, prediction and ring memory carry the load.
description: "crossing herds seen through a lossy, laggy, noisy detector with phantoms"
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
  charge_m_s: {min: 4, max: 6}          # unused (no charging)
placement:
  offset_from_path_m: {min: 0, max: 80}
  crossing_half_width_m: {min: 250, max: 400}
  random_walk_half_box_m: 50
detector:
  position_sigma_m: {min: 3, max: 8}
  latency_s: {min: 0.5, max: 1.5}
  dropout_probability: {min: 0.3, max: 0.6}
  false_track_rate_hz: {min: 0.01, max: 0.05}   # one phantom every 20-100 s on average
wind:
  speed_m_s: {min: 0, max: 6}
  gust_sigma_m_s: {min: 0, max: 1}
clearance_margin_m: 20
