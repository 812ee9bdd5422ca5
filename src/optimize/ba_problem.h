#pragma once

#include <ceres/ordered_groups.h>
#include <ceres/problem.h>
#include <ceres/types.h>

#include <array>
#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <optional>
#include <vector>

#include "camera/equirectangular.h"
#include "camera/erp_residual.h"
#include "core/se3.h"
#include "feature/keypoint.h"
#include "map/map.h"
#include "optimize/reprojection_cost.h"

namespace panoair::optimize {

/// What one bundle adjustment did. Costs are Ceres' 1/2 sum rho(|r|^2) over the residuals
/// (r sigma-weighted, rho Huber), before and after the solve. solve_ms is the wall time of the
/// lock-free phase (building and solving the Ceres problem).
struct BAStats {
  int keyframes = 0;        ///< keyframes whose poses were optimised
  int fixed_keyframes = 0;  ///< keyframes in the problem held constant
  int landmarks = 0;
  int residuals = 0;
  int outliers_removed = 0;  ///< observations erased from the map
  int landmarks_erased = 0;  ///< landmarks left with fewer than 2 observations, so erased
  double initial_cost = 0, final_cost = 0;
  int iterations = 0;  ///< Levenberg-Marquardt steps tried, both stages (accepted or not)
  double solve_ms = 0;
};

/// Settings shared by local and global BA (see LocalBAOptions, GlobalBAOptions).
struct BAProblemOptions {
  camera::ResidualKind residual = camera::ResidualKind::kTangent;
  int max_iterations = 10;
  /// Iterations of the first stage, with every observation, before the chi-square test drops
  /// the outliers and the rest run on the inliers (SolveBAProblem); unset: half of
  /// max_iterations.
  std::optional<int> first_stage_iterations;
  /// The second stage starts from the trust-region radius (Levenberg-Marquardt's inverse
  /// damping) the first ended with, instead of Ceres' default: restarted, its first steps are
  /// damped as for a cold start, and a function-tolerance stop can end it while a weak mode
  /// (the scale of a VI map) is still moving. Final VI BA on seq04: 46 -> 39 iterations, the
  /// same cost; with a 10-iteration first stage seq11 keeps 0.056 m (restarted: 0.350 m;
  /// docs/BENCHMARKS.md, session 21).
  bool second_stage_keeps_trust_region = false;
  double huber_delta = 2.447651936;  ///< sqrt(5.991)
  double chi2_threshold = 5.991;
  int num_threads = 1;
  bool remove_outliers = true;
  /// Multiplies the information of every reprojection residual (ceres::ScaledLoss); the
  /// Huber and chi-square tests stay on the sigma-weighted residual. A visual-only BA is
  /// unchanged by it; next to inertial residuals it says how many pixels a level-0 keypoint
  /// at the equator is really off: 1 / noise_px^2 (ViLocalBAOptions::visual_noise_px).
  double visual_weight = 1.0;
  /// Unset: ChooseLinearSolver picks by problem size. Set: forced (benchmarks compare).
  std::optional<ceres::LinearSolverType> linear_solver;
  /// Optional: the solve stops at the next iteration once *abort is true (the iterate reached
  /// so far is kept and written back); null never stops early.
  const std::atomic<bool>* abort = nullptr;
  /// Optional wall-clock limit: each stage gets the time left (Ceres' max_solver_time_in_seconds,
  /// checked once per iteration, so one iteration may overrun it), and the second stage is
  /// skipped once it has passed. The iterate reached is kept. Not reproducible: threaded mode.
  std::optional<std::chrono::steady_clock::time_point> deadline;
};

/// A copy of the part of the map one bundle adjustment optimises: taken under the map's
/// shared lock, solved with no lock held, written back under the unique lock. Blocks are
/// stored in the Ceres layouts (PoseManifold's 7 doubles, 3 doubles per point).
struct BAProblem {
  struct Pose {
    map::KeyframeId id = map::kNoId;
    std::array<double, 7> block{};  ///< T_w_b as [p_w, q_w_b xyzw]
    bool fixed = false;
  };
  struct Point {
    map::LandmarkId id = map::kNoId;
    std::array<double, 3> p_w{};
  };
  /// Keyframe poses[pose] sees landmark points[point] through keypoint `ref`.
  struct Edge {
    int pose = -1;
    int point = -1;
    map::FeatureRef ref;
    ErpObservation obs;
  };
  std::vector<Pose> poses;
  std::vector<Point> points;
  std::vector<Edge> edges;
  bool solved = false;  ///< Ceres returned a usable solution
};

/// The observation a keypoint gives the reprojection residual (sigma = keypoint.sigma).
ErpObservation ObservationOf(const feature::Keypoint& keypoint);

/// Information-weighted squared error sigma^2 |r|^2 of one observation (with its rolling-shutter
/// term, if any), or nullopt when the residual is undefined (behind the observed bearing's
/// tangent plane, on the polar axis).
std::optional<double> ObservationChi2(const camera::Equirectangular& camera, const core::SE3& T_w_b,
                                      const core::SE3& T_b_c, const ErpObservation& obs,
                                      camera::ResidualKind kind, const Eigen::Vector3d& p_w);

/// chi2 = sigma^2 |r|^2 of every edge at the problem's current values (infinity where the
/// residual is undefined), the rotations formed once per pose (PoseOnlyResidual); edges with a
/// rolling-shutter term are evaluated at their row's pose.
std::vector<double> EdgeChi2(const camera::Equirectangular& camera, const core::SE3& T_b_c,
                             camera::ResidualKind kind, const BAProblem& problem);

/// Copies `free_keyframes` (optimised; the map's first keyframe is always held fixed, the
/// gauge), the non-bad `landmarks`, their observations by non-bad keyframes, and every other
/// observing keyframe as a fixed pose (ORB-SLAM's local BA, Mur-Artal 2017). With no fixed
/// pose at all the oldest free keyframe is fixed, so the problem keeps a gauge. Blocks and
/// edges come in id order, so the problem, and the solve, are reproducible.
/// The caller holds map.mutex() (shared suffices).
BAProblem GatherBAProblem(const map::Map& map, const std::vector<map::KeyframeId>& free_keyframes,
                          const std::vector<map::LandmarkId>& landmarks);

/// Rolling shutter (optimize/rolling_shutter.h): sets every edge's row time and its keyframe's
/// motion, the angular rate inertial->gyro_b minus the keyframe's gyro bias and the velocity
/// inertial->v_w, so that each observation is predicted with the pose at its row's time.
/// Keyframes without an inertial state keep the global-shutter residual. No-op for
/// line_delay_s = 0. The caller holds map.mutex() (shared suffices).
void SetRollingShutterMotion(const map::Map& map, int height, double line_delay_s,
                             BAProblem* problem);

/// The problem of the given poses (keyframe id -> held fixed; blocks in id order) and
/// landmarks (non-bad ones, in the given order), with an edge for every observation of a
/// landmark by one of the poses; landmarks no pose sees are left out. The caller holds
/// map.mutex() (shared suffices) and passes keyframes that exist.
BAProblem BuildBAProblem(const map::Map& map, const std::map<map::KeyframeId, bool>& fixed_by_id,
                         const std::vector<map::LandmarkId>& landmarks);

/// DENSE_SCHUR while the reduced camera system is small, SPARSE_SCHUR beyond (the crossover
/// measured in bench/optimize_bench.cc).
ceres::LinearSolverType ChooseLinearSolver(int free_poses);

/// Runs Ceres (Levenberg-Marquardt, landmarks eliminated by the Schur complement) on the
/// problem in place, in two stages (ORB-SLAM2): max_iterations / 2 on every observation, then
/// the rest without those failing the chi-square test. Observations undefined at the start
/// stay out. Fills the counts (residuals: those in the solve), the costs (initial of the
/// first stage, final of the last) and solve_ms of `stats`. Needs no lock.
///
/// `extra`, when set, is called once the visual blocks and residuals are in the Ceres problem
/// and before the first solve, to add further blocks and residuals (the visual-inertial BA's
/// velocities, biases and inertial residuals). Blocks it adds must go into a group >= 1 of
/// `ordering` (kept in the reduced camera system; group 0, the landmarks, is eliminated; the
/// poses are group 1, and Ceres orders a group's blocks by address, so blocks from another
/// allocation belong in a group of their own for a reproducible solve).
/// Whatever it adds stays for both stages and owns no data that dies before the return.
using ExtraResiduals =
    std::function<void(ceres::Problem* problem, ceres::ParameterBlockOrdering* ordering)>;
void SolveBAProblem(const camera::Equirectangular& camera, const core::SE3& T_b_c,
                    const BAProblemOptions& options, BAProblem* problem, BAStats* stats,
                    const ExtraResiduals& extra = {});

/// Erases from the map the observations whose chi2 at the solution exceeds the threshold or is
/// undefined (and landmarks left with fewer than 2 observations), then writes the optimised
/// poses and points back and refreshes the landmarks' appearance. What was erased or marked
/// bad since the gather is skipped. The caller holds map.mutex() uniquely.
void ApplyBAProblem(const camera::Equirectangular& camera, const core::SE3& T_b_c,
                    const BAProblemOptions& options, const BAProblem& problem, map::Map* map,
                    BAStats* stats);

/// The three phases with the map's locks: `gather` under a shared lock, the solve with no lock
/// held, the write-back under a unique lock. The caller must not hold map.mutex(). `extra`,
/// when set, adds residuals on the gathered problem's blocks (SolveBAProblem's `extra`).
BAStats RunBundleAdjustment(
    map::Map& map, const camera::Equirectangular& camera, const core::SE3& T_b_c,
    const BAProblemOptions& options, const std::function<BAProblem(const map::Map&)>& gather,
    const std::function<void(BAProblem* problem, ceres::Problem* ceres_problem)>& extra = {});

}  // namespace panoair::optimize
