#include "optimize/pose_only.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "optimize/pose_manifold.h"
#include "optimize/pose_visual_problem.h"

namespace panoair::optimize {
namespace {

// ORB-SLAM2/3 PoseOptimization drops the robust kernel from the third round on (it == 2):
// by then the gross outliers are excluded and plain least squares is the efficient estimator.
constexpr int kHuberRounds = 2;
// Six unknowns need at least three points (two residuals each).
constexpr int kMinObservations = 3;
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
  const PoseManifold manifold;
  const double delta = std::sqrt(options.chi2_threshold);
  std::array<double, 7> pose;
  PoseToBlock(T_w_b_initial, pose.data());
  // The first round takes every observation with a defined residual, gross outliers too (the
  // Huber kernel bounds their pull); later rounds take the inliers of the previous one.
  std::vector<double> chi2;
  problem.Chi2(pose.data(), &chi2);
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
    converged = RunLevenbergMarquardtRound<6>(
        [&](const std::array<double, 7>& p) {
          return problem.Linearize(p.data(), active, huber, delta);
        },
        [&manifold](const std::array<double, 7>& p, const Eigen::Matrix<double, 6, 1>& dx) {
          std::array<double, 7> out;
          manifold.Plus(p.data(), dx.data(), out.data());
          return out;
        },
        options.iterations_per_round, &pose);
    previous_active = active;
    previous_huber = huber;
    // Re-test every observation, the excluded ones too: a match rejected at a poor early pose
    // comes back once the pose is good (ORB-SLAM recomputes the error of level-1 edges).
    problem.Chi2(pose.data(), &chi2);
    num_active = 0;
    for (std::size_t i = 0; i < n; ++i) {
      active[i] = chi2[i] <= options.chi2_threshold;
      num_active += active[i];
    }
  }
  result.T_w_b = BlockToPose(pose.data());
  result.num_inliers = 0;
  for (std::size_t i = 0; i < n; ++i) {
    result.inlier[i] = chi2[i] <= options.chi2_threshold;
    result.num_inliers += result.inlier[i];
  }
  const bool finite =
      std::all_of(pose.begin(), pose.end(), [](double v) { return std::isfinite(v); });
  result.converged = converged && finite && result.num_inliers >= kMinObservations;
  return result;
}

}  // namespace panoair::optimize
