// config/erp_vi.yaml promises that an absent key keeps the default it shows: the values it
// sets must be the library's defaults, or a user who trims the file gets another system.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "common/temp_path.h"
#include "feature/orb_extractor.h"
#include "slam/config.h"

namespace panoair::slam {
namespace {

TEST(ConfigDefaultsTest, TheViFileShowsTheInertialDefaults) {
  const SystemOptions file =
      LoadSystemOptions(std::filesystem::path(PANOAIR_SOURCE_DIR) / "config/erp_vi.yaml");
  const InertialOptions defaults;
  const InertialOptions& read = file.inertial;
  EXPECT_TRUE(read.enabled);
  EXPECT_EQ(read.visual_noise_px, defaults.visual_noise_px);
  EXPECT_EQ(read.max_keyframe_gap_s, defaults.max_keyframe_gap_s);
  EXPECT_EQ(read.keyframe_interval_before_init_s, defaults.keyframe_interval_before_init_s);
  EXPECT_EQ(read.tracking_waits_before_init, defaults.tracking_waits_before_init);
  EXPECT_EQ(read.max_mapping_lag_s, defaults.max_mapping_lag_s);
  EXPECT_EQ(read.min_keyframes_before_culling, defaults.min_keyframes_before_culling);
  EXPECT_EQ(read.init.solver.model_position_offsets, defaults.init.solver.model_position_offsets);
  EXPECT_EQ(read.dead_reckoning_s, defaults.dead_reckoning_s);
  EXPECT_EQ(read.frame_reference, defaults.frame_reference);
  EXPECT_EQ(read.reintegrate_bias_change, defaults.reintegrate_bias_change);
  EXPECT_EQ(read.ba_stops_on_new_keyframe, defaults.ba_stops_on_new_keyframe);
  EXPECT_EQ(read.init.refine_after_s, defaults.init.refine_after_s);
  EXPECT_EQ(read.init.refine_after_init, defaults.init.refine_after_init);
  EXPECT_EQ(read.init.refine_shift_after_late_start, defaults.init.refine_shift_after_late_start);
  EXPECT_EQ(file.tracking.waits_for_mapping, TrackingOptions{}.waits_for_mapping);
  EXPECT_EQ(read.init.refine_min_sigma_ratio, defaults.init.refine_min_sigma_ratio);
  EXPECT_EQ(read.init.refine_visual_ba_iterations, defaults.init.refine_visual_ba_iterations);
  EXPECT_EQ(read.init.refine_visual_ba_hold_scale_sigma,
            defaults.init.refine_visual_ba_hold_scale_sigma);
  EXPECT_EQ(read.init.confirm_max_scale_sigma, defaults.init.confirm_max_scale_sigma);
  EXPECT_EQ(read.init.full_ba_window, defaults.init.full_ba_window);
  EXPECT_EQ(read.init.full_ba_iterations, defaults.init.full_ba_iterations);
  EXPECT_EQ(read.init.full_ba_gravity, defaults.init.full_ba_gravity);
  EXPECT_EQ(read.init.vi_start_ba_bias_prior, defaults.init.vi_start_ba_bias_prior);
  EXPECT_EQ(read.init.final_ba_iterations, defaults.init.final_ba_iterations);
  EXPECT_EQ(read.init.final_ba_first_stage_iterations,
            defaults.init.final_ba_first_stage_iterations);
  EXPECT_EQ(read.init.final_ba_keeps_trust_region, defaults.init.final_ba_keeps_trust_region);
  EXPECT_EQ(read.init.final_ba_min_fps, defaults.init.final_ba_min_fps);
  EXPECT_EQ(read.init.final_ba_visual_noise_px, defaults.init.final_ba_visual_noise_px);
  EXPECT_EQ(read.init.solver.visual_position_sigma_m, defaults.init.solver.visual_position_sigma_m);
  EXPECT_EQ(read.init.solver.max_scale_sigma, defaults.init.solver.max_scale_sigma);
  EXPECT_EQ(read.init.solver.min_keyframes, defaults.init.solver.min_keyframes);
  EXPECT_EQ(read.init.solver.min_duration_s, defaults.init.solver.min_duration_s);
  EXPECT_EQ(read.init.solver.min_acceleration_excitation,
            defaults.init.solver.min_acceleration_excitation);
  EXPECT_EQ(read.init.solver.prior_gyro_bias_information,
            defaults.init.solver.prior_gyro_bias_information);
  EXPECT_EQ(read.init.solver.prior_accel_bias_information,
            defaults.init.solver.prior_accel_bias_information);
  EXPECT_EQ(read.init.solver.max_gravity_sigma_rad, defaults.init.solver.max_gravity_sigma_rad);
  EXPECT_EQ(read.ba.window, defaults.ba.window);
  EXPECT_EQ(read.ba.max_fixed_keyframes, defaults.ba.max_fixed_keyframes);
  EXPECT_EQ(read.ba.fix_edge_state, defaults.ba.fix_edge_state);
  EXPECT_EQ(read.ba.edge_bias_prior_s, defaults.ba.edge_bias_prior_s);
  EXPECT_EQ(read.ba.max_iterations, defaults.ba.max_iterations);
  EXPECT_EQ(read.pose.rounds, defaults.pose.rounds);
}

// Both files show the extractor's defaults (they say so too).
TEST(ConfigDefaultsTest, BothFilesShowTheOrbDefaults) {
  const feature::OrbExtractorOptions defaults;
  for (const char* name : {"config/erp_mono.yaml", "config/erp_vi.yaml"}) {
    SCOPED_TRACE(name);
    const feature::OrbExtractorOptions read =
        LoadSystemOptions(std::filesystem::path(PANOAIR_SOURCE_DIR) / name).orb;
    EXPECT_EQ(read.num_features, defaults.num_features);
    // The VI mode's pyramid default differs (kInertialOrbNumLevels), and its file shows it.
    EXPECT_EQ(read.num_levels, std::string(name) == "config/erp_vi.yaml" ? kInertialOrbNumLevels
                                                                         : defaults.num_levels);
    EXPECT_EQ(read.scale_factor, defaults.scale_factor);
    EXPECT_EQ(read.fast_threshold, defaults.fast_threshold);
    EXPECT_EQ(read.min_fast_threshold, defaults.min_fast_threshold);
    EXPECT_EQ(read.features_per_cell, defaults.features_per_cell);
    EXPECT_EQ(read.mask_margin_px, defaults.mask_margin_px);
    EXPECT_EQ(read.subpixel_radius, defaults.subpixel_radius);
    EXPECT_EQ(read.corner_apex_shift, defaults.corner_apex_shift);
    EXPECT_EQ(read.latitude_weight, defaults.latitude_weight);
    EXPECT_TRUE(read.masked_row_bands.empty());
  }
}

// An absent orb.num_levels is 8 monocular and kInertialOrbNumLevels visual-inertial; a set one
// is kept in either mode.
TEST(ConfigDefaultsTest, ThePyramidDepthDefaultsByMode) {
  const std::filesystem::path file = tests::UniqueTempPath("pyramid_depth") += ".yaml";
  auto levels = [&file](const std::string& text) {
    std::ofstream(file) << text;
    return LoadSystemOptions(file).orb.num_levels;
  };
  EXPECT_EQ(levels("covisibility_threshold: 15\n"), feature::OrbExtractorOptions{}.num_levels);
  EXPECT_EQ(levels("inertial:\n  enabled: true\n"), kInertialOrbNumLevels);
  EXPECT_EQ(levels("inertial:\n  enabled: false\n"), 8);
  EXPECT_EQ(levels("orb:\n  num_levels: 8\ninertial:\n  enabled: true\n"), 8);
  EXPECT_EQ(levels("inertial:\n  enabled: true\norb:\n  num_levels: 5\n"), 5);
  const SystemOptions vi = LoadSystemOptions(file);
  EXPECT_EQ(vi.map.num_levels, 5);
  EXPECT_EQ(vi.mapping.num_levels, 5);
  std::filesystem::remove(file);
}

// The two switches of session 15 are read, off unless set.
TEST(ConfigDefaultsTest, TheWaitAndTheRefinementScheduleAreRead) {
  const std::filesystem::path file = tests::UniqueTempPath("switches") += ".yaml";
  std::ofstream(file) << "tracking:\n  waits_for_mapping: true\n"
                      << "inertial:\n  enabled: true\n  init:\n    refine_after_init: true\n"
                      << "    refine_shift_after_late_start: false\n";
  const SystemOptions set = LoadSystemOptions(file);
  EXPECT_TRUE(set.tracking.waits_for_mapping);
  EXPECT_TRUE(set.inertial.init.refine_after_init);
  EXPECT_FALSE(set.inertial.init.refine_shift_after_late_start);
  std::ofstream(file) << "inertial:\n  enabled: true\n";
  const SystemOptions unset = LoadSystemOptions(file);
  EXPECT_FALSE(unset.tracking.waits_for_mapping);
  EXPECT_FALSE(unset.inertial.init.refine_after_init);
  EXPECT_TRUE(unset.inertial.init.refine_shift_after_late_start);
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace panoair::slam
