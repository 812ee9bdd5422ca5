#pragma once

// Observations of random landmarks around a camera, for the pose-optimisation tests.

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

#include "ba_test_scene.h"
#include "camera/equirectangular.h"
#include "core/se3.h"
#include "optimize/pose_only.h"

namespace panoair::optimize::testing {

/// `count` landmarks 3-10 m around the camera at T_w_c, seen with `noise_px` of pixel noise
/// (level 0, the keypoint's distortion-aware sigma).
inline std::vector<PoseObservation> RandomObservations(const camera::Equirectangular& camera,
                                                       const core::SE3& T_w_c, int count,
                                                       double noise_px, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, noise_px);
  std::vector<PoseObservation> observations;
  while (static_cast<int>(observations.size()) < count) {
    PoseObservation o;
    o.p_w = T_w_c.translation() + (3.0 + 7.0 * unit(rng)) * RandomUnit(rng);
    Eigen::Vector2d uv;
    if (!camera.Project(T_w_c.Inverse() * o.p_w, &uv)) continue;
    uv += Eigen::Vector2d(noise(rng), noise(rng));
    uv.x() = camera.WrapU(uv.x());
    uv.y() = std::clamp(uv.y(), 0.5, camera.height() - 0.5);
    o.obs.uv = uv;
    o.obs.bearing_c = camera.Unproject(uv);
    o.obs.sigma = camera.DistortionWeight(uv.y(), 0, kScaleFactor);
    observations.push_back(o);
  }
  return observations;
}

}  // namespace panoair::optimize::testing
