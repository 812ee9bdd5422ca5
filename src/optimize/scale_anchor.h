#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>

#include "optimize/ba_problem.h"

namespace panoair::optimize {

/// Holds the scale gauge of a visual-only BA with one fixed keyframe: the distance from the
/// fixed keyframe's position to another pose's stays d0 (residual (|p - p_fixed| - d0) /
/// sigma), on a PoseManifold block. A monocular BA's cost is the same for every scale of the map
/// about its fixed keyframe, and Levenberg-Marquardt's damping does not hold that direction: the
/// full-map BA before an IMU refinement grew a metric 60 s map by up to 1.47x (seq02, 3 s hover at
/// the start), and the refinement had to shrink it back onto a map bent meanwhile.
class ScaleAnchorCost final : public ceres::SizedCostFunction<1, 7> {
 public:
  /// sigma: the residual's unit (map units), e.g. 1e-4 d0.
  ScaleAnchorCost(const Eigen::Vector3d& p_fixed_w, double d0, double sigma);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  Eigen::Vector3d p_fixed_w_;
  double d0_;
  double sigma_;
};

/// The anchor for `problem`: its first fixed pose and the free pose farthest from it (the
/// longest lever on the scale), added to ceres_problem with relative stiffness
/// `relative_sigma` (sigma = relative_sigma * d0). No-op without a fixed pose, a free one, or
/// when every free pose sits on the fixed one. The pose blocks are already in ceres_problem.
void AddScaleAnchor(BAProblem* problem, double relative_sigma, ceres::Problem* ceres_problem);

}  // namespace panoair::optimize
