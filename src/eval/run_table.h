#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace panoair::eval {

/// What `panoair table` makes of one `panoair run` output folder (its stats.json and
/// trajectory.txt), measured against its sequence's ground truth. Metres, seconds.
struct RunMeasurement {
  std::filesystem::path folder;
  std::filesystem::path sequence;  ///< where the ground truth and the image list were read
  std::string config;              ///< stats.json "config": the configuration file of the run
  std::string sensor;              ///< stats.json "sensor": "visual-inertial" or "monocular"
  std::string mode;                ///< "threaded" or "sequential"
  int stride = 1;
  int maps = 0;                ///< maps started; more than one means the track was lost
  int frames = 0;              ///< images the run processed
  int frames_from_start = 0;   ///< of those, from the first tracked one to the last
  int trajectory_poses = 0;    ///< frames with a pose (tracked or dead-reckoned)
  double path_length_m = 0.0;  ///< ground-truth path over the matched poses
  double ate_se3_m = 0.0;      ///< ATE rmse after an SE3 fit (evo_ape -a)
  double ate_sim3_m = 0.0;     ///< ATE rmse after a Sim3 fit (evo_ape -as)
  /// 1 / (Sim3 fit's scale) - 1: +0.01 means the map is 1 % too large. Only meaningful for a
  /// metric (visual-inertial) run; a monocular map's scale is arbitrary.
  double size_error = 0.0;
  double fps = 0.0;                      ///< images per second of wall time, final BA included
  double fps_without_final_ba = 0.0;     ///< the same without the final VI BA after the last image
  std::optional<double> metric_after_s;  ///< VI: first inertial estimate after the map's start
  double final_ba_s = 0.0;               ///< VI: the final VI BA's wall time
  double peak_memory_mib = 0.0;
  double extraction_ms = 0.0;  ///< mean per frame
  double tracking_ms = 0.0;    ///< mean per frame
  double mapping_ms = 0.0;     ///< mean per keyframe processed by local mapping

  bool metric() const { return sensor == "visual-inertial"; }
  /// The ATE the aims are stated in: SE3 for a metric run, Sim3 for a monocular one.
  double ate_m() const { return metric() ? ate_se3_m : ate_sim3_m; }
  /// Share of the frames from the first tracked one on that have a pose.
  double coverage() const;
  /// Success as the paper counts it: the run kept one map and gave a pose to at least
  /// kMinCoverage of its frames from the map's start to the end of the sequence.
  bool succeeded() const;
  /// Succeeded and its ATE is below `fraction` of the path length (the issue: 0.001).
  bool under_aim(double fraction) const;

  static constexpr double kMinCoverage = 0.95;
};

/// Reads FOLDER/stats.json and FOLDER/trajectory.txt, and the ground truth and cam0/data.csv of
/// `sequence` (when empty: the folder stats.json names, as given to `panoair run`). Throws
/// core::InputError naming the file that is missing or malformed.
RunMeasurement MeasureRun(const std::filesystem::path& folder,
                          const std::filesystem::path& sequence = {});

/// Runs of one flight with one configuration file, sensor, mode and stride, in input order.
struct RunGroup {
  std::filesystem::path sequence;
  std::string config;
  std::string sensor;
  std::string mode;
  int stride = 1;
  std::vector<RunMeasurement> runs;
};

/// Groups runs by (sequence, config, sensor, mode, stride), groups in order of first appearance.
std::vector<RunGroup> GroupRuns(const std::vector<RunMeasurement>& runs);

/// Median with numpy's definition (the mean of the two middle values of an even count).
/// Throws std::invalid_argument on an empty list.
double Median(std::vector<double> values);

/// Markdown tables: one row per run, then one row per group (runs, success rate, ATE median
/// and range, runs under `aim_fraction` of the path, size error and Sim3 ATE ranges, time to
/// metric, frames/s, the per-module mean times' medians and the peak memory).
std::string FormatRunTables(const std::vector<RunGroup>& groups, double aim_fraction);

/// The same as JSON: {"aim_fraction", "groups": [{"sequence", ..., "runs": [...]}]}.
nlohmann::json RunTablesJson(const std::vector<RunGroup>& groups, double aim_fraction);

}  // namespace panoair::eval
