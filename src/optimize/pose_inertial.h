#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "camera/equirectangular.h"
#include "camera/erp_residual.h"
#include "core/se3.h"
#include "imu/bias.h"
#include "imu/preintegration.h"
#include "optimize/pose_only.h"

namespace panoair::optimize {

/// The state S = {T_w_b, v_w, b_g, b_a} of a body at one instant (Campos et al. 2021):
/// pose of B in the world (z up), velocity in the world (m/s), IMU biases.
struct InertialState {
  core::SE3 T_w_b;
  Eigen::Vector3d v_w = Eigen::Vector3d::Zero();
  imu::ImuBias bias;
};

/// Visual-inertial pose optimisation of the current frame j against a fixed reference i (the
/// newest keyframe), as ORB-SLAM3's PoseInertialOptimizationLastKeyFrame
/// (Campos et al., T-RO 2021, Sec. VI-A): the free 15-dof state of j, an InertialCost from i
/// to j (Forster et al., T-RO 2017), a BiasWalkCost from b_i to b_j, and the visual
/// observations of fixed points with the 4-round chi-square classification of OptimizePose
/// (Huber in the first two rounds only; rejected observations re-tested after every round).
/// As in ORB-SLAM3 the inertial residual is bias-corrected at b_i (fixed), so b_j only follows
/// b_i through the random walk: tracking propagates the bias, the local BA estimates it.
struct PoseInertialOptions {
  camera::ResidualKind residual = camera::ResidualKind::kTangent;
  int rounds = 4;
  int iterations_per_round = 10;
  double chi2_threshold = 5.991;  ///< 2 dof 95 %, on sigma-weighted pixels
  bool use_huber = true;
  /// As ViLocalBAOptions::visual_noise_px: weighs the observations against the IMU.
  double visual_noise_px = 1.0;
};

/// What a frame's VI pose optimisation leaves for the next one (ORB-SLAM3's ConstraintPoseImu):
/// the state and its information matrix (inverse covariance) in the tangent [dp, dphi (as
/// PoseManifold), dv, dbg, dba] at that state.
struct InertialPrior {
  InertialState state;
  Eigen::Matrix<double, 15, 15> information = Eigen::Matrix<double, 15, 15>::Zero();
};

/// The optimised state of the frame and the classification of its observations.
struct PoseInertialResult {
  InertialState state;
  std::vector<bool> inlier;  ///< inlier[k]: observations[k] passed the last chi-square test
  int num_inliers = 0;
  /// The last round's solve converged (not stopped on the iteration cap) and the state is
  /// finite. The IMU constrains the state even without inliers: callers judge tracking
  /// quality by num_inliers.
  bool converged = false;
  /// The frame's information at `state` in InertialPrior's tangent, from the inlier
  /// observations (no robust kernel), the IMU and the bias walk; with a previous frame (the
  /// frame-to-frame variant) that frame is marginalised out (Schur complement).
  Eigen::Matrix<double, 15, 15> information = Eigen::Matrix<double, 15, 15>::Zero();
};

/// Refines the state of frame j from `initial` (e.g. Preintegrated::Predict from the
/// reference). `reference_to_frame` is the IMU preintegrated from the reference's time to
/// the frame's (non-null), g_w gravity in the world (z up). Deterministic: one thread, a dense
/// 15x15 Levenberg-Marquardt per round, fixed order.
PoseInertialResult OptimizePoseInertial(
    const camera::Equirectangular& camera, const core::SE3& T_b_c, const Eigen::Vector3d& g_w,
    const InertialState& reference,
    const std::shared_ptr<const imu::Preintegrated>& reference_to_frame,
    const InertialState& initial, const std::vector<PoseObservation>& observations,
    const PoseInertialOptions& options);

/// The frame-to-frame variant, ORB-SLAM3's PoseInertialOptimizationLastFrame (Campos et al.,
/// T-RO 2021, Sec. VI-A), for frames while local mapping has not changed the newest keyframe:
/// the states of the previous frame i and the current frame j are both free, i under the
/// prior its own optimisation left (InertialPrior), with the same residuals between them as
/// above and the current frame's observations. Then the observations correct the velocity too:
/// against a fixed reference the velocity of j only follows v_i through the IMU. The result's
/// information marginalises i out and is the prior of the next frame.
PoseInertialResult OptimizePoseInertialFromFrame(
    const camera::Equirectangular& camera, const core::SE3& T_b_c, const Eigen::Vector3d& g_w,
    const InertialPrior& previous,
    const std::shared_ptr<const imu::Preintegrated>& previous_to_frame,
    const InertialState& initial, const std::vector<PoseObservation>& observations,
    const PoseInertialOptions& options);

}  // namespace panoair::optimize
