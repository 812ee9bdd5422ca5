#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/se3.h"
#include "core/time.h"
#include "imu/noise_model.h"
#include "map/ids.h"
#include "optimize/pose_inertial.h"
#include "slam/frame_record.h"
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

/// What RepredictRecordsFromState moved.
struct RepredictedRecords {
  int moved = 0;
  double largest_move_m = 0.0;  ///< of a record's position relative to the keyframe
};

/// After an IMU update's VI BA: the records from index `first` on whose reference is
/// `keyframe` (taken at keyframe_t_ns, with the updated `state`) and that were tracked after
/// it, up to max_span_ns after it, take T_ref_b from the state and the IMU
/// (PredictPosesFromState), relative to the state's pose. They were tracked in the map before
/// the update, whose scale may have drifted; over a second or so the IMU alone carries a pose
/// to centimetres. Records are in time order; the others are left as they are, and so are
/// those the buffer does not cover yet.
RepredictedRecords RepredictRecordsFromState(
    std::vector<FrameRecord>* records, std::size_t first, map::KeyframeId keyframe,
    core::TimestampNs keyframe_t_ns, const optimize::InertialState& state, const ImuBuffer& buffer,
    const imu::NoiseParams& noise, const Eigen::Vector3d& g_w, core::TimestampNs max_span_ns);

}  // namespace panoair::slam
