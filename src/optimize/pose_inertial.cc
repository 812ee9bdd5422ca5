#include "optimize/pose_inertial.h"

#include <ceres/loss_function.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include <array>
#include <cassert>
#include <cmath>
#include <limits>

#include "optimize/ba_problem.h"
#include "optimize/inertial_cost.h"
#include "optimize/pose_manifold.h"
#include "optimize/reprojection_cost.h"

namespace panoair::optimize {
namespace {

// ORB-SLAM3 drops the robust kernel from the third round on, as in PoseOptimization.
constexpr int kHuberRounds = 2;

// A state as Ceres blocks.
struct StateBlocks {
  std::array<double, 7> pose{};
  std::array<double, 3> v{}, bg{}, ba{};

  explicit StateBlocks(const InertialState& s) {
    PoseToBlock(s.T_w_b, pose.data());
    Eigen::Map<Eigen::Vector3d>(v.data()) = s.v_w;
    Eigen::Map<Eigen::Vector3d>(bg.data()) = s.bias.gyro;
    Eigen::Map<Eigen::Vector3d>(ba.data()) = s.bias.accel;
  }
  InertialState ToState() const {
    InertialState s;
    s.T_w_b = BlockToPose(pose.data());
    s.v_w = Eigen::Map<const Eigen::Vector3d>(v.data());
    s.bias.gyro = Eigen::Map<const Eigen::Vector3d>(bg.data());
    s.bias.accel = Eigen::Map<const Eigen::Vector3d>(ba.data());
    return s;
  }
  bool AllFinite() const {
    for (const auto* a : {v.data(), bg.data(), ba.data()}) {
      for (int k = 0; k < 3; ++k) {
        if (!std::isfinite(a[k])) return false;
      }
    }
    for (double x : pose) {
      if (!std::isfinite(x)) return false;
    }
    return true;
  }
};

// chi2 = sigma^2 |r|^2 of every observation at the frame's pose (infinity where undefined).
std::vector<double> Chi2(const camera::Equirectangular& camera, const core::SE3& T_b_c,
                         camera::ResidualKind kind, const core::SE3& T_w_b,
                         const std::vector<PoseObservation>& observations) {
  std::vector<double> chi2(observations.size());
  for (std::size_t k = 0; k < observations.size(); ++k) {
    const std::optional<double> c =
        ObservationChi2(camera, T_w_b, T_b_c, observations[k].obs, kind, observations[k].p_w);
    chi2[k] = c.value_or(std::numeric_limits<double>::infinity());
  }
  return chi2;
}

}  // namespace

PoseInertialResult OptimizePoseInertial(
    const camera::Equirectangular& camera, const core::SE3& T_b_c, const Eigen::Vector3d& g_w,
    const InertialState& reference,
    const std::shared_ptr<const imu::Preintegrated>& reference_to_frame,
    const InertialState& initial, const std::vector<PoseObservation>& observations,
    const PoseInertialOptions& options) {
  assert(reference_to_frame != nullptr);
  const std::size_t n = observations.size();
  PoseInertialResult result;
  result.state = initial;
  result.inlier.assign(n, false);

  StateBlocks ref(reference);
  StateBlocks frame(initial);
  PoseManifold manifold;
  ceres::HuberLoss huber(std::sqrt(options.chi2_threshold));
  const double visual_weight = 1.0 / (options.visual_noise_px * options.visual_noise_px);
  ceres::ScaledLoss weighted_huber(&huber, visual_weight, ceres::DO_NOT_TAKE_OWNERSHIP);
  ceres::ScaledLoss weighted(nullptr, visual_weight, ceres::DO_NOT_TAKE_OWNERSHIP);
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.num_threads = 1;
  solver_options.max_num_iterations = options.iterations_per_round;
  solver_options.logging_type = ceres::SILENT;

  // The first round takes every observation with a defined residual (Huber bounds the gross
  // ones); later rounds the inliers of the previous round.
  std::vector<double> chi2 = Chi2(camera, T_b_c, options.residual, initial.T_w_b, observations);
  std::vector<bool> active(n);
  for (std::size_t k = 0; k < n; ++k) active[k] = std::isfinite(chi2[k]);
  bool converged = false;
  for (int round = 0; round < options.rounds; ++round) {
    const bool use_huber = options.use_huber && round < kHuberRounds;
    ceres::Problem::Options problem_options;
    problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(problem_options);
    problem.AddParameterBlock(ref.pose.data(), 7, &manifold);
    problem.AddParameterBlock(frame.pose.data(), 7, &manifold);
    problem.AddResidualBlock(new InertialCost(reference_to_frame, g_w), nullptr, ref.pose.data(),
                             ref.v.data(), ref.bg.data(), ref.ba.data(), frame.pose.data(),
                             frame.v.data());
    problem.AddResidualBlock(new BiasWalkCost(reference_to_frame->bias_walk_covariance()), nullptr,
                             ref.bg.data(), ref.ba.data(), frame.bg.data(), frame.ba.data());
    for (double* block : {ref.pose.data(), ref.v.data(), ref.bg.data(), ref.ba.data()}) {
      problem.SetParameterBlockConstant(block);
    }
    for (std::size_t k = 0; k < n; ++k) {
      if (!active[k]) continue;
      problem.AddResidualBlock(new PoseOnlyReprojectionCost(&camera, T_b_c, observations[k].obs,
                                                            options.residual, observations[k].p_w),
                               use_huber ? &weighted_huber : &weighted, frame.pose.data());
    }
    const StateBlocks before = frame;
    ceres::Solver::Summary summary;
    ceres::Solve(solver_options, &problem, &summary);
    if (!summary.IsSolutionUsable() || !frame.AllFinite()) {
      frame = before;
      converged = false;
      break;
    }
    converged = summary.termination_type == ceres::CONVERGENCE;
    // Re-test every observation, the excluded ones too (ORB-SLAM re-evaluates them).
    chi2 = Chi2(camera, T_b_c, options.residual, BlockToPose(frame.pose.data()), observations);
    for (std::size_t k = 0; k < n; ++k) active[k] = chi2[k] <= options.chi2_threshold;
  }
  result.state = frame.ToState();
  result.num_inliers = 0;
  for (std::size_t k = 0; k < n; ++k) {
    result.inlier[k] = chi2[k] <= options.chi2_threshold;
    result.num_inliers += result.inlier[k];
  }
  result.converged = converged && frame.AllFinite();
  return result;
}

}  // namespace panoair::optimize
