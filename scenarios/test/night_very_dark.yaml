# A very dark night flight with the hardest of everything at once: a quarter of the night
# preset's light (8 ms exposure instead of 33) at half its gain, so 8x less linear signal with
# twice the relative shot noise (image median ~10 of 255 where seq12-seq17 have ~27), a
# rolling shutter (25 ms readout) and yaw bursts up to 100 deg/s. 60 s, 300 m, two laps of a
# loop, the second reversed, 35 m over a city; 3 s hover first.
name: night_very_dark
seed: 118
duration_s: 60
world_clearance_m: 8
trajectory:
  pattern: loop
  aspect: 1.5
  laps: 2
  reverse_alternate_laps: true
  length_m: 300
  start_hover_s: 3
  end_hover_s: 2
  altitude_m: 35
  yaw:
    bursts: 3
    max_rate_deg_s: 100
    burst_min_deg: 60
    burst_max_deg: 150
  jitter:
    vertical_m: 0.015
    horizontal_m: 0.0015
    attitude_deg: 0.3
camera:
  lighting: night
  exposure_s: 0.008
  gain: 3
  shutter: rolling
  line_delay_s: 3.90625e-5  # 25 ms readout over 640 rows
world:
  kind: city
