#include "optimize/pose_only.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>

#include "optimize/pose_manifold.h"
#include "optimize/pose_visual_problem.h"

namespace panoair::optimize {
namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

// ORB-SLAM2/3 PoseOptimization drops the robust kernel from the third round on (it == 2):
// by then the gross outliers are excluded and plain least squares is the efficient estimator.
constexpr int kHuberRounds = 2;
// Six unknowns need at least three points (two residuals each).
constexpr int kMinObservations = 3;
// A round stops when the step is below this (metres and radians: a micrometre / microradian
// is far below what 0.1 px of noise can resolve) or when an accepted step lowers the cost by
// less than this fraction (Ceres' default function_tolerance). The Huber rounds converge only
// linearly (IRLS weights delta / |r| on the outliers); their job is to classify, which needs
// no more digits.
constexpr double kStepTolerance = 1e-7;
constexpr double kCostTolerance = 1e-6;
constexpr double kInitialLambda = 1e-4;
constexpr double kMaxLambda = 1e8;

// One round of Levenberg-Marquardt from `pose` (updated in place). Returns true when it stopped
// on a convergence test rather than on the iteration cap.
bool RunRound(const PoseVisualProblem& problem, const std::vector<bool>& active, bool huber,
              double delta, int iterations, double* pose) {
  const PoseManifold manifold;
  PoseLinearization lin = problem.Linearize(pose, active, huber, delta);
  double lambda = kInitialLambda;
  double trial[7];
  for (int it = 0; it < iterations; ++it) {
    Matrix6d A = lin.H;
    // Marquardt's scaling by the diagonal keeps metres and radians comparable; the floor keeps
    // A positive definite when a direction is unobserved.
    A.diagonal() += lambda * lin.H.diagonal().cwiseMax(1e-12);
    const Vector6d dx = A.ldlt().solve(-lin.g);
    if (!dx.allFinite()) return false;
    manifold.Plus(pose, dx.data(), trial);
    const PoseLinearization next = problem.Linearize(trial, active, huber, delta);
    if (next.cost < lin.cost) {
      const double decrease = lin.cost - next.cost;
      std::copy(trial, trial + 7, pose);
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

}  // namespace

PoseOnlyResult OptimizePose(const camera::Equirectangular& camera, const core::SE3& T_b_c,
                            const core::SE3& T_w_b_initial,
                            const std::vector<PoseObservation>& observations,
                            const PoseOnlyOptions& options) {
  PoseOnlyResult result;
  result.T_w_b = T_w_b_initial;
  const std::size_t n = observations.size();
  result.inlier.assign(n, true);
  if (static_cast<int>(n) < kMinObservations) {
    result.inlier.assign(n, false);
    return result;
  }
  const PoseVisualProblem problem(camera, T_b_c, observations, options.residual);
  const double delta = std::sqrt(options.chi2_threshold);
  double pose[7];
  PoseToBlock(T_w_b_initial, pose);
  // The first round takes every observation with a defined residual, gross outliers too (the
  // Huber kernel bounds their pull); later rounds take the inliers of the previous one.
  std::vector<double> chi2;
  problem.Chi2(pose, &chi2);
  std::vector<bool> active(n);
  int num_active = 0;
  for (std::size_t i = 0; i < n; ++i) {
    active[i] = std::isfinite(chi2[i]);
    num_active += active[i];
  }
  bool converged = false;
  std::vector<bool> previous_active;
  bool previous_huber = false;
  for (int round = 0; round < options.rounds; ++round) {
    if (num_active < kMinObservations) {
      converged = false;
      break;
    }
    const bool huber = options.use_huber && round < kHuberRounds;
    // The same problem from the point where the last round converged would only confirm it.
    if (converged && huber == previous_huber && active == previous_active) break;
    converged = RunRound(problem, active, huber, delta, options.iterations_per_round, pose);
    previous_active = active;
    previous_huber = huber;
    // Re-test every observation, the excluded ones too: a match rejected at a poor early pose
    // comes back once the pose is good (ORB-SLAM recomputes the error of level-1 edges).
    problem.Chi2(pose, &chi2);
    num_active = 0;
    for (std::size_t i = 0; i < n; ++i) {
      active[i] = chi2[i] <= options.chi2_threshold;
      num_active += active[i];
    }
  }
  result.T_w_b = BlockToPose(pose);
  result.num_inliers = 0;
  for (std::size_t i = 0; i < n; ++i) {
    result.inlier[i] = chi2[i] <= options.chi2_threshold;
    result.num_inliers += result.inlier[i];
  }
  const bool finite = std::all_of(pose, pose + 7, [](double v) { return std::isfinite(v); });
  result.converged = converged && finite && result.num_inliers >= kMinObservations;
  return result;
}

}  // namespace panoair::optimize
