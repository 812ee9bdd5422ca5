#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/se3.h"
#include "core/time.h"
#include "imu/noise_model.h"
#include "optimize/pose_inertial.h"
#include "slam/imu_buffer.h"

namespace panoair::slam {

/// Body poses at `times_ns` (ascending, each after t_ns) predicted by the IMU alone from a
/// state at t_ns (pose, velocity and bias, e.g. a keyframe's after a VI BA): the samples of
/// `buffer` preintegrated from t_ns on (Forster et al., "On-Manifold Preintegration", T-RO
/// 2017), one interval after the other, at the state's bias, and the deltas solved for the
/// state at each time (imu::Preintegrated::Predict). Stops at the first time the buffer does
/// not cover; the result then has fewer poses than `times_ns`.
std::vector<core::SE3> PredictPosesFromState(const optimize::InertialState& state,
                                             core::TimestampNs t_ns,
                                             const std::vector<core::TimestampNs>& times_ns,
                                             const ImuBuffer& buffer, const imu::NoiseParams& noise,
                                             const Eigen::Vector3d& g_w);

}  // namespace panoair::slam
