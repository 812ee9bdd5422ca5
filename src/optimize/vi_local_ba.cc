#include "optimize/vi_local_ba.h"

#include <ceres/manifold.h>
#include <ceres/sphere_manifold.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <shared_mutex>
#include <utility>

#include "optimize/inertial_cost.h"
#include "optimize/pose_manifold.h"

namespace panoair::optimize {
namespace {

BAProblemOptions VisualOptions(const ViLocalBAOptions& options) {
  BAProblemOptions visual;
  visual.residual = options.residual;
  visual.max_iterations = options.max_iterations;
  visual.first_stage_iterations = options.first_stage_iterations;
  visual.second_stage_keeps_trust_region = options.second_stage_keeps_trust_region;
  visual.huber_delta = options.huber_delta;
  visual.chi2_threshold = options.chi2_threshold;
  visual.num_threads = options.num_threads;
  visual.remove_outliers = options.remove_outliers;
  visual.visual_weight = 1.0 / (options.visual_noise_px * options.visual_noise_px);
  visual.linear_solver = options.linear_solver;
  visual.abort = options.abort;
  visual.deadline = options.deadline;
  return visual;
}

const map::Keyframe* InertialKeyframe(const map::Map& map, map::KeyframeId id) {
  if (id == map::kNoId) return nullptr;
  const map::Keyframe* kf = map.keyframe(id);
  if (kf == nullptr || kf->bad || !kf->inertial.has_value()) return nullptr;
  return kf;
}

void ToArray(const Eigen::Vector3d& v, std::array<double, 3>* a) {
  Eigen::Map<Eigen::Vector3d>(a->data()) = v;
}

}  // namespace

ViBAProblem GatherViBAProblem(const map::Map& map, map::KeyframeId current,
                              const ViLocalBAOptions& options) {
  ViBAProblem problem;
  if (InertialKeyframe(map, current) == nullptr || options.window < 1) return problem;
  // The window, newest first, along the time chain (ORB-SLAM3 follows mPrevKF).
  std::vector<map::KeyframeId> chain{current};
  map::KeyframeId fixed = map::kNoId;
  while (true) {
    const map::KeyframeId previous = map.keyframe(chain.back())->inertial->previous;
    if (InertialKeyframe(map, previous) == nullptr) break;
    if (static_cast<int>(chain.size()) == options.window) {
      fixed = previous;
      break;
    }
    chain.push_back(previous);
  }
  // The velocity and biases of the keyframe whose pose is fixed: the one before the window,
  // free unless fix_edge_state (see there).
  bool oldest_state_free = !options.fix_edge_state;
  const bool edge_before_window = fixed != map::kNoId;
  if (fixed == map::kNoId) {
    // The chain reached its start: its oldest keyframe holds the gauge (4 dof are unobservable
    // with an IMU: position and yaw; its pose fixes 6, the extra 2 are the tilt, which
    // estimate_gravity frees). A local window fixes its velocity and biases too (ORB-SLAM3), the
    // young map's anchor; the full BA with estimate_gravity leaves them free, since fixed they
    // would pin the scale and the biases of the whole chain to the initial guess.
    if (chain.size() < 2) return problem;
    fixed = chain.back();
    chain.pop_back();
    oldest_state_free = options.estimate_gravity;
  }
  std::reverse(chain.begin(), chain.end());  // oldest first

  // Local landmarks: the non-bad ones the window sees, in id order.
  const std::vector<map::LandmarkId> landmarks = map.LandmarksOf(chain);

  // Fixed covisible keyframes: the other observers, by the number of local landmarks they see.
  std::map<map::KeyframeId, bool> fixed_by_id;  // pose blocks in id order
  for (map::KeyframeId id : chain) fixed_by_id[id] = false;
  fixed_by_id[fixed] = true;
  std::map<map::KeyframeId, int> shared;
  for (map::LandmarkId lm : landmarks) {
    for (const auto& [kf_id, ref] : map.landmark(lm)->observations) {
      if (fixed_by_id.count(kf_id) > 0) continue;
      const map::Keyframe* kf = map.keyframe(kf_id);
      if (kf != nullptr && !kf->bad) ++shared[kf_id];
    }
  }
  std::vector<std::pair<int, map::KeyframeId>> by_count;
  for (const auto& [id, count] : shared) by_count.emplace_back(-count, id);
  std::sort(by_count.begin(), by_count.end());
  const int num_covisible =
      std::min(static_cast<int>(by_count.size()), std::max(0, options.max_fixed_keyframes));
  for (int k = 0; k < num_covisible; ++k) fixed_by_id[by_count[k].second] = true;

  problem.visual = BuildBAProblem(map, fixed_by_id, landmarks);
  const BAProblem& visual = problem.visual;
  std::map<map::KeyframeId, int> pose_index;
  for (std::size_t i = 0; i < visual.poses.size(); ++i) {
    pose_index[visual.poses[i].id] = static_cast<int>(i);
  }

  // The inertial chain: the fixed keyframe, then the window, oldest first.
  std::vector<map::KeyframeId> states{fixed};
  states.insert(states.end(), chain.begin(), chain.end());
  for (std::size_t k = 0; k < states.size(); ++k) {
    const map::KeyframeInertial& inertial = *map.keyframe(states[k])->inertial;
    ViBAProblem::State state;
    state.pose = pose_index.at(states[k]);
    state.fixed = k == 0 && !oldest_state_free;
    ToArray(inertial.v_w, &state.v_w);
    ToArray(inertial.bias.gyro, &state.bg);
    ToArray(inertial.bias.accel, &state.ba);
    problem.states.push_back(state);
    if (k > 0 && inertial.previous == states[k - 1] && inertial.from_previous != nullptr) {
      ViBAProblem::InertialEdge edge;
      edge.from = static_cast<int>(k) - 1;
      edge.to = static_cast<int>(k);
      edge.preintegrated = inertial.from_previous;
      problem.inertial_edges.push_back(edge);
    }
  }
  const ViBAProblem::State& edge_state = problem.states.front();
  if (edge_before_window && !edge_state.fixed && options.edge_bias_prior_s > 0.0 &&
      !problem.inertial_edges.empty() && problem.inertial_edges.front().from == 0) {
    const imu::NoiseParams& noise = problem.inertial_edges.front().preintegrated->noise();
    const double root_s = std::sqrt(options.edge_bias_prior_s);
    problem.edge_bias_prior = map.keyframe(fixed)->inertial->bias;
    problem.edge_bias_prior_sigma_gyro = noise.gyroscope_random_walk * root_s;
    problem.edge_bias_prior_sigma_accel = noise.accelerometer_random_walk * root_s;
  }
  if (!edge_before_window && options.estimate_gravity &&
      options.start_bias_prior_sigma_gyro > 0.0 && options.start_bias_prior_sigma_accel > 0.0) {
    problem.edge_bias_prior = options.start_bias_prior;
    problem.edge_bias_prior_sigma_gyro = options.start_bias_prior_sigma_gyro;
    problem.edge_bias_prior_sigma_accel = options.start_bias_prior_sigma_accel;
  }
  return problem;
}

void SolveViBAProblem(const camera::Equirectangular& camera, const core::SE3& T_b_c,
                      const Eigen::Vector3d& g_w, const ViLocalBAOptions& options,
                      ViBAProblem* problem, BAStats* stats) {
  const double gravity_magnitude = g_w.norm();
  Eigen::Map<Eigen::Vector3d>(problem->gravity_direction.data()) = g_w / gravity_magnitude;
  ceres::SphereManifold<3> sphere;  // outlives the solve (the problem does not own it)
  const auto add_inertial = [&](ceres::Problem* ceres_problem,
                                ceres::ParameterBlockOrdering* ordering) {
    double* gravity = problem->gravity_direction.data();
    if (options.estimate_gravity) {
      ceres_problem->AddParameterBlock(gravity, 3, &sphere);
      ordering->AddElementToGroup(gravity, 2);
    }
    for (ViBAProblem::State& state : problem->states) {
      for (double* block : {state.v_w.data(), state.bg.data(), state.ba.data()}) {
        ceres_problem->AddParameterBlock(block, 3);
        // Group 2, after the poses of group 1: Ceres orders the blocks of a group by address,
        // and the states and the poses live in separate allocations whose relative address
        // varies from run to run; separate groups keep the reduced system's column order, and
        // so the result, reproducible.
        ordering->AddElementToGroup(block, 2);
        if (state.fixed) ceres_problem->SetParameterBlockConstant(block);
      }
    }
    for (const ViBAProblem::InertialEdge& edge : problem->inertial_edges) {
      ViBAProblem::State& i = problem->states[edge.from];
      ViBAProblem::State& j = problem->states[edge.to];
      double* pose_i = problem->visual.poses[i.pose].block.data();
      double* pose_j = problem->visual.poses[j.pose].block.data();
      // No robust kernel: the preintegration is trusted (ORB-SLAM3's LocalInertialBA).
      if (options.estimate_gravity) {
        ceres_problem->AddResidualBlock(
            new InertialGravityCost(edge.preintegrated, gravity_magnitude), nullptr, pose_i,
            i.v_w.data(), i.bg.data(), i.ba.data(), pose_j, j.v_w.data(), gravity);
      } else {
        ceres_problem->AddResidualBlock(new InertialCost(edge.preintegrated, g_w), nullptr, pose_i,
                                        i.v_w.data(), i.bg.data(), i.ba.data(), pose_j,
                                        j.v_w.data());
      }
      ceres_problem->AddResidualBlock(new BiasWalkCost(edge.preintegrated->bias_walk_covariance()),
                                      nullptr, i.bg.data(), i.ba.data(), j.bg.data(), j.ba.data());
    }
    if (problem->edge_bias_prior_sigma_gyro > 0.0 && problem->edge_bias_prior_sigma_accel > 0.0) {
      ViBAProblem::State& edge_state = problem->states.front();
      ceres_problem->AddResidualBlock(
          new BiasPriorCost(problem->edge_bias_prior, problem->edge_bias_prior_sigma_gyro,
                            problem->edge_bias_prior_sigma_accel),
          nullptr, edge_state.bg.data(), edge_state.ba.data());
    }
  };
  SolveBAProblem(camera, T_b_c, VisualOptions(options), &problem->visual, stats, add_inertial);
  if (stats->residuals > 0) {
    stats->residuals += 2 * static_cast<int>(problem->inertial_edges.size());
  }
}

void ApplyViBAProblem(const camera::Equirectangular& camera, const core::SE3& T_b_c,
                      const ViLocalBAOptions& options, const ViBAProblem& problem, map::Map* map,
                      BAStats* stats) {
  if (!problem.visual.solved) return;
  ApplyBAProblem(camera, T_b_c, VisualOptions(options), problem.visual, map, stats);
  for (const ViBAProblem::State& state : problem.states) {
    if (state.fixed) continue;
    map::Keyframe* kf = map->mutable_keyframe(problem.visual.poses[state.pose].id);
    if (kf == nullptr || kf->bad || !kf->inertial.has_value()) continue;
    kf->inertial->v_w = Eigen::Map<const Eigen::Vector3d>(state.v_w.data());
    kf->inertial->bias.gyro = Eigen::Map<const Eigen::Vector3d>(state.bg.data());
    kf->inertial->bias.accel = Eigen::Map<const Eigen::Vector3d>(state.ba.data());
  }
}

BAStats ViLocalBundleAdjustment(map::Map& map, map::KeyframeId current,
                                const camera::Equirectangular& camera, const core::SE3& T_b_c,
                                const Eigen::Vector3d& g_w, const ViLocalBAOptions& options,
                                core::SO3* R_new_old) {
  if (R_new_old != nullptr) *R_new_old = core::SO3();
  BAStats stats;
  ViBAProblem problem;
  {
    std::shared_lock lock(map.mutex());
    problem = GatherViBAProblem(map, current, options);
    SetRollingShutterMotion(map, camera.height(), options.line_delay_s, &problem.visual);
  }
  if (problem.states.empty()) return stats;
  SolveViBAProblem(camera, T_b_c, g_w, options, &problem, &stats);
  if (!problem.visual.solved) return stats;
  {
    std::unique_lock lock(map.mutex());
    ApplyViBAProblem(camera, T_b_c, options, problem, &map, &stats);
    if (options.estimate_gravity) {
      const Eigen::Vector3d estimated =
          Eigen::Map<const Eigen::Vector3d>(problem.gravity_direction.data()).normalized();
      const core::SO3 R(Eigen::Quaterniond::FromTwoVectors(estimated, g_w.normalized()));
      map.ApplyScaledRotation(R, 1.0);
      if (R_new_old != nullptr) *R_new_old = R;
    }
  }
  return stats;
}

}  // namespace panoair::optimize
