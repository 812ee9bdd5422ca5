#pragma once

#include <span>
#include <vector>

#include "core/se3.h"
#include "imu/measurement.h"
#include "imu/noise_model.h"
#include "io/tum.h"
#include "optimize/inertial_init.h"

namespace panoair::slam {

/// The inertial-only MAP estimate (InitializeInertial) of a whole given trajectory: how the
/// IMU would scale, tilt and de-bias it. A diagnostic of the agreement between a trajectory
/// and the IMU: on the ground truth it gives scale ~1 and the true biases; on an estimated
/// metric trajectory a scale away from 1 (beyond its sigma) says that the IMU disagrees with
/// the estimate's size, and a scale ~1 with biases away from the truth says that the estimate
/// is bent into an IMU-consistent but wrong shape (docs/BENCHMARKS.md, session 7).
struct InertialFitOptions {
  /// Solver settings; the fit's own gates (min_keyframes, min_duration_s, excitation,
  /// max_scale_sigma) are relaxed by FitInertialTrajectory so that it always reports.
  optimize::InertialInitOptions solver;
  /// Camera centre in the body, metres: when the poses are of the camera centre (a monocular
  /// run's), they are moved to the IMU at the fitted scale
  /// (optimize::InitializeInertialWithLeverArm, as the VI initialisation does). Zero for body
  /// (IMU) poses.
  Eigen::Vector3d t_b_c = Eigen::Vector3d::Zero();
};

/// Fits the poses (time order, strictly increasing, at least 3, inside the samples' time span)
/// with the IMU samples preintegrated between consecutive poses. Throws std::invalid_argument
/// on fewer than 3 poses, unordered poses or poses outside the samples.
optimize::InertialInitResult FitInertialTrajectory(std::span<const io::StampedPose> poses,
                                                   std::span<const imu::ImuSample> samples,
                                                   const imu::NoiseParams& noise,
                                                   const InertialFitOptions& options = {});

}  // namespace panoair::slam
