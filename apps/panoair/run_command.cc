// panoair run: SLAM on one sequence. Writes trajectory.txt (every tracked frame),
// keyframes.txt (TUM, body frame in world), stats.json (counts, per-module timings) and, on
// request, landmarks.txt (the map's points in the same world).

#include <spdlog/spdlog.h>
#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "apps/panoair/commands.h"
#include "core/error.h"
#include "io/sequence_reader.h"
#include "io/tum.h"
#include "slam/config.h"
#include "slam/landmark_export.h"
#include "slam/sequence_feed.h"
#include "slam/system.h"

namespace panoair::app {
namespace {

struct RunArgs {
  std::filesystem::path sequence;
  std::filesystem::path config;
  std::filesystem::path output;
  int stride = 1;
  int max_frames = 0;
  bool sequential = false;
  bool quiet = false;
  bool real_time = false;
  bool landmarks = false;
};

nlohmann::json TimingJson(std::vector<double> ms) {
  nlohmann::json j;
  if (ms.empty()) return j;
  std::sort(ms.begin(), ms.end());
  double sum = 0;
  for (double v : ms) sum += v;
  auto at = [&ms](double q) {
    return ms[std::min(ms.size() - 1, static_cast<std::size_t>(q * (ms.size() - 1) + 0.5))];
  };
  j["count"] = ms.size();
  j["total"] = sum;
  j["mean"] = sum / ms.size();
  j["median"] = at(0.5);
  j["p95"] = at(0.95);
  j["max"] = ms.back();
  return j;
}

// A visual-inertial run on an IMU that does not cover the images still runs (those frames
// are tracked visually, and a gap stalls the IMU initialisation): the user is told up front.
void WarnAboutImuCoverage(const io::SequenceReader& reader) {
  const io::SequenceReader::ImuSpan& imu = reader.imu_span();
  const std::vector<core::TimestampNs>& images = reader.image_timestamps();
  const auto s = [&](core::TimestampNs t) { return 1e-9 * static_cast<double>(t - images[0]); };
  if (imu.first_t_ns > images.front() || imu.last_t_ns < images.back()) {
    spdlog::warn(
        "{}: the IMU covers {:.3f} to {:.3f} s of the images' 0 to {:.3f} s; frames outside it "
        "are tracked without the IMU",
        reader.imu_file().string(), s(imu.first_t_ns), s(imu.last_t_ns), s(images.back()));
  }
  constexpr core::TimestampNs kMaxGapNs = 50'000'000;  // 50 ms: 50 samples at 1 kHz
  if (imu.max_gap_ns > kMaxGapNs) {
    spdlog::warn("{}: the IMU has a gap of {:.3f} s between two rows; preintegration bridges it",
                 reader.imu_file().string(), 1e-9 * static_cast<double>(imu.max_gap_ns));
  }
}

void RunSlam(const RunArgs& args) {
  slam::SystemOptions options = slam::LoadSystemOptions(args.config);
  options.sequential = args.sequential;
  // Paced by the camera, tracking must not wait for mapping (InertialOptions).
  if (args.real_time) options.inertial.max_mapping_lag_s = 0.0;
  io::SequenceReaderOptions reader_options;
  reader_options.stride = args.stride;
  reader_options.prefetch_images = 4;  // PNG decoding off the tracking thread
  io::SequenceReader reader(args.sequence, reader_options);
  if (options.inertial.enabled) WarnAboutImuCoverage(reader);
  std::filesystem::create_directories(args.output);
  // Threads are for speed, never for correctness: OpenCV's own pool stays off so that the
  // sequential mode is exactly reproducible and the two cores go to our stages.
  cv::setNumThreads(1);

  slam::System system(reader.camera(), reader.imu(), options);
  const std::size_t total = reader.num_strided_images();
  const std::size_t limit =
      args.max_frames > 0 ? std::min<std::size_t>(total, args.max_frames) : total;
  spdlog::info("run: {} images ({} with stride {}), {}, {}", reader.num_images(), total,
               args.stride, options.inertial.enabled ? "visual-inertial" : "monocular",
               args.sequence.string());

  const auto start = std::chrono::steady_clock::now();
  auto last_print = start;
  slam::FeedSequence(
      &reader, &system, options.inertial.enabled, limit,
      [&](const slam::TrackingResult& r, std::size_t done) {
        const auto now = std::chrono::steady_clock::now();
        if (args.quiet || (now - last_print < std::chrono::seconds(1) && done != limit)) {
          return;
        }
        last_print = now;
        const double s = std::chrono::duration<double>(now - start).count();
        std::cerr << "\r[run] frame " << done << "/" << limit << "  " << slam::ToString(r.state)
                  << "  kf " << system.num_keyframes() << "  lm " << system.num_landmarks() << "  "
                  << static_cast<int>(done / std::max(s, 1e-9)) << " fps   " << std::flush;
      },
      args.real_time);
  // The keyframes still queued belong to the run: mapped (and timed) before the results.
  system.Finish();
  if (!args.quiet) std::cerr << "\n";
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  const std::vector<io::StampedPose> frames = system.FrameTrajectory();
  const std::vector<io::StampedPose> keyframes = system.KeyframeTrajectory();
  io::WriteTum(args.output / "trajectory.txt", frames);
  io::WriteTum(args.output / "keyframes.txt", keyframes);
  if (args.landmarks) slam::WriteLandmarks(system.map(), args.output / "landmarks.txt");

  const slam::SystemStats st = system.stats();
  nlohmann::json j;
  j["sequence"] = args.sequence.string();
  j["config"] = args.config.string();
  j["frames"] = st.frames;
  j["frames_tracked"] = st.tracked;
  j["frames_lost"] = st.lost;
  j["maps"] = st.initialisations;
  j["map_start_s"] = st.map_start_time_s;  // from the first image to the two-view start
  j["trajectory_poses"] = frames.size();
  j["keyframes"] = keyframes.size();
  j["landmarks"] = system.num_landmarks();
  j["wall_s"] = wall_s;
  // Peak resident memory of the whole process (Linux reports ru_maxrss in KiB).
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) == 0) {
    j["peak_memory_mib"] = static_cast<double>(usage.ru_maxrss) / 1024.0;
  }
  j["fps"] = st.frames / std::max(wall_s, 1e-9);
  // Without the final VI BA, which runs after the last frame: the rate tracking kept.
  j["fps_without_final_ba"] = st.frames / std::max(wall_s - 1e-3 * st.final_vi_ba_ms, 1e-9);
  j["time_ms"]["extraction"] = TimingJson(st.extraction_ms);
  j["time_ms"]["tracking"] = TimingJson(st.tracking_ms);
  j["mode"] = args.sequential ? "sequential" : "threaded";
  j["keyframes_inserted"] = st.keyframes_inserted;
  j["keyframes_mapped"] = st.keyframes_mapped;
  j["keyframes_culled"] = st.keyframes_culled;
  j["local_ba_aborted"] = st.ba_aborted;
  // Per keyframe processed by local mapping (on its own thread unless sequential).
  j["time_ms"]["local_mapping_per_keyframe"] = TimingJson(st.mapping_ms);
  j["time_ms"]["local_mapping_parts"] = {{"triangulation", TimingJson(st.triangulation_ms)},
                                         {"fusion", TimingJson(st.fusion_ms)},
                                         {"local_ba", TimingJson(st.local_ba_ms)},
                                         {"culling", TimingJson(st.culling_ms)}};
  // IMU initialisation attempts and refinements (mapping thread; inline when sequential).
  if (options.inertial.enabled) {
    j["time_ms"]["imu_update"] = TimingJson(st.imu_update_ms);
    j["time_ms"]["imu_update_parts"] = {{"visual_ba", TimingJson(st.imu_visual_ba_ms)},
                                        {"inertial_solve", TimingJson(st.imu_solve_ms)},
                                        {"vi_ba", TimingJson(st.imu_vi_ba_ms)}};
    j["time_ms"]["final_vi_ba"] = st.final_vi_ba_ms;
  }
  j["stride"] = args.stride;
  j["real_time"] = args.real_time;
  j["sensor"] = options.inertial.enabled ? "visual-inertial" : "monocular";
  if (options.inertial.enabled) {
    nlohmann::json& imu = j["inertial"];
    imu["initialized"] = st.imu_initialized;  // the visual-inertial phase started
    imu["init_time_s"] = st.imu_init_time_s;  // from the first image: metric, provisionally
    if (st.imu_init_time_s > 0) {             // from the two-view start (map_start_s)
      imu["init_after_map_start_s"] = st.imu_init_time_s - st.map_start_time_s;
    }
    imu["scale_at_init"] = st.imu_init_scale;
    imu["provisional_scales"] = st.imu_provisional_scales;
    imu["vi_time_s"] = st.imu_confirm_time_s;  // from the first image: VI BA and tracking
    if (st.imu_initialized)
      imu["vi_after_map_start_s"] = st.imu_confirm_time_s - st.map_start_time_s;
    imu["vi_scale_sigma"] = st.imu_confirm_scale_sigma;
    imu["init_attempts"] = st.imu_init_attempts;
    imu["refinements"] = st.imu_refinements;
    imu["refinement_scales"] = st.imu_refine_scales;
    imu["bias_gyro"] = {st.bias.gyro.x(), st.bias.gyro.y(), st.bias.gyro.z()};
    imu["bias_accel"] = {st.bias.accel.x(), st.bias.accel.y(), st.bias.accel.z()};
    imu["dead_reckoning_frames"] = st.dead_reckoning_frames;
    // Threaded: frames that waited for mapping (inertial.max_mapping_lag_s), and for how long.
    imu["mapping_lag_waits"] = st.mapping_lag_waits;
    imu["mapping_lag_wait_s"] = 1e-3 * st.mapping_lag_wait_ms;
    imu["final_vi_ba_keyframes"] = st.final_vi_ba_keyframes;  // 0: none ran
    imu["final_vi_ba_time_limited"] = st.final_vi_ba_time_limited;
  }
  std::ofstream out(args.output / "stats.json");
  out << j.dump(2) << "\n";
  if (!out) throw core::InputError(args.output / "stats.json", 0, "cannot write");
  spdlog::info("run: tracked {}/{} frames, {} keyframes, {:.1f} fps; wrote {}", st.tracked,
               st.frames, keyframes.size(), st.frames / std::max(wall_s, 1e-9),
               args.output.string());
  if (st.initialisations > 1) {
    spdlog::warn(
        "run: tracking was lost, {} maps; the trajectory files hold the longest ({} "
        "of {} tracked frames)",
        st.initialisations, frames.size(), st.tracked);
  }
}

}  // namespace

void AddRunCommand(CLI::App& root) {
  CLI::App* sub = root.add_subcommand(
      "run",
      "Panoramic SLAM on one sequence (EuRoC layout). Writes OUTPUT/trajectory.txt (every "
      "tracked frame, TUM, body in world), OUTPUT/keyframes.txt and OUTPUT/stats.json.");
  auto args = std::make_shared<RunArgs>();
  sub->add_option("--sequence", args->sequence, "sequence folder")->required();
  sub->add_option("--config", args->config, "SLAM configuration (e.g. config/erp_mono.yaml)")
      ->required();
  sub->add_option("--output", args->output, "folder for the results (created)")->required();
  sub->add_option("--stride", args->stride, "process every N-th image")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_option("--max-frames", args->max_frames, "stop after N processed images (0: all)")
      ->check(CLI::NonNegativeNumber);
  sub->add_flag("--sequential", args->sequential,
                "local mapping runs inline after each keyframe, not on its own thread: "
                "the same result every run");
  sub->add_flag("--quiet", args->quiet, "no progress line");
  sub->add_flag("--landmarks", args->landmarks,
                "also write OUTPUT/landmarks.txt: x y z, observations, first observer's time (s)");
  sub->add_flag("--real-time", args->real_time,
                "hand images over at the camera's rate (its timestamps on the wall clock), as a "
                "live camera does: with --stride 3, 10 images/s; a late image is still processed, "
                "and tracking never waits for mapping (inertial.max_mapping_lag_s: 0)");
  sub->callback([args] { RunSlam(*args); });
}

}  // namespace panoair::app
