#pragma once

#include "core/se3.h"
#include "core/time.h"
#include "map/ids.h"

namespace panoair::slam {

/// A tracked frame's pose relative to the keyframes around it in time: the newest keyframe
/// when it was tracked (reference), and the next one once it exists. Its output pose blends
/// the two by time, so that it follows the map's later corrections at both ends (System).
struct FrameRecord {
  core::TimestampNs t_ns = 0;
  map::KeyframeId reference = map::kNoId;
  core::SE3 T_ref_b;  ///< body at t_ns in the reference keyframe's body frame
  map::KeyframeId next = map::kNoId;
  core::SE3 T_next_b;
  core::TimestampNs reference_t_ns = 0;
  core::TimestampNs next_t_ns = 0;
};

}  // namespace panoair::slam
