#include "slam/config.h"

#include <limits>
#include <string>
#include <vector>

#include "slam/inertial_options.h"

namespace panoair::slam {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

camera::ResidualKind ParseResidual(core::ConfigNode& node, const std::string& key,
                                   camera::ResidualKind fallback) {
  std::string text = fallback == camera::ResidualKind::kPixel ? "pixel" : "tangent";
  node.Get(key, &text);
  if (text == "pixel") return camera::ResidualKind::kPixel;
  if (text == "tangent") return camera::ResidualKind::kTangent;
  node.Fail(key, "expected 'tangent' or 'pixel', got '" + text + "'");
}

void ParseOrb(core::ConfigNode node, feature::OrbExtractorOptions* o) {
  node.GetInRange("num_features", &o->num_features, 50, 100000);
  node.GetInRange("num_levels", &o->num_levels, 1, 16);
  node.GetInRange("scale_factor", &o->scale_factor, 1.01, 2.0);
  node.GetInRange("fast_threshold", &o->fast_threshold, 1, 255);
  node.GetInRange("min_fast_threshold", &o->min_fast_threshold, 1, 255);
  node.GetInRange("features_per_cell", &o->features_per_cell, 0.5, 1000.0);
  node.GetInRange("mask_margin_px", &o->mask_margin_px, 0, 200);
  node.GetInRange("subpixel_radius", &o->subpixel_radius, 0, 8);
  node.GetInRange("corner_apex_shift", &o->corner_apex_shift, 0.0, 3.0);
  node.Get("latitude_weight", &o->latitude_weight);
  if (o->subpixel_radius > 0 && o->corner_apex_shift > 0.0) {
    node.Fail("corner_apex_shift", "excludes subpixel_radius > 0: set one of the two");
  }
  std::vector<std::vector<double>> bands;
  node.Get("masked_rows", &bands);
  for (const auto& band : bands) {
    if (band.size() != 2 || !(band[0] >= 0 && band[0] < band[1] && band[1] <= 1)) {
      node.Fail("masked_rows", "expected a list of [begin, end] with 0 <= begin < end <= 1");
    }
    o->masked_row_bands.push_back({band[0], band[1]});
  }
  node.Finish();
}

void ParseInitializer(core::ConfigNode node, InitializerOptions* o) {
  node.GetInRange("search_radius_px", &o->search_radius_px, 1.0, 640.0);
  node.GetInRange("match_ratio", &o->match_ratio, 0.1f, 1.0f);
  node.GetInRange("min_matches", &o->min_matches, 8, 100000);
  node.GetInRange("min_triangulated", &o->min_triangulated, 8, 100000);
  node.GetInRange("max_reference_age_frames", &o->max_reference_age_frames, 1, 100000);
  node.Finish();
}

void ParseTracking(core::ConfigNode node, TrackingOptions* o) {
  node.GetInRange("motion_search_radius_px", &o->motion_search_radius_px, 1.0, 640.0);
  node.GetInRange("min_motion_matches", &o->min_motion_matches, 6, 100000);
  node.GetInRange("local_map_search_radius_px", &o->local_map_search_radius_px, 0.5, 640.0);
  node.GetInRange("local_map_ratio", &o->local_map_ratio, 0.1f, 1.0f);
  node.GetInRange("max_local_keyframes", &o->max_local_keyframes, 1, 10000);
  node.GetInRange("max_view_angle_deg", &o->max_view_angle_deg, 1.0, 180.0);
  node.GetInRange("min_inliers", &o->min_inliers, 6, 100000);
  node.GetInRange("keyframe_ratio", &o->keyframe_ratio, 0.01, 1.0);
  node.GetInRange("min_keyframe_inliers", &o->min_keyframe_inliers, 0, 100000);
  node.GetInRange("min_keyframe_gap", &o->min_keyframe_gap, 0, 100000);
  node.GetInRange("max_keyframe_gap", &o->max_keyframe_gap, 1, 100000);
  node.GetInRange("startup_frames", &o->startup_frames, 0, 100000);
  node.GetInRange("startup_keyframe_gap", &o->startup_keyframe_gap, 1, 100000);
  node.GetInRange("max_queued_keyframes", &o->max_queued_keyframes, 1, 100);
  node.Get("waits_for_mapping", &o->waits_for_mapping);
  core::ConfigNode pose = node.Child("pose");
  pose.GetInRange("rounds", &o->pose.rounds, 1, 20);
  pose.GetInRange("iterations_per_round", &o->pose.iterations_per_round, 1, 100);
  pose.GetInRange("chi2_threshold", &o->pose.chi2_threshold, 0.1, kInf);
  pose.Finish();
  node.Finish();
}

void ParseMapping(core::ConfigNode node, LocalMappingOptions* o) {
  node.GetInRange("covisible_for_triangulation", &o->covisible_for_triangulation, 1, 1000);
  node.GetInRange("min_baseline_ratio", &o->min_baseline_ratio, 0.0, 10.0);
  node.GetInRange("min_parallax_deg", &o->min_parallax_deg, 0.0, 90.0);
  node.GetInRange("max_reprojection_chi2", &o->max_reprojection_chi2, 0.1, kInf);
  node.GetInRange("max_epipolar_angle_deg", &o->max_epipolar_angle_deg, 0.01, 10.0);
  node.GetInRange("triangulation_ratio", &o->triangulation_ratio, 0.1f, 1.0f);
  node.GetInRange("triangulation_max_hamming", &o->triangulation_max_hamming, 1, 256);
  node.GetInRange("fusion_neighbours", &o->fusion_neighbours, 0, 1000);
  node.GetInRange("fusion_second_neighbours", &o->fusion_second_neighbours, 0, 1000);
  node.GetInRange("fusion_radius_px", &o->fusion_radius_px, 0.5, 100.0);
  node.GetInRange("fusion_max_hamming", &o->fusion_max_hamming, 1, 256);
  node.GetInRange("culling_found_ratio", &o->culling_found_ratio, 0.0, 1.0);
  node.GetInRange("redundant_keyframe_ratio", &o->redundant_keyframe_ratio, 0.0, 1.0);
  node.GetInRange("redundant_min_observers", &o->redundant_min_observers, 1, 100);
  node.Get("local_ba", &o->local_ba);
  core::ConfigNode ba = node.Child("ba");
  ba.GetInRange("max_iterations", &o->ba.max_iterations, 1, 1000);
  ba.GetInRange("max_local_keyframes", &o->ba.max_local_keyframes, 2, 1000);
  ba.GetInRange("chi2_threshold", &o->ba.chi2_threshold, 0.1, kInf);
  ba.Finish();
  node.Finish();
}

}  // namespace

SystemOptions ParseSystemOptions(core::ConfigNode& root) {
  SystemOptions options;
  // The inertial section first: the mode sets the pyramid's default depth.
  ParseInertialOptions(root.Child("inertial"), &options.inertial);
  if (options.inertial.enabled) options.orb.num_levels = kInertialOrbNumLevels;
  ParseOrb(root.Child("orb"), &options.orb);
  options.map.scale_factor = options.orb.scale_factor;
  options.map.num_levels = options.orb.num_levels;
  ParseInitializer(root.Child("initializer"), &options.tracking.initializer);
  ParseTracking(root.Child("tracking"), &options.tracking);
  ParseMapping(root.Child("mapping"), &options.mapping);
  {
    core::ConfigNode opt = root.Child("optimization");
    const camera::ResidualKind kind =
        ParseResidual(opt, "residual", options.tracking.pose.residual);
    opt.Finish();
    options.tracking.pose.residual = kind;
    options.mapping.residual = kind;
    options.mapping.ba.residual = kind;
  }
  options.mapping.scale_factor = options.orb.scale_factor;
  options.mapping.num_levels = options.orb.num_levels;
  root.GetInRange("covisibility_threshold", &options.map.covisibility_threshold, 1, 10000);
  options.inertial.ba.residual = options.mapping.ba.residual;
  options.inertial.pose.residual = options.tracking.pose.residual;
  root.Finish();
  try {
    options.Check();
  } catch (const std::invalid_argument& e) {
    throw core::InputError(root.file(), 0, e.what());
  }
  return options;
}

SystemOptions LoadSystemOptions(const std::filesystem::path& file) {
  core::ConfigNode root = core::ConfigNode::LoadFile(file);
  return ParseSystemOptions(root);
}

}  // namespace panoair::slam
