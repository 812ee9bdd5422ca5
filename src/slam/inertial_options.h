#pragma once

#include "core/config.h"
#include "optimize/pose_inertial.h"
#include "optimize/vi_local_ba.h"
#include "slam/inertial_tracker.h"
#include "slam/vi_initializer.h"

namespace panoair::slam {

/// The visual-inertial mode (config/erp_vi.yaml, section `inertial`; Campos et al., ORB-SLAM3,
/// T-RO 2021). Off: the monocular system of issue 4, which ignores the IMU.
struct InertialOptions {
  bool enabled = false;
  ViInitializerOptions init;
  /// The VI local BA that replaces the visual one once the IMU is initialised. The system's
  /// default holds the biases of the keyframe before the window with a prior (the bias random
  /// walk over 1 s, about one keyframe interval, i.e. one BA): without it each window may
  /// shift its biases at no cost, and on a straight leg at constant speed an accelerometer
  /// bias along the flight is an acceleration the IMU cannot tell apart. seq17 (night, 1900 m,
  /// straight legs), 5 threaded runs, SE3 ATE median 1.331 -> 0.480 m, size error up to +0.81
  /// -> within -0.29..+0.47 % (docs/BENCHMARKS.md, session 17).
  optimize::ViLocalBAOptions ba = [] {
    optimize::ViLocalBAOptions o;
    o.edge_bias_prior_s = 1.0;
    return o;
  }();
  /// Whether a keyframe arriving during the VI local BA stops it (the visual BA always may).
  /// Off: measured on the 20 s loop, threaded, 3 runs each, SE3 ATE 0.107 / 0.167 / 0.166 m
  /// against 0.270 / 0.131 / 0.252 m with the stop (an unconverged window leaves the newest
  /// keyframe's velocity, which tracking predicts from, half-way).
  bool ba_stops_on_new_keyframe = false;
  /// The visual-inertial pose optimisation of every frame once the IMU is initialised.
  optimize::PoseInertialOptions pose;
  /// What each frame is optimised against (FrameReference). Against the newest keyframe held
  /// fixed, the frame's velocity only follows the keyframe's through the IMU; when local
  /// mapping falls behind (threaded `--stride 3`: 3.6-4.5 s of flight per second), keyframes
  /// made from such frames carried velocities 1 m/s off into the BA and tracking was lost in 2
  /// of 8 runs on seq11. From the previous frame under its prior (ORB-SLAM3) the observations
  /// correct the velocity too (docs/BENCHMARKS.md, session 19).
  FrameReference frame_reference = FrameReference::kLastFrameUntilMapped;
  /// Predict every observation with the pose at its row's time where cam0 is rolling-shutter.
  bool rolling_shutter_correction = true;
  /// After the IMU is initialised, a frame that tracks too few inliers keeps its IMU
  /// prediction for this long before tracking is declared lost (ORB-SLAM3 RECENTLY_LOST).
  double dead_reckoning_s = 1.0;
  /// A keyframe at least this often once the IMU is initialised, and keyframe culling keeps
  /// consecutive keyframes at most this far apart, so that the preintegrations stay short
  /// (ORB-SLAM3: a keyframe every 0.5 s, no cull leaving a gap over 3 s). 1.0 rather than
  /// ORB-SLAM3's 0.5: on three 60 s flights, threaded, the same SE3 ATE (sum 0.24 m) at
  /// 19-29 fps instead of 11-15 (the mapping thread no longer saturates; docs/BENCHMARKS.md).
  double max_keyframe_gap_s = 1.0;
  /// Until the IMU is initialised a keyframe at least this often, so that the inertial-only
  /// initialisation finds its keyframes within its first seconds.
  double keyframe_interval_before_init_s = 0.2;
  /// Threaded mode: until the visual-inertial phase starts, tracking waits for local mapping
  /// (and its initialisation attempt) to finish every keyframe before the next frame, as a live
  /// camera's 30 Hz lets it. Run faster than the camera, mapping fell behind the young map's
  /// dense keyframes and the attempts saw fewer of them: the aggressive-yaw flight turned
  /// metric 2.6-3.9 s after the two-view start instead of 2.2 (sequential and `--real-time`).
  /// Off by default: with it, the aggressive-yaw flight at `--stride 3` lost its track about
  /// 15 s after the VI start in 4 of 4 threaded runs (without: 0 of 4; sequential: none;
  /// docs/BENCHMARKS.md, session 28). Fed faster than the camera, local mapping then stays
  /// busy through the VI phase with its queue full, only the 1 s keyframes get in, and the
  /// tracked points fall from 240 to 33 in 5 s; with `--real-time` 2 of 2 runs kept one map
  /// (session 29). The sequential mode never waits.
  bool tracking_waits_before_init = false;
  /// Threaded mode: before each frame, tracking waits while a keyframe taken more than this
  /// many seconds (flight time) before the frame is still queued or being mapped, with its
  /// IMU update; 0: never. Fed faster than the camera, tracking otherwise runs seconds of the
  /// flight ahead of a long mapping step (an IMU refinement with its full VI BA takes 0.4-1.8 s
  /// of wall time), tracking meanwhile against a stale local map and leaving the mapping
  /// thread only the 1 s keyframes. `panoair run --real-time` sets 0: a live camera does not
  /// wait. The sequential mode never waits. 0 by default: at 0.5 s the map turned metric
  /// earlier (aggressive yaw 2.3-2.5 s after the two-view start instead of 2.8-3.0) but the
  /// ATE was no better on six flights and throughput fell by up to a third
  /// (docs/BENCHMARKS.md, session 30).
  double max_mapping_lag_s = 0.0;
  /// Before the visual-inertial phase, keyframe culling waits until the map holds more keyframes
  /// than this (ORB-SLAM3's Nd = 21; 0: from the start).
  int min_keyframes_before_culling = 21;
  /// A keyframe whose bias estimate moved more than this (rad/s or m/s^2, the larger) from its
  /// preintegration's linearisation bias has that preintegration reintegrated.
  double reintegrate_bias_change = 0.02;
  /// How far (level-0 pixels at the equator) a keypoint really is from the projection of its
  /// landmark: it weighs the visual residuals against the IMU's in the VI local BA, the full VI
  /// BA and the VI pose optimisation (information sigma^2 / noise^2; the Huber and chi-square
  /// tests stay on sigma-weighted pixels); it overrides the visual_noise_px of ba, pose and
  /// init. A visual-only optimisation does not depend on it. The local BA's final residuals
  /// measure 0.37-0.40 px on the simulator's flights (docs/BENCHMARKS.md).
  double visual_noise_px = 0.5;
  void Check() const;
};

/// Reads the `inertial` section (every key optional, defaults as above; unknown keys and
/// out-of-range values are errors naming file and line).
void ParseInertialOptions(core::ConfigNode node, InertialOptions* options);

}  // namespace panoair::slam
