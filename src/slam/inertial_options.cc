#include "slam/inertial_options.h"

#include <limits>
#include <stdexcept>
#include <string>

namespace panoair::slam {

void InertialOptions::Check() const {
  init.Check();
  if (ba.window < 2) throw std::invalid_argument("inertial.ba.window must be >= 2");
  if (!(dead_reckoning_s >= 0)) throw std::invalid_argument("inertial.dead_reckoning_s >= 0");
  if (!(max_keyframe_gap_s > 0)) throw std::invalid_argument("inertial.max_keyframe_gap_s > 0");
  if (!(reintegrate_bias_change > 0)) {
    throw std::invalid_argument("inertial.reintegrate_bias_change must be > 0");
  }
  if (!(max_mapping_lag_s >= 0)) throw std::invalid_argument("inertial.max_mapping_lag_s >= 0");
}

void ParseInertialOptions(core::ConfigNode node, InertialOptions* o) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  node.Get("enabled", &o->enabled);
  node.Get("rolling_shutter_correction", &o->rolling_shutter_correction);
  {
    const FrameReference fallback = o->frame_reference;
    std::string text = fallback == FrameReference::kKeyframe    ? "keyframe"
                       : fallback == FrameReference::kLastFrame ? "last_frame"
                                                                : "last_frame_until_mapped";
    node.Get("frame_reference", &text);
    if (text == "keyframe") {
      o->frame_reference = FrameReference::kKeyframe;
    } else if (text == "last_frame_until_mapped") {
      o->frame_reference = FrameReference::kLastFrameUntilMapped;
    } else if (text == "last_frame") {
      o->frame_reference = FrameReference::kLastFrame;
    } else {
      node.Fail(
          "frame_reference",
          "expected 'keyframe', 'last_frame_until_mapped' or 'last_frame', got '" + text + "'");
    }
  }
  node.GetInRange("dead_reckoning_s", &o->dead_reckoning_s, 0.0, 10.0);
  node.GetInRange("max_keyframe_gap_s", &o->max_keyframe_gap_s, 0.05, 10.0);
  node.GetInRange("min_keyframes_before_culling", &o->min_keyframes_before_culling, 0, 100000);
  node.GetInRange("keyframe_interval_before_init_s", &o->keyframe_interval_before_init_s, 0.01,
                  10.0);
  node.Get("tracking_waits_before_init", &o->tracking_waits_before_init);
  node.GetInRange("max_mapping_lag_s", &o->max_mapping_lag_s, 0.0, 3600.0);
  node.GetInRange("reintegrate_bias_change", &o->reintegrate_bias_change, 1e-6, 10.0);
  node.GetInRange("visual_noise_px", &o->visual_noise_px, 0.01, 100.0);
  {
    core::ConfigNode init = node.Child("init");
    optimize::InertialInitOptions& s = o->init.solver;
    init.GetInRange("min_keyframes", &s.min_keyframes, 3, 1000);
    init.GetInRange("min_duration_s", &s.min_duration_s, 0.1, 60.0);
    init.GetInRange("min_acceleration_excitation", &s.min_acceleration_excitation, 0.0, 100.0);
    init.GetInRange("prior_gyro_bias_information", &s.prior_gyro_bias_information, 0.0, kInf);
    init.GetInRange("prior_accel_bias_information", &s.prior_accel_bias_information, 0.0, kInf);
    init.GetInRange("visual_position_sigma", &s.visual_position_sigma_m, 0.0, 10.0);
    init.GetInRange("visual_rotation_sigma_rad", &s.visual_rotation_sigma_rad, 0.0, 1.0);
    init.Get("model_position_offsets", &s.model_position_offsets);
    init.GetInRange("max_scale_sigma", &s.max_scale_sigma, 1e-6, 10.0);
    init.GetInRange("max_gravity_sigma_rad", &s.max_gravity_sigma_rad, 1e-6, 3.2);
    init.Get("refine_after_s", &o->init.refine_after_s);
    init.Get("refine_after_init", &o->init.refine_after_init);
    init.Get("refine_shift_after_late_start", &o->init.refine_shift_after_late_start);
    init.GetInRange("full_ba_window", &o->init.full_ba_window, 2, 100000);
    init.GetInRange("full_ba_iterations", &o->init.full_ba_iterations, 1, 1000);
    init.GetInRange("final_ba_iterations", &o->init.final_ba_iterations, 0, 10000);
    init.GetInRange("final_ba_first_stage_iterations", &o->init.final_ba_first_stage_iterations, 1,
                    10000);
    init.Get("final_ba_keeps_trust_region", &o->init.final_ba_keeps_trust_region);
    init.GetInRange("final_ba_min_fps", &o->init.final_ba_min_fps, 0.0, 1e6);
    init.GetInRange("final_ba_visual_noise_px", &o->init.final_ba_visual_noise_px, 0.0, 100.0);
    init.Get("full_ba_gravity", &o->init.full_ba_gravity);
    init.Get("vi_start_ba_bias_prior", &o->init.vi_start_ba_bias_prior);
    init.GetInRange("refine_min_sigma_ratio", &o->init.refine_min_sigma_ratio, 1e-3, 100.0);
    init.GetInRange("refine_visual_ba_iterations", &o->init.refine_visual_ba_iterations, 0, 1000);
    init.GetInRange("refine_visual_ba_hold_scale_sigma", &o->init.refine_visual_ba_hold_scale_sigma,
                    0.0, 1.0);
    init.GetInRange("confirm_max_scale_sigma", &o->init.confirm_max_scale_sigma, 1e-6, 10.0);
    init.Finish();
  }
  {
    core::ConfigNode ba = node.Child("ba");
    ba.GetInRange("window", &o->ba.window, 2, 1000);
    ba.GetInRange("max_fixed_keyframes", &o->ba.max_fixed_keyframes, 0, 100000);
    ba.Get("fix_edge_state", &o->ba.fix_edge_state);
    ba.GetInRange("edge_bias_prior_s", &o->ba.edge_bias_prior_s, 0.0, 1e6);
    ba.GetInRange("max_iterations", &o->ba.max_iterations, 1, 1000);
    ba.GetInRange("chi2_threshold", &o->ba.chi2_threshold, 0.1, kInf);
    ba.Get("stops_on_new_keyframe", &o->ba_stops_on_new_keyframe);
    ba.Finish();
  }
  {
    core::ConfigNode pose = node.Child("pose");
    pose.GetInRange("rounds", &o->pose.rounds, 1, 20);
    pose.GetInRange("iterations_per_round", &o->pose.iterations_per_round, 1, 100);
    pose.GetInRange("chi2_threshold", &o->pose.chi2_threshold, 0.1, kInf);
    pose.Finish();
  }
  node.Finish();
  try {
    o->Check();
  } catch (const std::invalid_argument& e) {
    node.Fail("", e.what());
  }
}

}  // namespace panoair::slam
