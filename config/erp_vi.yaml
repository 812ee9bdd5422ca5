# panoair visual-inertial panoramic SLAM (issue 5): the monocular settings of erp_mono.yaml, with
# a 6-level pyramid, plus the IMU (section `inertial`). Every key is optional: an absent key
# keeps the default shown here. Unknown keys and out-of-range values are errors naming file and
# line. Pixels are level-0 ERP pixels (1280 x 640: 3.56 px per degree); chi2 values are for the
# 2-dof reprojection residual weighted by the keypoint's sigma (paper Eq. 3). The IMU noise
# comes from the sequence's imu0/sensor.yaml, the line delay from cam0/sensor.yaml.

orb:
  num_features: 2000        # keypoints per frame over all levels, spread over the sphere
  num_levels: 6             # scale pyramid levels; 6 in this mode (monocular: 8): without the
                            # two coarsest, VI was as accurate or better and faster (BENCHMARKS.md)
  scale_factor: 1.2         # eta of Eq. 3, between consecutive levels
  fast_threshold: 20        # FAST threshold; cells short of corners relax to...
  min_fast_threshold: 7     # ...this one
  features_per_cell: 5.0    # equal-solid-angle cells hold about this many keypoints
  mask_margin_px: 0         # keep this far from masked pixels
  subpixel_radius: 0        # > 0: FAST corners refined to sub-pixel on a (2r+1)^2 window
  corner_apex_shift: 0.0    # > 0: FAST corners moved this far (level px) towards their apex; 1.3
                            # sharpens the day maps, blurs the night one (docs/BENCHMARKS.md)
  latitude_weight: true     # residual weight sigma = cos(latitude) / eta^level (paper Eq. 3);
                            # false: 1 / eta^level (docs/BENCHMARKS.md, session 24)
  masked_rows: []           # [[begin, end], ...] fractions of the height, e.g. [[0.9, 1.0]]

initializer:                # two views on the sphere, essential matrix on bearings
  search_radius_px: 80.0    # reference keypoints are searched this far around their pixel
  match_ratio: 0.9
  min_matches: 100
  min_triangulated: 200     # inliers with >= 1 deg parallax needed to start the map (100: 0.141 m
                            # ATE on the 20 s loop, 200: 0.097 m, 400: never starts there)
  max_reference_age_frames: 60

tracking:
  motion_search_radius_px: 15.0     # constant-velocity search (doubled once if too few)
  min_motion_matches: 20
  local_map_search_radius_px: 4.0   # grown by scale_factor^level
  local_map_ratio: 0.8
  max_local_keyframes: 80
  max_view_angle_deg: 60.0          # from the landmark's mean viewing direction
  min_inliers: 30                   # fewer after the local-map search: lost
  # Keyframe decision (ORB-SLAM's c1/c2): a keyframe is wanted when the frame tracks fewer
  # than keyframe_ratio of its reference keyframe's points (with > min_keyframe_inliers) and
  # min_keyframe_gap frames have passed while local mapping is idle, or after max_keyframe_gap
  # frames in any case. ORB-SLAM's 0.9 with no gap made 137 keyframes of 300 frames here (a
  # panorama keeps most of its reference in view); 0.75 and 5 make 17, with a lower ATE
  # (docs/BENCHMARKS.md).
  keyframe_ratio: 0.75
  min_keyframe_inliers: 15
  min_keyframe_gap: 5               # frames
  max_keyframe_gap: 30              # frames
  startup_frames: 30                # after the two-view start, a keyframe every...
  startup_keyframe_gap: 2           # ...2 frames for 30 frames (20 s loop ATE 0.096 -> 0.077 m)
  max_queued_keyframes: 3           # while mapping is busy, insert only if fewer wait
  waits_for_mapping: false          # true: tracking waits while that many are pending (threaded):
                                    # one map under load at --stride 3, no better ATE (session 15)
  pose:
    rounds: 4                       # optimise / classify outliers, ORB-SLAM style
    iterations_per_round: 10
    chi2_threshold: 5.991           # 95 % of chi2 with 2 dof

mapping:
  covisible_for_triangulation: 10
  min_baseline_ratio: 0.01          # baseline / median scene distance
  min_parallax_deg: 1.0
  max_reprojection_chi2: 5.991
  max_epipolar_angle_deg: 1.0       # epipolar gate on the sphere at level 0
  triangulation_ratio: 0.6
  triangulation_max_hamming: 50
  fusion_neighbours: 10
  fusion_second_neighbours: 5
  fusion_radius_px: 3.0
  fusion_max_hamming: 50
  culling_found_ratio: 0.25
  redundant_keyframe_ratio: 0.9
  redundant_min_observers: 3
  local_ba: true
  ba:
    max_iterations: 10
    max_local_keyframes: 20
    chi2_threshold: 5.991

optimization:
  residual: tangent         # tangent (bounded at the poles, no seam) or pixel (Eq. 6)

covisibility_threshold: 15  # shared landmarks for a covisibility edge

inertial:                   # Campos et al., ORB-SLAM3 (T-RO 2021), visual-inertial mode
  enabled: true
  rolling_shutter_correction: true  # predict observations at their row's time (shutter: rolling)
  frame_reference: last_frame_until_mapped  # each frame optimised with the previous one under
                                    # its prior until local mapping changes the newest keyframe,
                                    # then that keyframe; or: keyframe, last_frame (ORB-SLAM3)
  dead_reckoning_s: 1.0             # too few inliers: keep the IMU prediction this long
  max_keyframe_gap_s: 1.0           # a keyframe at least this often; culling keeps gaps below
                                    # (ORB-SLAM3: 0.5; 1.0 is as accurate threaded and ~1.6x
                                    # faster on the 60 s flights, docs/BENCHMARKS.md)
  keyframe_interval_before_init_s: 0.2  # dense keyframes until the IMU is initialised
  tracking_waits_before_init: false  # true, threaded: until the VI phase, each keyframe is mapped
                                    # (and the init tried on it) before the next frame, as at
                                    # 30 Hz; off: --stride 3 lost the aggressive-yaw flight's
                                    # track in 4 of 4 runs with it, 0 of 2 --real-time
                                    # (BENCHMARKS, sessions 28-29)
  max_mapping_lag_s: 0              # > 0, threaded: wait while a keyframe taken more than this
                                    # much flight time before the frame is still being mapped
                                    # (an IMU refinement takes 0.4-1.8 s); 0.5: metric ~0.5 s
                                    # sooner, ATE no better, 20-33 % fewer frames/s; --real-time
                                    # sets 0 (BENCHMARKS, session 30)
  min_keyframes_before_culling: 21  # ...none culled before it while the map holds <= 21
                                    # (ORB-SLAM3's Nd; culled, the 2 s the init waits for held
                                    # 5 keyframes instead of 10)
  reintegrate_bias_change: 0.02     # rad/s or m/s^2: reintegrate a preintegration beyond it
  visual_noise_px: 0.5              # keypoint noise (level-0 px, equator) weighing the visual
                                    # residuals against the IMU in VI BA and VI tracking; the
                                    # local BA's residuals measure 0.37-0.40 px here (60 s
                                    # flights, SE3 ATE: 1.0 -> 0.5 px, docs/BENCHMARKS.md)
  init:                             # inertial-only MAP estimate of scale, gravity, biases
    min_keyframes: 10               # ORB-SLAM3: 10 keyframes over 2 s (monocular)
    min_duration_s: 2.0
    min_acceleration_excitation: 0.1  # m/s^2 spread of the measured acceleration
    prior_gyro_bias_information: 100.0   # (rad/s)^-2, ORB-SLAM3's
    prior_accel_bias_information: 400.0  # (m/s^2)^-2: sigma 0.05 (ORB-SLAM3 mono: 1e10)
    visual_position_sigma: 0.01     # m: keyframe position noise of the young visual map
    model_position_offsets: true    # that noise as one offset per keyframe with a prior (errors
                                    # in variables); false: an added covariance per interval,
                                    # overconfident 1.7-3.8x on synthetic flights
    max_scale_sigma: 0.05           # relative: the map turns metric (provisionally) below it
    confirm_max_scale_sigma: 0.02   # re-solved per keyframe; the VI phase starts below it
    max_gravity_sigma_rad: 0.02
    # Re-estimate scale and gravity after this much map (ORB-SLAM3: 5 and 15 s, then a scale
    # refinement every 10 s up to 75 s). The local VI BA cannot move the scale of a map held
    # by its fixed keyframes; each of these does (60 s loop SE3 ATE 0.67 m with [5, 15]).
    refine_after_s: [5.0, 15.0, 25.0, 35.0, 45.0, 55.0, 65.0, 75.0]
    refine_after_init: false        # true: counted from the VI start (ORB-SLAM3's mTinit): threaded
                                    # seq05 (VI at 27 s) 3 of 3 under 0.1 % (2 of 5 off), seq02
                                    # x0.8 1 of 3 (4 of 5 off); docs/BENCHMARKS.md, session 15
    refine_shift_after_late_start: true  # a VI start that finds 2+ refinements due delays
                                    # the schedule by its lateness (first at once, same spacing)
    refine_visual_ba_iterations: 20  # visual-only global BA before each re-estimate...
    refine_visual_ba_hold_scale_sigma: 1.0e-4  # ...holding the metric scale (relative; 0: free)
    refine_min_sigma_ratio: 0.9     # applied only if its scale sigma beats the one in force
    full_ba_window: 200             # keyframes in the VI BA after each (re)initialisation
    full_ba_iterations: 50          # ...and its iterations: 15 left seq07 1.5 % too small, the
                                    # refinements' scale (docs/BENCHMARKS.md, session 13)
    full_ba_gravity: true           # that BA re-estimates the gravity direction with the map
    vi_start_ba_bias_prior: true    # the first one keeps the bias priors above: tilt and b_a
                                    # are one ambiguity on 2-3 s of map (BENCHMARKS, session 31)
    final_ba_iterations: 50         # VI BA over every keyframe when the run ends (0: none): the
                                    # written trajectory is the joint optimum. seq11 SE3 ATE
                                    # 0.40-0.58 -> 0.03-0.25 m, 3-38 s more (BENCHMARKS, session 18)
    final_ba_first_stage_iterations: 10  # ...of them with every observation, then the outliers
                                    # go (the local BAs: half)
    final_ba_keeps_trust_region: true  # ...and the rest go on from the first stage's LM damping:
                                    # restarted, 10 left seq11 at 0.35 m (25: 0.06; kept: 0.06)
    final_ba_min_fps: 0.0           # > 0, threaded only: the final BA stops when the run would
                                    # fall below this many frames/s (a real-time budget); 0: none
    final_ba_visual_noise_px: 2.0   # > 0: the final BA's keypoint noise (px), trusting the IMU
                                    # more; 0: visual_noise_px (seq10 SE3 ATE 0.150 -> 0.060 m
                                    # with 2, seq12 the same; docs/BENCHMARKS.md, session 26)
  ba:                               # VI local BA (paper Eq. 5)
    window: 10                      # keyframes optimised with velocity and biases
    max_fixed_keyframes: 200        # covisible keyframes held fixed
    fix_edge_state: false           # hold the velocity and biases of the keyframe before the
                                    # window too (ORB-SLAM3): held, they bent the 120 s flight
                                    # (Sim3 ATE 0.58 m; free 0.08 m, docs/BENCHMARKS.md)
    edge_bias_prior_s: 1.0          # free, its biases get a prior at their estimate: the IMU's
                                    # bias random walk over this many seconds (0: none); seq17
                                    # SE3 ATE median 1.331 m with none (docs/BENCHMARKS.md)
    max_iterations: 10
    chi2_threshold: 5.991
    stops_on_new_keyframe: false    # a new keyframe does not cut the VI BA short (threaded)
  pose:                             # visual-inertial pose optimisation of every frame
    rounds: 4
    iterations_per_round: 10
    chi2_threshold: 5.991
