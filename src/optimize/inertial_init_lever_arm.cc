#include "optimize/inertial_init_lever_arm.h"

#include <vector>

namespace panoair::optimize {

InertialInitResult InitializeInertialWithLeverArm(std::span<const InertialInitKeyframe> keyframes,
                                                  const Eigen::Vector3d& t_b_c,
                                                  const InertialInitOptions& options) {
  // A 10 cm lever arm turning with the body adds centimetres of apparent motion per keyframe
  // interval, enough to bias the scale by ~15 % (measured on short_loop).
  InertialInitResult result = InitializeInertial(keyframes, options);
  if (t_b_c.norm() == 0) return result;
  std::vector<InertialInitKeyframe> shifted(keyframes.begin(), keyframes.end());
  for (int pass = 0; pass < 3; ++pass) {
    const double scale = result.success ? result.scale : result.linear_scale;
    if (!(scale > 0)) break;
    for (std::size_t i = 0; i < keyframes.size(); ++i) {
      const core::SE3& T = keyframes[i].T_w_b;
      shifted[i].T_w_b = core::SE3(T.so3(), T.translation() - (T.so3() * t_b_c) / scale);
    }
    result = InitializeInertial(shifted, options);
  }
  return result;
}

}  // namespace panoair::optimize
