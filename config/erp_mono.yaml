# panoair monocular panoramic SLAM (issue 4). Every key is optional: an absent key keeps the
# default shown here. Unknown keys and out-of-range values are errors naming file and line.
# Pixels are level-0 ERP pixels (1280 x 640: 3.56 px per degree); chi2 values are for the
# 2-dof reprojection residual weighted by the keypoint's sigma (paper Eq. 3: information
# sigma^2 I).

orb:
  num_features: 2000        # keypoints per frame over all levels, spread over the sphere
  num_levels: 8             # scale pyramid levels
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
