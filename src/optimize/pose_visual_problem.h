#pragma once

#include <Eigen/Core>
#include <vector>

#include "camera/equirectangular.h"
#include "camera/erp_residual.h"
#include "core/se3.h"
#include "optimize/pose_only_residual.h"

namespace panoair::optimize {

struct PoseObservation;

/// Gauss-Newton normal equations of a frame's visual observations at one pose, in
/// PoseManifold's tangent [dp, dphi]: H = sum w J^T J, g = sum w J^T r and cost = sum rho(|r|^2)
/// over the active observations (r sigma-weighted pixels, w the robust kernel's IRLS weight).
struct PoseLinearization {
  Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
  double cost = 0.0;
};

/// Huber on the squared norm s, as g2o's RobustKernelHuber: rho(s) = s inside, 2 d sqrt(s) - d^2
/// outside; its derivative is the IRLS weight of the residual.
void HuberOnSquaredNorm(double s, double delta, double* rho, double* weight);

/// The visual half of the pose optimisations (OptimizePose, OptimizePoseInertial): the ERP
/// reprojection residuals of fixed points seen by one frame, linearised on raw arrays.
/// `observations` must outlive it.
class PoseVisualProblem {
 public:
  PoseVisualProblem(const camera::Equirectangular& camera, const core::SE3& T_b_c,
                    const std::vector<PoseObservation>& observations, camera::ResidualKind kind);

  /// Normal equations over the active observations at `pose` (a PoseManifold block), with
  /// Huber of threshold `delta` when `huber`. A pose at which an active residual is undefined
  /// (behind the tangent plane, on the polar axis) costs infinity, so the step that reached it
  /// is rejected, as Ceres does when a cost function returns false.
  PoseLinearization Linearize(const double* pose, const std::vector<bool>& active, bool huber,
                              double delta) const;

  /// chi2 = |r|^2 (r sigma-weighted) of every observation at `pose`; infinity where the
  /// residual is undefined.
  void Chi2(const double* pose, std::vector<double>* chi2) const;

 private:
  bool Evaluate(const PoseOnlyResidual& residual, std::size_t i, Eigen::Vector2d* r,
                Eigen::Matrix<double, 2, 6>* J) const;

  PoseOnlyResidual residual_;
  const std::vector<PoseObservation>& observations_;
  std::vector<PoseOnlyResidual::Mount> mounts_;  // per observation
};

}  // namespace panoair::optimize
