#include "slam/imu_pose_prediction.h"

#include "imu/preintegration.h"
#include "imu/strapdown.h"

namespace panoair::slam {

std::vector<core::SE3> PredictPosesFromState(const optimize::InertialState& state,
                                             core::TimestampNs t_ns,
                                             const std::vector<core::TimestampNs>& times_ns,
                                             const ImuBuffer& buffer, const imu::NoiseParams& noise,
                                             const Eigen::Vector3d& g_w) {
  imu::NavState start;
  start.t_ns = t_ns;
  start.R_w_b = state.T_w_b.so3();
  start.p_w = state.T_w_b.translation();
  start.v_w = state.v_w;
  // One preintegration, extended interval by interval: each sample is integrated once.
  imu::Preintegrated since_start(state.bias, noise);
  core::TimestampNs integrated_to = t_ns;
  std::vector<core::SE3> poses;
  poses.reserve(times_ns.size());
  for (const core::TimestampNs t : times_ns) {
    if (t <= integrated_to || !buffer.IntegrateInto(integrated_to, t, &since_start)) break;
    integrated_to = t;
    const imu::NavState predicted = since_start.Predict(start, g_w, state.bias);
    poses.emplace_back(predicted.R_w_b, predicted.p_w);
  }
  return poses;
}

}  // namespace panoair::slam
