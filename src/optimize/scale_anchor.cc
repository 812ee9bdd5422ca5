#include "optimize/scale_anchor.h"

#include <algorithm>

#include "optimize/pose_manifold.h"

namespace panoair::optimize {

ScaleAnchorCost::ScaleAnchorCost(const Eigen::Vector3d& p_fixed_w, double d0, double sigma)
    : p_fixed_w_(p_fixed_w), d0_(d0), sigma_(sigma) {}

bool ScaleAnchorCost::Evaluate(double const* const* parameters, double* residuals,
                               double** jacobians) const {
  // Pose block [p_w, q_w_b xyzw]: only the position enters.
  const Eigen::Map<const Eigen::Vector3d> p_w(parameters[0]);
  const Eigen::Vector3d delta = p_w - p_fixed_w_;
  const double d = delta.norm();
  if (!(d > 0)) return false;
  residuals[0] = (d - d0_) / sigma_;
  if (jacobians != nullptr && jacobians[0] != nullptr) {
    // PoseManifold's convention: the first 6 columns are the Jacobian w.r.t. its tangent
    // [dp, dphi], p <- p + R_w_b dp.
    const Eigen::Matrix3d R_w_b = BlockToPose(parameters[0]).so3().matrix();
    Eigen::Map<Eigen::Matrix<double, 1, 7, Eigen::RowMajor>> J(jacobians[0]);
    J.setZero();
    J.head<3>() = delta.transpose() * R_w_b / (d * sigma_);
  }
  return true;
}

void AddScaleAnchor(BAProblem* problem, double relative_sigma, ceres::Problem* ceres_problem) {
  const auto fixed = std::find_if(problem->poses.begin(), problem->poses.end(),
                                  [](const BAProblem::Pose& pose) { return pose.fixed; });
  if (fixed == problem->poses.end()) return;
  const Eigen::Vector3d p_fixed_w(fixed->block[0], fixed->block[1], fixed->block[2]);
  BAProblem::Pose* farthest = nullptr;
  double d0 = 0;
  for (BAProblem::Pose& pose : problem->poses) {
    if (pose.fixed) continue;
    const double d =
        (Eigen::Vector3d(pose.block[0], pose.block[1], pose.block[2]) - p_fixed_w).norm();
    if (d > d0) {
      d0 = d;
      farthest = &pose;
    }
  }
  if (farthest == nullptr) return;
  ceres_problem->AddResidualBlock(new ScaleAnchorCost(p_fixed_w, d0, relative_sigma * d0), nullptr,
                                  farthest->block.data());
}

}  // namespace panoair::optimize
