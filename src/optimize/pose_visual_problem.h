#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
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

/// One round of Levenberg-Marquardt of the pose solvers (OptimizePose's 6 dof,
/// OptimizePoseInertial's 15) from *state, updated in place. `linearize(state)` returns the
/// normal equations (members H, g, cost; cost infinite where a residual is undefined) and
/// `retract(state, dx)` applies a tangent step. Marquardt's damping by the diagonal keeps the
/// units comparable. A round stops when the step is below 1e-7 (metres, radians: far below
/// what 0.1 px of noise can resolve) or an accepted step lowers the cost by less than 1e-6 of
/// it (Ceres' default function_tolerance); the Huber rounds converge only linearly, and their
/// job is to classify, which needs no more digits. Returns true when it stopped on such a test
/// rather than on the iteration cap.
template <int N, typename State, typename Linearize, typename Retract>
bool RunLevenbergMarquardtRound(const Linearize& linearize, const Retract& retract, int iterations,
                                State* state) {
  constexpr double kStepTolerance = 1e-7;
  constexpr double kCostTolerance = 1e-6;
  constexpr double kMaxLambda = 1e8;
  auto lin = linearize(*state);
  if (!std::isfinite(lin.cost)) return false;
  double lambda = 1e-4;
  for (int it = 0; it < iterations; ++it) {
    Eigen::Matrix<double, N, N> A = lin.H;
    // The floor keeps A positive definite when a direction is unobserved.
    A.diagonal() += lambda * lin.H.diagonal().cwiseMax(1e-12);
    const Eigen::Matrix<double, N, 1> dx = A.ldlt().solve(-lin.g);
    if (!dx.allFinite()) return false;
    State trial = retract(*state, dx);
    auto next = linearize(trial);
    if (next.cost < lin.cost) {
      const double decrease = lin.cost - next.cost;
      *state = trial;
      const bool small_cost = decrease <= kCostTolerance * lin.cost;
      lin = next;
      lambda = std::max(lambda * 0.1, 1e-12);
      if (dx.norm() < kStepTolerance || small_cost) return true;
    } else {
      if (dx.norm() < kStepTolerance) return true;  // at the minimum to rounding
      lambda *= 10.0;
      if (lambda > kMaxLambda) return true;  // no descent left: a (local) minimum
    }
  }
  return false;
}

}  // namespace panoair::optimize
