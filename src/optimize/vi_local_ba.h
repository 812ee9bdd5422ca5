#pragma once

#include <ceres/types.h>

#include <Eigen/Core>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <vector>

#include "camera/equirectangular.h"
#include "camera/erp_residual.h"
#include "core/se3.h"
#include "imu/preintegration.h"
#include "map/map.h"
#include "optimize/ba_problem.h"

namespace panoair::optimize {

/// Visual-inertial local bundle adjustment, as ORB-SLAM3's Optimizer::LocalInertialBA (Campos
/// et al., T-RO 2021, Sec. V-A and Eq. 4-5; residuals of Forster et al., T-RO 2017).
struct ViLocalBAOptions {
  camera::ResidualKind residual = camera::ResidualKind::kTangent;
  /// Free keyframes: the last `window` in time ending at `current` (ORB-SLAM3 maxOpt = 10).
  int window = 10;
  /// Cap on the keyframes outside the window that see local landmarks and enter as fixed
  /// poses with visual residuals only (ORB-SLAM3 maxFixKF = 200); the ones sharing the most
  /// local landmarks are taken (ties by id).
  int max_fixed_keyframes = 200;
  /// Also hold the velocity and biases of the keyframe before the window, whose pose is fixed
  /// (ORB-SLAM3). false leaves them free, tied to the window by the inertial and bias-walk
  /// residuals of the interval into it. Held, they are a hard prior from an older solve: the
  /// window must then move at that estimate's velocity, i.e. at the scale the map had then,
  /// and over a long flight each window pulled its stretch of the map to a different scale.
  /// 120 s seq02 flight, sequential: local scale (5 s baselines) from +0.9 % to -2.2 %, Sim3
  /// ATE 0.581 m held; +0.3 to +0.8 %, 0.077 m free (monocular: 0.115 m; docs/BENCHMARKS.md,
  /// session 10).
  bool fix_edge_state = false;
  /// With that state free: a prior on its biases at their current estimate, whose covariance
  /// is the IMU's bias random walk over this many seconds (sigma = random_walk * sqrt(s)), so
  /// that a window cannot shift all its biases at no cost; 0: none. The velocity stays free.
  double edge_bias_prior_s = 0.0;
  int max_iterations = 10;
  /// As BAProblemOptions::first_stage_iterations (unset: half of max_iterations).
  std::optional<int> first_stage_iterations;
  /// As BAProblemOptions::second_stage_keeps_trust_region.
  bool second_stage_keeps_trust_region = false;
  double huber_delta = std::sqrt(5.991);  ///< sigma-weighted pixels, visual residuals only
  double chi2_threshold = 5.991;          ///< 2 dof 95 %: observations above are removed
  /// Standard deviation (level-0 pixels at the equator) of a keypoint's position, which
  /// weighs the visual residuals against the inertial ones (information sigma^2 / noise^2).
  /// The Huber and chi-square tests above are unaffected: they stay on sigma-weighted pixels.
  double visual_noise_px = 1.0;
  int num_threads = 1;  ///< 1: bit-for-bit reproducible
  bool remove_outliers = true;
  /// Rolling shutter: the camera's line delay (s); > 0 predicts each observation with the pose
  /// at its row's time from its keyframe's motion (SetRollingShutterMotion).
  double line_delay_s = 0.0;
  /// Unset: ChooseLinearSolver (DENSE_SCHUR for a window). Landmarks are always eliminated.
  std::optional<ceres::LinearSolverType> linear_solver;
  /// The gravity direction is a free unit vector (InertialGravityCost) and the map is rotated
  /// afterwards so that gravity is g_w again. For the full VI BA after an IMU initialisation,
  /// when the window reaches the start of the chain: the oldest keyframe's pose then holds the
  /// gauge and the world's tilt is observable. A local window keeps gravity fixed. When the
  /// window reaches the chain's start, the oldest keyframe's velocity and biases are then free
  /// too (its pose alone holds the gauge).
  bool estimate_gravity = false;
  /// With estimate_gravity, once the window reaches the chain's start: a Gaussian prior on the
  /// oldest keyframe's biases (the bias walk carries it along the chain), about
  /// start_bias_prior with these sigmas per axis; 0 drops it. Without it the BA trades the
  /// accelerometer bias against the tilt freely (b_a ~ g * tilt): where the flight turns
  /// little, two seconds of map cannot tell them apart, and a wrong split is a fake
  /// acceleration that the local BAs then follow for seconds (ORB-SLAM3's FullInertialBA at the
  /// initialisation has priors priorG and priorA on the biases for the same reason).
  imu::ImuBias start_bias_prior;
  double start_bias_prior_sigma_gyro = 0.0;
  double start_bias_prior_sigma_accel = 0.0;
  /// Optional: the solve stops at the next iteration once *abort is true (ORB-SLAM's
  /// mbAbortBA, raised when a new keyframe arrives); the iterate reached so far is kept.
  const std::atomic<bool>* abort = nullptr;
  /// Optional wall-clock limit (BAProblemOptions::deadline).
  std::optional<std::chrono::steady_clock::time_point> deadline;
};

/// The copy of the map a VI local BA optimises (see BAProblem): the visual part plus, per
/// keyframe of the inertial chain (the window and the fixed keyframe before it, oldest first),
/// its velocity and biases, and the preintegrations linking consecutive ones.
struct ViBAProblem {
  BAProblem visual;
  struct State {
    int pose = -1;                ///< index into visual.poses
    std::array<double, 3> v_w{};  ///< m/s, world
    std::array<double, 3> bg{};   ///< rad/s
    std::array<double, 3> ba{};   ///< m/s^2
    /// The state whose pose is fixed in `visual` (states[0]) holds its v and biases too: the
    /// keyframe before the window with fix_edge_state, the chain's oldest keyframe when the
    /// window reaches it unless estimate_gravity.
    bool fixed = false;
  };
  std::vector<State> states;
  /// states[from] -> states[to] (to = from + 1): InertialCost and BiasWalkCost.
  struct InertialEdge {
    int from = -1;
    int to = -1;
    std::shared_ptr<const imu::Preintegrated> preintegrated;
  };
  std::vector<InertialEdge> inertial_edges;
  /// The gravity direction, world frame, unit; a free block when options.estimate_gravity.
  std::array<double, 3> gravity_direction{0.0, 0.0, -1.0};
  /// The prior on states[0]'s biases and its sigmas (rad/s, m/s^2); sigmas 0: no prior.
  /// states[0] is the keyframe before the window (options.edge_bias_prior_s: its estimate at
  /// the gather) or the chain's start (options.start_bias_prior).
  imu::ImuBias edge_bias_prior;
  double edge_bias_prior_sigma_gyro = 0.0;
  double edge_bias_prior_sigma_accel = 0.0;
};

/// Gathers the problem of ViLocalBundleAdjustment: the window follows inertial->previous from
/// `current` (keyframes without an inertial state or bad end it); the keyframe before the
/// window has the fixed pose (its velocity and biases free unless options.fix_edge_state),
/// or, when there is none, the window's oldest keyframe has it, with its velocity and biases
/// fixed unless options.estimate_gravity (so the problem keeps its gauge; a window of one then
/// yields an empty problem). Local landmarks are the non-bad ones the window sees; up to
/// options.max_fixed_keyframes other observers of them enter as fixed poses. Blocks, edges and
/// states come in a fixed order, so the solve is reproducible. The caller holds map.mutex()
/// (shared suffices).
ViBAProblem GatherViBAProblem(const map::Map& map, map::KeyframeId current,
                              const ViLocalBAOptions& options);

/// Solves in place with no lock held: SolveBAProblem's two-stage Levenberg-Marquardt (Huber
/// sigma-weighted ERP residuals, landmarks Schur-eliminated) plus, per inertial edge, an
/// InertialCost (gravity g_w, world z up) and a BiasWalkCost of its preintegration; velocities
/// and biases are free blocks of the free keyframes. stats->residuals counts the visual
/// residuals plus two per inertial edge.
void SolveViBAProblem(const camera::Equirectangular& camera, const core::SE3& T_b_c,
                      const Eigen::Vector3d& g_w, const ViLocalBAOptions& options,
                      ViBAProblem* problem, BAStats* stats);

/// ApplyBAProblem (outlier removal, poses, points, landmark appearance) plus the free
/// keyframes' velocities and biases. Keyframes erased, bad or without an inertial state since
/// the gather are skipped. The caller holds map.mutex() uniquely.
void ApplyViBAProblem(const camera::Equirectangular& camera, const core::SE3& T_b_c,
                      const ViLocalBAOptions& options, const ViBAProblem& problem, map::Map* map,
                      BAStats* stats);

/// Visual-inertial local BA of the window ending at keyframe `current` (see
/// GatherViBAProblem): per free keyframe pose, velocity, gyro and accel bias (ORB-SLAM3 keeps
/// one bias per keyframe, linked by bias random-walk residuals); the keyframe before the
/// window with its pose fixed and linked to the window's first by its inertial and bias-walk
/// residuals.
/// Locking as RunBundleAdjustment: gather under the shared lock, solve with none, write back
/// under the unique lock; the caller must not hold map.mutex(). Returns empty stats when
/// `current` is unknown, bad, has no inertial state, or there is nothing to optimise.
///
/// The preintegrations are not reintegrated here: the inertial residual corrects them to first
/// order in b - linearisation bias (Forster et al. 2017, Sec. VI-C). When a keyframe's bias
/// estimate ends far from its from_previous->linearization_bias() (the first-order error
/// grows with |db|^2), the caller should replace from_previous by a copy reintegrated at the
/// new bias (Preintegrated::Reintegrate), with a threshold of its choosing.
///
/// With options.estimate_gravity the map is then rotated by the minimal rotation R_new_old
/// that takes the estimated gravity direction onto g_w's (Map::ApplyScaledRotation(R, 1)),
/// which *R_new_old receives when not null (the identity otherwise): whatever the caller keeps
/// in the world frame must follow it.
BAStats ViLocalBundleAdjustment(map::Map& map, map::KeyframeId current,
                                const camera::Equirectangular& camera, const core::SE3& T_b_c,
                                const Eigen::Vector3d& g_w, const ViLocalBAOptions& options,
                                core::SO3* R_new_old = nullptr);

}  // namespace panoair::optimize
