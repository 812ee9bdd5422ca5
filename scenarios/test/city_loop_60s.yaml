# The 60 s, 300 m closed loop of issue 4 (cloudy, 5 m/s, 30 m over a city): the flight stella_vslam was
# measured on (1797 of 1800 frames, ATE 0.18 m). It starts in motion, comes back over its start
# point and turns its yaw four times on the way.
name: city_loop_60s
seed: 7
duration_s: 60
world_clearance_m: 6
trajectory:
  pattern: loop
  length_m: 300
  aspect: 1.5
  start_in_motion: true
  end_in_motion: true
  altitude_m: 30
  max_lateral_accel: 2.5
  yaw:
    mode: heading
    bursts: 4
    burst_min_deg: 40
    burst_max_deg: 80
    max_rate_deg_s: 60
  jitter:
    vertical_m: 0.01
    horizontal_m: 0.001
    attitude_deg: 0.2
camera:
  lighting: cloudy
world:
  kind: city
  extent_m: 1200
