#include "eval/run_table.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <tuple>

#include "core/error.h"
#include "eval/evaluate.h"
#include "eval/trajectory_input.h"
#include "io/image_list.h"
#include "io/tum.h"

namespace panoair::eval {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

nlohmann::json ReadStats(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw core::InputError(file, 0, "cannot open (is this a `panoair run` output folder?)");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw core::InputError(file, 0, std::string("not valid JSON: ") + e.what());
  }
}

// A key of stats.json that must be there.
template <typename T>
T Get(const nlohmann::json& j, const std::filesystem::path& file, const char* key) {
  if (!j.contains(key)) throw core::InputError(file, 0, std::string("no key \"") + key + "\"");
  try {
    return j.at(key).get<T>();
  } catch (const nlohmann::json::exception& e) {
    throw core::InputError(file, 0, std::string("key \"") + key + "\": " + e.what());
  }
}

// An optional key (older stats.json files lack some), `fallback` when absent.
template <typename T>
T GetOr(const nlohmann::json& j, const nlohmann::json::json_pointer& key, T fallback) {
  if (!j.contains(key) || j.at(key).is_null()) return fallback;
  return j.at(key).get<T>();
}

double Rmse(const std::vector<io::StampedPose>& gt, const std::vector<io::StampedPose>& est,
            AlignmentMode mode, double* scale, double* length_m) {
  EvalOptions options;
  options.alignment = mode;
  const EvalResult r = Evaluate(gt, est, options);
  if (scale != nullptr) *scale = r.scale;
  if (length_m != nullptr) *length_m = r.gt_length_m;
  return r.ate.rmse;
}

std::vector<double> WithoutNaN(std::vector<double> values) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double v) { return std::isnan(v); }),
               values.end());
  return values;
}

// The median of the values that are known, NaN when none is.
double MedianOfKnown(const std::vector<double>& values) {
  const std::vector<double> known = WithoutNaN(values);
  return known.empty() ? kNaN : Median(known);
}

std::string Metres(double v) { return std::isnan(v) ? "-" : fmt::format("{:.3f}", v); }
// Percent with two decimals; a value that rounds to zero prints as +0.00, not -0.00.
double RoundedPercent(double fraction) { return std::round(1e4 * fraction) / 100.0 + 0.0; }
std::string Percent(double fraction) {
  return std::isnan(fraction) ? "-" : fmt::format("{:+.2f} %", RoundedPercent(fraction));
}

// "lo-hi (median)" of the known values with `decimals` decimals, or "-" when none is known.
std::string Range(const std::vector<double>& all, int decimals, bool with_median) {
  const std::vector<double> values = WithoutNaN(all);
  if (values.empty()) return "-";
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  std::string text = values.size() == 1
                         ? fmt::format("{:.{}f}", *lo, decimals)
                         : fmt::format("{:.{}f}-{:.{}f}", *lo, decimals, *hi, decimals);
  if (with_median && values.size() > 1) {
    text += fmt::format(" ({:.{}f})", Median(values), decimals);
  }
  return text;
}

std::string PercentRange(const std::vector<double>& all) {
  const std::vector<double> values = WithoutNaN(all);
  if (values.empty()) return "-";
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  if (values.size() == 1) return Percent(*lo);
  return fmt::format("{:+.2f} to {:+.2f} %", RoundedPercent(*lo), RoundedPercent(*hi));
}

template <typename F>
std::vector<double> Collect(const RunGroup& group, F field) {
  std::vector<double> values;
  for (const RunMeasurement& run : group.runs) values.push_back(field(run));
  return values;
}

std::string GroupTitle(const RunGroup& group) {
  std::string title = fmt::format("{} ({}, {}, stride {}", group.sequence.filename().string(),
                                  group.sensor, group.mode, group.stride);
  if (!group.config.empty())
    title += ", " + std::filesystem::path(group.config).filename().string();
  return title + ")";
}

nlohmann::json OrNull(double v) { return std::isnan(v) ? nlohmann::json() : nlohmann::json(v); }

// The "the IMU must only help": for a visual-inertial group, how many of its runs have
// an SE3 ATE below the median Sim3 ATE of the monocular runs of the same sequence and stride.
std::string BelowMonocular(const RunGroup& g, const std::vector<RunGroup>& groups) {
  if (!g.runs.front().metric()) return "-";
  for (const RunGroup& mono : groups) {
    if (mono.runs.front().metric() || mono.sequence != g.sequence || mono.stride != g.stride) {
      continue;
    }
    const double reference =
        MedianOfKnown(Collect(mono, [](const auto& r) { return r.ate_sim3_m; }));
    if (std::isnan(reference)) return "-";
    int below = 0;
    for (const RunMeasurement& r : g.runs) below += r.ate_se3_m < reference ? 1 : 0;
    return fmt::format("{} of {} (monocular {:.3f}, {} run{})", below, g.runs.size(), reference,
                       mono.runs.size(), mono.runs.size() == 1 ? "" : "s");
  }
  return "-";
}

}  // namespace

double RunMeasurement::coverage() const {
  return frames_from_start > 0 ? static_cast<double>(trajectory_poses) / frames_from_start : 0.0;
}

bool RunMeasurement::succeeded() const {
  return maps == 1 && coverage() >= kMinCoverage && !std::isnan(ate_m());
}

bool RunMeasurement::under_aim(double fraction) const {
  return succeeded() && ate_m() < fraction * path_length_m;
}

double Median(std::vector<double> values) {
  if (values.empty()) throw std::invalid_argument("Median of an empty list");
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

RunMeasurement MeasureRun(const std::filesystem::path& folder,
                          const std::filesystem::path& sequence) {
  const std::filesystem::path stats_file = folder / "stats.json";
  const nlohmann::json stats = ReadStats(stats_file);
  RunMeasurement run;
  run.folder = folder;
  run.sequence = sequence.empty()
                     ? std::filesystem::path(Get<std::string>(stats, stats_file, "sequence"))
                     : sequence;
  if (!std::filesystem::is_directory(run.sequence)) {
    throw core::InputError(stats_file, 0,
                           "sequence folder '" + run.sequence.string() +
                               "' not found (give it with --gt when it has moved)");
  }
  using Ptr = nlohmann::json::json_pointer;
  run.config = GetOr(stats, Ptr("/config"), std::string());  // absent before session 24
  run.sensor = Get<std::string>(stats, stats_file, "sensor");
  run.mode = Get<std::string>(stats, stats_file, "mode");
  run.stride = Get<int>(stats, stats_file, "stride");
  run.maps = Get<int>(stats, stats_file, "maps");
  run.frames = Get<int>(stats, stats_file, "frames");
  run.fps = GetOr(stats, Ptr("/fps"), kNaN);
  run.fps_without_final_ba = GetOr(stats, Ptr("/fps_without_final_ba"), run.fps);
  run.peak_memory_mib = GetOr(stats, Ptr("/peak_memory_mib"), kNaN);
  run.extraction_ms = GetOr(stats, Ptr("/time_ms/extraction/mean"), kNaN);
  run.tracking_ms = GetOr(stats, Ptr("/time_ms/tracking/mean"), kNaN);
  run.mapping_ms = GetOr(stats, Ptr("/time_ms/local_mapping_per_keyframe/mean"), kNaN);
  run.final_ba_s = 1e-3 * GetOr(stats, Ptr("/time_ms/final_vi_ba"), 0.0);
  if (stats.contains(Ptr("/inertial/init_after_map_start_s"))) {
    run.metric_after_s = stats.at(Ptr("/inertial/init_after_map_start_s")).get<double>();
  }

  const std::vector<io::StampedPose> est = io::ReadTum(folder / "trajectory.txt");
  run.trajectory_poses = static_cast<int>(est.size());
  // The images the run processed: every stride-th of cam0/data.csv, `frames` of them.
  const std::vector<io::ImageEntry> images = io::ReadImageList(run.sequence / "cam0" / "data.csv");
  if (!est.empty()) {
    for (std::size_t i = 0, k = 0; i < images.size() && static_cast<int>(k) < run.frames;
         i += run.stride, ++k) {
      if (images[i].t_ns >= est.front().t_ns) ++run.frames_from_start;
    }
  }

  const std::vector<io::StampedPose> gt = ReadTrajectory(run.sequence);
  run.ate_se3_m = run.ate_sim3_m = run.size_error = kNaN;
  try {
    double scale = 1.0;
    run.ate_se3_m = Rmse(gt, est, AlignmentMode::kSE3, nullptr, &run.path_length_m);
    run.ate_sim3_m = Rmse(gt, est, AlignmentMode::kSim3, &scale, nullptr);
    run.size_error = 1.0 / scale - 1.0;
  } catch (const std::invalid_argument&) {
    // Too few poses match the ground truth to align: a failed run, not bad input.
  }
  return run;
}

std::vector<RunGroup> GroupRuns(const std::vector<RunMeasurement>& runs) {
  std::vector<RunGroup> groups;
  for (const RunMeasurement& run : runs) {
    auto key = [](const auto& x) {
      return std::tie(x.sequence, x.config, x.sensor, x.mode, x.stride);
    };
    auto it = std::find_if(groups.begin(), groups.end(),
                           [&](const RunGroup& g) { return key(g) == key(run); });
    if (it == groups.end()) {
      groups.push_back({run.sequence, run.config, run.sensor, run.mode, run.stride, {}});
      it = groups.end() - 1;
    }
    it->runs.push_back(run);
  }
  return groups;
}

std::string FormatRunTables(const std::vector<RunGroup>& groups, double aim_fraction) {
  const std::string aim = fmt::format("{:g} %", 100.0 * aim_fraction);
  std::string text;
  for (const RunGroup& group : groups) {
    text += fmt::format("{}\n\n", GroupTitle(group));
    text +=
        "| run | maps | frames with a pose | ATE (m) | SE3 ATE (m) | Sim3 ATE (m) | size error "
        "| metric after (s) | final BA (s) | frames/s (without final BA) | extraction / "
        "tracking ms per frame | mapping ms per keyframe | MiB |\n";
    text += "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
    for (const RunMeasurement& r : group.runs) {
      text += fmt::format(
          "| {} | {} | {}/{} ({:.1f} %) | {}{} | {} | {} | {} | {} | {:.1f} | {:.1f} ({:.1f}) | "
          "{:.1f} / {:.1f} | {:.0f} | {:.0f} |\n",
          r.folder.filename().string(), r.maps, r.trajectory_poses, r.frames_from_start,
          100.0 * r.coverage(), Metres(r.ate_m()),
          !r.succeeded()              ? " (failed)"
          : r.under_aim(aim_fraction) ? ""
                                      : " (over)",
          Metres(r.ate_se3_m), Metres(r.ate_sim3_m), r.metric() ? Percent(r.size_error) : "-",
          r.metric_after_s ? fmt::format("{:.2f}", *r.metric_after_s) : "-", r.final_ba_s, r.fps,
          r.fps_without_final_ba, r.extraction_ms, r.tracking_ms, r.mapping_ms, r.peak_memory_mib);
    }
    text += "\n";
  }
  text += fmt::format(
      "| flight | runs | success | ATE (m), range (median) | under {} of the path | size error "
      "| Sim3 ATE (m) | below the monocular median | metric after (s) | frames/s | extraction / "
      "tracking ms per frame | mapping ms per keyframe | MiB |\n",
      aim);
  text += "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const RunGroup& g : groups) {
    int success = 0, under = 0;
    for (const RunMeasurement& r : g.runs) {
      success += r.succeeded() ? 1 : 0;
      under += r.under_aim(aim_fraction) ? 1 : 0;
    }
    const bool metric = g.runs.front().metric();
    std::vector<double> metric_after;
    for (const RunMeasurement& r : g.runs) {
      if (r.metric_after_s) metric_after.push_back(*r.metric_after_s);
    }
    const double path_m = MedianOfKnown(Collect(g, [](const auto& r) { return r.path_length_m; }));
    text += fmt::format(
        "| {}, {:.0f} m | {} | {} of {} | {} | {} of {} | {} | {} | {} | {} | {} | {:.1f} / {:.1f} "
        "| {:.0f} | {:.0f} |\n",
        GroupTitle(g), path_m, g.runs.size(), success, g.runs.size(),
        Range(Collect(g, [](const auto& r) { return r.ate_m(); }), 3, true), under, g.runs.size(),
        metric ? PercentRange(Collect(g, [](const auto& r) { return r.size_error; })) : "-",
        Range(Collect(g, [](const auto& r) { return r.ate_sim3_m; }), 3, false),
        BelowMonocular(g, groups), Range(metric_after, 2, false),
        Range(Collect(g, [](const auto& r) { return r.fps; }), 1, true),
        MedianOfKnown(Collect(g, [](const auto& r) { return r.extraction_ms; })),
        MedianOfKnown(Collect(g, [](const auto& r) { return r.tracking_ms; })),
        MedianOfKnown(Collect(g, [](const auto& r) { return r.mapping_ms; })),
        std::max_element(g.runs.begin(), g.runs.end(), [](const auto& a, const auto& b) {
          return a.peak_memory_mib < b.peak_memory_mib;
        })->peak_memory_mib);
  }
  return text;
}

nlohmann::json RunTablesJson(const std::vector<RunGroup>& groups, double aim_fraction) {
  nlohmann::json j;
  j["aim_fraction"] = aim_fraction;
  j["groups"] = nlohmann::json::array();
  for (const RunGroup& g : groups) {
    nlohmann::json jg = {{"sequence", g.sequence.string()},
                         {"config", g.config},
                         {"sensor", g.sensor},
                         {"mode", g.mode},
                         {"stride", g.stride},
                         {"runs", nlohmann::json::array()}};
    int success = 0, under = 0;
    for (const RunMeasurement& r : g.runs) {
      success += r.succeeded() ? 1 : 0;
      under += r.under_aim(aim_fraction) ? 1 : 0;
      jg["runs"].push_back({{"folder", r.folder.string()},
                            {"maps", r.maps},
                            {"frames", r.frames},
                            {"frames_from_start", r.frames_from_start},
                            {"trajectory_poses", r.trajectory_poses},
                            {"succeeded", r.succeeded()},
                            {"under_aim", r.under_aim(aim_fraction)},
                            {"path_length_m", r.path_length_m},
                            {"ate_m", OrNull(r.ate_m())},
                            {"ate_se3_m", OrNull(r.ate_se3_m)},
                            {"ate_sim3_m", OrNull(r.ate_sim3_m)},
                            {"size_error", r.metric() ? OrNull(r.size_error) : nlohmann::json()},
                            {"metric_after_s", r.metric_after_s ? nlohmann::json(*r.metric_after_s)
                                                                : nlohmann::json()},
                            {"final_ba_s", r.final_ba_s},
                            {"fps", OrNull(r.fps)},
                            {"fps_without_final_ba", OrNull(r.fps_without_final_ba)},
                            {"extraction_ms", OrNull(r.extraction_ms)},
                            {"tracking_ms", OrNull(r.tracking_ms)},
                            {"mapping_ms", OrNull(r.mapping_ms)},
                            {"peak_memory_mib", OrNull(r.peak_memory_mib)}});
    }
    jg["succeeded"] = success;
    jg["under_aim"] = under;
    jg["ate_median_m"] = OrNull(MedianOfKnown(Collect(g, [](const auto& r) { return r.ate_m(); })));
    j["groups"].push_back(jg);
  }
  return j;
}

}  // namespace panoair::eval
