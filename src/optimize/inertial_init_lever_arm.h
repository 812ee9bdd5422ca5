#pragma once

#include <Eigen/Core>
#include <span>

#include "optimize/inertial_init.h"

namespace panoair::optimize {

/// InitializeInertial for keyframe poses of the camera centre (a monocular map's body: the
/// mount's rotation, no lever arm) with the IMU at t_b_c (metres, camera centre in the body).
/// The IMU sits at p - R_w_b t_b_c / scale in the map's units, so the estimate is repeated with
/// the positions moved there at the previous pass's scale: up to 3 passes of a fixed point
/// (the offset is small against the motion), ended once the scale moves by less than 0.1 %,
/// and none after a solve that did not converge (its scale would place the IMU anywhere; the
/// attempt fails anyway). A zero t_b_c is one plain InitializeInertial.
InertialInitResult InitializeInertialWithLeverArm(std::span<const InertialInitKeyframe> keyframes,
                                                  const Eigen::Vector3d& t_b_c,
                                                  const InertialInitOptions& options = {});

}  // namespace panoair::optimize
