#include "optimize/inertial_init_lever_arm.h"

#include <cmath>
#include <vector>

namespace panoair::optimize {
namespace {

// Relative change of the scale between two passes at which the fixed point is reached.
constexpr double kFixedPointTolerance = 1e-3;

// Whether the solve reached its optimum, so that its scale can place the IMU: a converged
// estimate that only failed the conditioning gate still has a usable scale.
bool Converged(const InertialInitResult& result) {
  return result.status == InertialInitStatus::kSuccess ||
         result.status == InertialInitStatus::kPoorlyConditioned;
}

}  // namespace

InertialInitResult InitializeInertialWithLeverArm(std::span<const InertialInitKeyframe> keyframes,
                                                  const Eigen::Vector3d& t_b_c,
                                                  const InertialInitOptions& options) {
  // A 10 cm lever arm turning with the body adds centimetres of apparent motion per keyframe
  // interval, enough to bias the scale by ~15 % (measured on short_loop).
  InertialInitResult result = InitializeInertial(keyframes, options);
  if (t_b_c.norm() == 0) return result;
  std::vector<InertialInitKeyframe> shifted(keyframes.begin(), keyframes.end());
  for (int pass = 0; pass < 3; ++pass) {
    // Shifted by a scale that is not the optimum's (a solve that did not converge, the linear
    // guess), the positions move by a lever arm many times too long or too short, and the
    // next solve starts from a broken geometry; such an attempt fails whatever the passes do,
    // and each pass is another full solve (the mapping thread's 100-190 ms per attempt).
    if (!Converged(result) || !(result.scale > 0)) break;
    const double scale = result.scale;
    for (std::size_t i = 0; i < keyframes.size(); ++i) {
      const core::SE3& T = keyframes[i].T_w_b;
      shifted[i].T_w_b = core::SE3(T.so3(), T.translation() - (T.so3() * t_b_c) / scale);
    }
    result = InitializeInertial(shifted, options);
    // The fixed point: the shift depends on the scale only through 1 / s (seq04: 0.4 % from
    // the first pass to the second, then 1e-5).
    if (std::abs(result.scale / scale - 1.0) < kFixedPointTolerance) break;
  }
  return result;
}

}  // namespace panoair::optimize
