#include "slam/imu_pose_prediction.h"

#include <algorithm>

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

RepredictedRecords RepredictRecordsFromState(
    std::vector<FrameRecord>* records, std::size_t first, map::KeyframeId keyframe,
    core::TimestampNs keyframe_t_ns, const optimize::InertialState& state, const ImuBuffer& buffer,
    const imu::NoiseParams& noise, const Eigen::Vector3d& g_w, core::TimestampNs max_span_ns) {
  std::vector<std::size_t> indices;
  std::vector<core::TimestampNs> times_ns;
  for (std::size_t i = first; i < records->size(); ++i) {
    const FrameRecord& r = (*records)[i];
    if (r.reference != keyframe || r.t_ns <= keyframe_t_ns) continue;
    if (r.t_ns - keyframe_t_ns > max_span_ns) break;
    indices.push_back(i);
    times_ns.push_back(r.t_ns);
  }
  const std::vector<core::SE3> poses =
      PredictPosesFromState(state, keyframe_t_ns, times_ns, buffer, noise, g_w);
  const core::SE3 T_b_w = state.T_w_b.Inverse();
  RepredictedRecords result;
  result.moved = static_cast<int>(poses.size());
  for (int k = 0; k < result.moved; ++k) {
    FrameRecord& r = (*records)[indices[k]];
    const core::SE3 T_ref_b = T_b_w * poses[k];
    result.largest_move_m =
        std::max(result.largest_move_m, (T_ref_b.translation() - r.T_ref_b.translation()).norm());
    r.T_ref_b = T_ref_b;
  }
  return result;
}

}  // namespace panoair::slam
