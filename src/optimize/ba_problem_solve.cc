#include <ceres/iteration_callback.h>
#include <ceres/loss_function.h>
#include <ceres/ordered_groups.h>
#include <ceres/problem.h>
#include <ceres/solver.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

#include "optimize/ba_problem.h"
#include "optimize/pose_manifold.h"

namespace panoair::optimize {
namespace {

// Up to this many free poses dense Cholesky of the reduced camera matrix (6n x 6n) beats
// SPARSE_SCHUR's block-sparse assembly and CHOLMOD. BM_GlobalBASolve on a corridor map (each
// keyframe covisible with ~14 others), CPU ms dense / sparse: 160 poses 793 / 989, 320 poses
// 3630 / 2186. Local BA (<= 20 poses, all covisible) is always dense.
constexpr int kDenseSchurMaxPoses = 200;

// Ends the solve when the owner of the flag asks (a new keyframe reached local mapping).
class AbortCallback : public ceres::IterationCallback {
 public:
  explicit AbortCallback(const std::atomic<bool>* abort) : abort_(abort) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    return abort_->load() ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
  }

 private:
  const std::atomic<bool>* abort_;
};

// Where a solve's time went (debug log): the large BAs are the ones worth tuning.
void LogSummary(const char* stage, const ceres::Solver::Summary& summary) {
  if (!spdlog::should_log(spdlog::level::debug)) return;
  spdlog::debug(
      "ba: {} {} iterations ({}), cost {:.4g} -> {:.4g}, {:.0f} ms: linear solver {:.0f}, "
      "residuals {:.0f}, jacobians {:.0f}, preprocessor {:.0f}",
      stage, summary.iterations.size(), ceres::TerminationTypeToString(summary.termination_type),
      summary.initial_cost, summary.final_cost, 1e3 * summary.total_time_in_seconds,
      1e3 * summary.linear_solver_time_in_seconds,
      1e3 * summary.residual_evaluation_time_in_seconds,
      1e3 * summary.jacobian_evaluation_time_in_seconds,
      1e3 * summary.preprocessor_time_in_seconds);
}

}  // namespace

ceres::LinearSolverType ChooseLinearSolver(int free_poses) {
  return free_poses <= kDenseSchurMaxPoses ? ceres::DENSE_SCHUR : ceres::SPARSE_SCHUR;
}

void SolveBAProblem(const camera::Equirectangular& camera, const core::SE3& T_b_c,
                    const BAProblemOptions& options, BAProblem* problem, BAStats* stats,
                    const ExtraResiduals& extra) {
  const auto start = std::chrono::steady_clock::now();
  problem->solved = false;
  stats->keyframes = 0;
  stats->fixed_keyframes = 0;
  for (const BAProblem::Pose& pose : problem->poses) {
    (pose.fixed ? stats->fixed_keyframes : stats->keyframes) += 1;
  }
  stats->landmarks = static_cast<int>(problem->points.size());
  if (problem->edges.empty()) return;

  // One manifold and one loss shared by all blocks; they outlive the ceres::Problem.
  PoseManifold manifold;
  ceres::HuberLoss huber(options.huber_delta);
  ceres::ScaledLoss weighted_huber(&huber, options.visual_weight, ceres::DO_NOT_TAKE_OWNERSHIP);
  ceres::LossFunction* loss = options.visual_weight == 1.0
                                  ? static_cast<ceres::LossFunction*>(&huber)
                                  : static_cast<ceres::LossFunction*>(&weighted_huber);
  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.enable_fast_removal = true;  // the outliers leave between the two stages
  ceres::Problem ceres_problem(problem_options);
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  for (BAProblem::Pose& pose : problem->poses) {
    ceres_problem.AddParameterBlock(pose.block.data(), 7, &manifold);
    if (pose.fixed) ceres_problem.SetParameterBlockConstant(pose.block.data());
    ordering->AddElementToGroup(pose.block.data(), 1);
  }
  for (BAProblem::Point& point : problem->points) {
    ceres_problem.AddParameterBlock(point.p_w.data(), 3);
    // Landmarks first: the Schur complement eliminates them (paper Eq. 8, E blocks).
    ordering->AddElementToGroup(point.p_w.data(), 0);
  }
  stats->residuals = 0;
  std::vector<ceres::ResidualBlockId> residual_ids(problem->edges.size(), nullptr);
  const std::vector<double> initial_chi2 = EdgeChi2(camera, T_b_c, options.residual, *problem);
  for (std::size_t i = 0; i < problem->edges.size(); ++i) {
    // An observation without a residual at the start (the point behind its tangent plane)
    // would make Ceres fail at the initial point; it carries no information, stays out, and
    // the outlier test after the solve removes it unless the solve brought it back in range.
    if (!std::isfinite(initial_chi2[i])) continue;
    const BAProblem::Edge& edge = problem->edges[i];
    residual_ids[i] = ceres_problem.AddResidualBlock(
        new ReprojectionCost(&camera, T_b_c, edge.obs, options.residual), loss,
        problem->poses[edge.pose].block.data(), problem->points[edge.point].p_w.data());
    ++stats->residuals;
  }
  if (stats->residuals == 0) return;
  if (extra) extra(&ceres_problem, ordering.get());

  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type =
      options.linear_solver.value_or(ChooseLinearSolver(stats->keyframes));
  // For ITERATIVE_SCHUR (BM_ViFullBASolve compares it): conjugate gradients on the implicit
  // Schur complement, preconditioned by its block diagonal (Agarwal et al., "Bundle
  // Adjustment in the Large", ECCV 2010). The direct solvers ignore it.
  solver_options.preconditioner_type = ceres::SCHUR_JACOBI;
  solver_options.num_threads = options.num_threads;
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
  AbortCallback abort_callback(options.abort);
  if (options.abort != nullptr) solver_options.callbacks.push_back(&abort_callback);
  if (stats->keyframes == 0) {
    // Only points move: a block-diagonal system that needs no Schur complement.
    solver_options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  } else {
    solver_options.linear_solver_ordering = ordering;
  }

  // Two stages as ORB-SLAM2's LocalBundleAdjustment (Mur-Artal & Tardos 2017): half the
  // iterations (or first_stage_iterations) with every observation under Huber, then the
  // observations failing the chi-square test leave and the rest of the iterations refine on the
  // inliers (Huber kept as insurance; the map is only changed later, by ApplyBAProblem). A gross
  // outlier left in for all iterations keeps pulling its landmark (a two-view landmark
  // runs off towards infinity) and, with it, the poorly damped monocular scale gauge.
  const int first_iterations =
      std::clamp(options.first_stage_iterations.value_or(options.max_iterations / 2), 1,
                 std::max(1, options.max_iterations));
  solver_options.max_num_iterations = first_iterations;
  // Seconds left before the deadline (a large number without one).
  const auto seconds_left = [&options] {
    if (!options.deadline) return 1e9;
    return std::chrono::duration<double>(*options.deadline - std::chrono::steady_clock::now())
        .count();
  };
  solver_options.max_solver_time_in_seconds = std::max(seconds_left(), 1e-3);
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &ceres_problem, &summary);
  LogSummary("first stage", summary);
  stats->initial_cost = summary.initial_cost;
  stats->final_cost = summary.final_cost;
  stats->iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
  problem->solved = summary.IsSolutionUsable();
  const int second_iterations = options.max_iterations - first_iterations;
  const bool aborted =
      (options.abort != nullptr && options.abort->load()) || !(seconds_left() > 0.0);
  if (problem->solved && second_iterations > 0 && !aborted) {
    int excluded = 0;
    const std::vector<double> chi2 = EdgeChi2(camera, T_b_c, options.residual, *problem);
    for (std::size_t i = 0; i < problem->edges.size(); ++i) {
      if (residual_ids[i] == nullptr || chi2[i] <= options.chi2_threshold) continue;
      ceres_problem.RemoveResidualBlock(residual_ids[i]);
      residual_ids[i] = nullptr;
      ++excluded;
    }
    if (excluded > 0 || summary.termination_type == ceres::NO_CONVERGENCE) {
      solver_options.max_num_iterations = second_iterations;
      solver_options.max_solver_time_in_seconds = std::max(seconds_left(), 1e-3);
      if (options.second_stage_keeps_trust_region && !summary.iterations.empty()) {
        solver_options.initial_trust_region_radius = std::min(
            summary.iterations.back().trust_region_radius, solver_options.max_trust_region_radius);
      }
      ceres::Solve(solver_options, &ceres_problem, &summary);
      LogSummary("second stage", summary);
      stats->final_cost = summary.final_cost;
      stats->iterations += summary.num_successful_steps + summary.num_unsuccessful_steps;
      problem->solved = summary.IsSolutionUsable();
    }
  }
  stats->solve_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace panoair::optimize
