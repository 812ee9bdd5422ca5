#include "slam/vi_initializer.h"

#include <cmath>
#include <mutex>
#include <shared_mutex>
#include <stdexcept>

#include "optimize/global_ba.h"
#include "optimize/inertial_init_lever_arm.h"

namespace panoair::slam {

void ViInitializerOptions::Check() const {
  solver.Check();
  for (std::size_t i = 0; i < refine_after_s.size(); ++i) {
    if (!(refine_after_s[i] > 0) || (i > 0 && !(refine_after_s[i] > refine_after_s[i - 1]))) {
      throw std::invalid_argument("inertial.refine_after_s must be positive and ascending");
    }
  }
  if (!(confirm_max_scale_sigma > 0)) {
    throw std::invalid_argument("inertial.init.confirm_max_scale_sigma must be positive");
  }
  if (refine_visual_ba_iterations < 0) {
    throw std::invalid_argument("inertial.init.refine_visual_ba_iterations must be >= 0");
  }
  if (!(refine_visual_ba_hold_scale_sigma >= 0)) {
    throw std::invalid_argument("inertial.init.refine_visual_ba_hold_scale_sigma must be >= 0");
  }
  if (!(refine_min_sigma_ratio > 0)) {
    throw std::invalid_argument("inertial.init.refine_min_sigma_ratio must be positive");
  }
  if (full_ba_window < 2) throw std::invalid_argument("inertial.full_ba_window must be >= 2");
  if (final_ba_iterations < 0) {
    throw std::invalid_argument("inertial.init.final_ba_iterations must be >= 0");
  }
  if (final_ba_first_stage_iterations < 1) {
    throw std::invalid_argument("inertial.init.final_ba_first_stage_iterations must be >= 1");
  }
  if (full_ba_iterations < 1) {
    throw std::invalid_argument("inertial.full_ba_iterations must be >= 1");
  }
}

ViInitializer::ViInitializer(const ViInitializerOptions& options, const core::SE3& T_b_c_visual,
                             const core::SE3& T_b_c, double line_delay_s)
    : options_(options), T_b_c_visual_(T_b_c_visual), T_b_c_(T_b_c), line_delay_s_(line_delay_s) {
  options_.Check();
}

void ViInitializer::Reset() {
  metric_ = false;
  sigma_in_force_ = 0.0;
  initialized_ = false;
  refinements_done_ = 0;
  vi_start_t_ns_ = 0;
  late_start_shift_s_ = 0.0;
  attempts_ = 0;
  last_.reset();
}

bool ViInitializer::Due(const map::Map& map) const {
  std::shared_lock lock(map.mutex());
  const std::vector<map::KeyframeId> chain = optimize::InertialChain(map);
  if (chain.size() < 2) return false;
  const double span_s =
      1e-9 * static_cast<double>(map.keyframe(chain.back())->t_ns - map.keyframe(chain[0])->t_ns);
  if (!initialized_) {
    return static_cast<int>(chain.size()) >= options_.solver.min_keyframes &&
           span_s >= options_.solver.min_duration_s;
  }
  return RefinementDue(span_s, map.keyframe(chain.back())->t_ns);
}

bool ViInitializer::RefinementDue(double map_span_s, core::TimestampNs newest_t_ns) const {
  if (refinements_done_ >= options_.refine_after_s.size()) return false;
  const double schedule_time_s = options_.refine_after_init
                                     ? core::NsToSeconds(newest_t_ns - vi_start_t_ns_)
                                     : map_span_s - late_start_shift_s_;
  return schedule_time_s >= options_.refine_after_s[refinements_done_];
}

std::optional<MapTransform> ViInitializer::Solve(const map::Map& map) {
  std::vector<optimize::InertialInitKeyframe> chain;
  {
    std::shared_lock lock(map.mutex());
    chain = optimize::CollectInertialKeyframes(map);
  }
  if (chain.size() < 2) return std::nullopt;
  const double map_time_s = 1e-9 * static_cast<double>(chain.back().t_ns - chain.front().t_ns);
  MapTransform transform;
  transform.map_time_s = map_time_s;
  if (!initialized_) {
    if (static_cast<int>(chain.size()) < options_.solver.min_keyframes ||
        map_time_s < options_.solver.min_duration_s) {
      return std::nullopt;
    }
    ++attempts_;
    if (!metric_) {
      // The monocular map's body is the camera centre; the IMU is T_b_c's lever arm away.
      transform.result =
          optimize::InitializeInertialWithLeverArm(chain, T_b_c_.translation(), options_.solver);
      transform.first = true;
      // The monocular body is the camera centre (T_b_c_visual has no lever arm); the IMU's is
      // T_b_c's: T_w_b = T_w_c T_c_b, so T_old_new = T_b_c_visual T_b_c^-1.
      transform.T_old_new_body = T_b_c_visual_ * T_b_c_.Inverse();
    } else {
      // Provisionally metric: the keyframes' bodies are the IMU's already, the estimate is
      // solved afresh (scale ~1) on the longer chain.
      transform.result = optimize::InitializeInertial(chain, options_.solver);
    }
    transform.confirms = transform.result.success &&
                         transform.result.scale_sigma <= options_.confirm_max_scale_sigma;
  } else {
    if (!RefinementDue(map_time_s, chain.back().t_ns)) return std::nullopt;
    ++refinements_done_;  // a failed refinement is not retried: the map is usable as it is
    optimize::InertialInitOptions refine = options_.solver;
    refine.min_keyframes = 3;
    refine.min_duration_s = 0;
    refine.min_acceleration_excitation = 0;
    refine.max_scale_sigma = options_.confirm_max_scale_sigma;
    // Afresh on the visual optimum (PrepareRefinement): the keyframes' velocities are those of
    // the bent map, not a guess to start from.
    transform.result = optimize::InitializeInertial(chain, refine);
  }
  last_ = transform.result;
  if (!transform.result.success) return std::nullopt;
  if (initialized_ &&
      transform.result.scale_sigma > options_.refine_min_sigma_ratio * sigma_in_force_) {
    return std::nullopt;  // not better determined than the estimate in force
  }
  transform.R_new_old = transform.result.R_wg.Inverse();
  transform.scale = transform.result.scale;
  return transform;
}

void ViInitializer::Apply(const MapTransform& transform, map::Map* map) {
  map->ApplyScaledRotation(transform.R_new_old, transform.scale);
  // Velocities of the result in the chain's time order (that of CollectInertialKeyframes);
  // every keyframe takes the shared bias, and its preintegration is reintegrated at it (the
  // first-order correction is for small changes, the initial bias may be far off).
  const std::vector<map::KeyframeId> chain = optimize::InertialChain(*map);
  for (std::size_t k = 0; k < chain.size() && k < transform.result.velocities.size(); ++k) {
    map->mutable_keyframe(chain[k])->inertial->v_w = transform.result.velocities[k];
  }
  for (const auto& [id, kf_const] : map->keyframes()) {
    map::Keyframe* kf = map->mutable_keyframe(id);
    if (!kf->inertial) continue;
    kf->inertial->bias = transform.result.bias;
    if (kf->inertial->from_previous) {
      auto reintegrated = std::make_shared<imu::Preintegrated>(*kf->inertial->from_previous);
      reintegrated->Reintegrate(transform.result.bias);
      kf->inertial->from_previous = std::move(reintegrated);
    }
  }
  if (transform.first) map->TransformBodyFrames(transform.T_old_new_body);
  metric_ = true;
  sigma_in_force_ = transform.result.scale_sigma;
  if (transform.confirms && !initialized_) {
    initialized_ = true;
    if (!chain.empty()) {
      vi_start_t_ns_ = map->keyframe(chain.back())->t_ns;
      const double vi_start_span_s =
          core::NsToSeconds(vi_start_t_ns_ - map->keyframe(chain[0])->t_ns);
      // Only a start that finds two or more refinements due shifts the schedule: one due at
      // once is the schedule as it was (and as every flight but seq05 had it).
      const std::vector<double>& times = options_.refine_after_s;
      if (options_.refine_shift_after_late_start && times.size() >= 2 &&
          vi_start_span_s >= times[1]) {
        late_start_shift_s_ = vi_start_span_s - times[0];
      }
    }
  }
  map->set_imu_initialized(initialized_);
}

bool ViInitializer::PrepareRefinement(map::Map& map, const camera::Equirectangular& camera,
                                      camera::ResidualKind residual, int num_threads) const {
  if (!initialized_ || options_.refine_visual_ba_iterations <= 0) return false;
  optimize::GlobalBAOptions visual;
  visual.residual = residual;
  visual.max_iterations = options_.refine_visual_ba_iterations;
  visual.line_delay_s = line_delay_s_;
  visual.num_threads = num_threads;
  visual.hold_scale_sigma = options_.refine_visual_ba_hold_scale_sigma;
  optimize::GlobalBundleAdjustment(map, camera, T_b_c_, visual);
  return true;
}

optimize::BAStats ViInitializer::FullBundleAdjustment(
    map::Map& map, const camera::Equirectangular& camera, const Eigen::Vector3d& g_w,
    camera::ResidualKind residual, int window, int iterations, core::SO3* R_new_old,
    int num_threads, const FullBAStages& stages) const {
  optimize::ViLocalBAOptions ba;
  ba.residual = residual;
  ba.window = window;
  ba.max_iterations = iterations;
  ba.first_stage_iterations = stages.first_stage_iterations;
  ba.second_stage_keeps_trust_region = stages.second_stage_keeps_trust_region;
  ba.deadline = stages.deadline;
  ba.estimate_gravity = options_.full_ba_gravity;
  const optimize::InertialInitOptions& solver = options_.solver;
  if (stages.bias_prior && solver.prior_gyro_bias_information > 0.0 &&
      solver.prior_accel_bias_information > 0.0) {
    ba.start_bias_prior = solver.bias_prior;
    ba.start_bias_prior_sigma_gyro = 1.0 / std::sqrt(solver.prior_gyro_bias_information);
    ba.start_bias_prior_sigma_accel = 1.0 / std::sqrt(solver.prior_accel_bias_information);
  }
  ba.visual_noise_px = stages.visual_noise_px.value_or(options_.visual_noise_px);
  ba.line_delay_s = line_delay_s_;
  ba.num_threads = num_threads;
  map::KeyframeId newest;
  {
    std::shared_lock lock(map.mutex());
    newest = map.last_keyframe();
  }
  return optimize::ViLocalBundleAdjustment(map, newest, camera, T_b_c_, g_w, ba, R_new_old);
}

}  // namespace panoair::slam
