# Aggressive yaw with a rolling shutter: 60 s, 300 m cloudy loop at 5 m/s, 30 m over a city,
# with six yaw bursts at up to 200 deg/s (120-300 deg each). At 200 deg/s the 25 ms readout
# moves a point ~18 px between the first and the last row (issue 5 quotes ~13 px at 150 deg/s),
# and the 4 ms exposure smears it over ~3 px. 3 s hover first, as a drone takes off.
name: aggressive_yaw
seed: 211
duration_s: 60
world_clearance_m: 6
trajectory:
  pattern: loop
  length_m: 300
  aspect: 1.5
  start_hover_s: 3
  end_hover_s: 2
  altitude_m: 30
  max_lateral_accel: 2.5
  yaw:
    mode: heading
    bursts: 6
    max_rate_deg_s: 200
    burst_min_deg: 120
    burst_max_deg: 300
  jitter:
    vertical_m: 0.01
    horizontal_m: 0.001
    attitude_deg: 0.2
camera:
  lighting: cloudy
  shutter: rolling
  line_delay_s: 3.90625e-5  # 25 ms readout over 640 rows
world:
  kind: city
  extent_m: 1200
