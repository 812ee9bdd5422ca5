// The visual-inertial pipeline through yaw bursts at 200 deg/s with a rolling shutter
// (scenarios/test/aggressive_yaw.yaml, a quarter of it: 15 s, 75 m, two bursts after a 3 s
// hover). At that rate a frame turns by 7 deg and the 25 ms readout shears the image by ~18
// px. The check: one map, no frame left to dead reckoning, each frame's rotation relative to
// the previous one right to a small fraction of a degree while the body turns faster than
// 150 deg/s, a metric trajectory, and a much worse one without the rolling-shutter
// correction. Sequential, so deterministic; the 60 s flight's five threaded runs with and
// without the correction are in docs/BENCHMARKS.md (session 23).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "common/temp_path.h"
#include "eval/evaluate.h"
#include "io/sequence_reader.h"
#include "sim/scenario.h"
#include "sim/simulator.h"
#include "slam/config.h"
#include "slam/sequence_feed.h"
#include "slam/system.h"

namespace panoair::slam {
namespace {

namespace fs = std::filesystem;

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

class AggressiveYawE2E : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(panoair::tests::UniqueTempPath("panoair_aggressive_yaw_e2e"));
    const sim::Scenario scenario = sim::LoadScenario(
        fs::path(PANOAIR_SOURCE_DIR) / "scenarios/test/aggressive_yaw.yaml", 0.25);
    sim::Simulator(scenario).Write(*dir_);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static fs::path* dir_;
};
fs::path* AggressiveYawE2E::dir_ = nullptr;

// The ground-truth state nearest in time (the ground truth is at the IMU's 1 kHz).
const io::GroundTruthState& NearestTruth(const std::vector<io::GroundTruthState>& gt,
                                         core::TimestampNs t_ns) {
  auto it = std::lower_bound(
      gt.begin(), gt.end(), t_ns,
      [](const io::GroundTruthState& s, core::TimestampNs t) { return s.t_ns < t; });
  if (it == gt.end()) return gt.back();
  if (it != gt.begin() && t_ns - std::prev(it)->t_ns < it->t_ns - t_ns) return *std::prev(it);
  return *it;
}

struct YawRun {
  SystemStats stats;
  int frames_written = 0;
  double fastest_tracked_deg_s = 0.0;
  std::vector<double> fast_errors_deg;  // sorted
  double se3_ate_m = 0.0, gt_length_m = 0.0, sim3_scale = 0.0;
};

// One sequential run on the sequence in `dir`, with or without the rolling-shutter correction,
// and its errors: the frame-to-frame rotation error of every frame pair over which the body
// turned faster than 150 deg/s on average, and the SE3 ATE.
YawRun RunOn(const fs::path& dir, bool rolling_shutter_correction) {
  io::SequenceReader reader(dir);
  SystemOptions options = LoadSystemOptions(fs::path(PANOAIR_SOURCE_DIR) / "config/erp_vi.yaml");
  options.sequential = true;
  options.inertial.rolling_shutter_correction = rolling_shutter_correction;
  System system(reader.camera(), reader.imu(), options);
  FeedSequence(&reader, &system, true, 0);
  system.Finish();
  YawRun run;
  run.stats = system.stats();
  const std::vector<io::StampedPose> frames = system.FrameTrajectory();
  const std::vector<io::GroundTruthState>& gt = reader.ground_truth();
  run.frames_written = static_cast<int>(frames.size());
  if (frames.size() < 2) return run;
  for (std::size_t i = 1; i < frames.size(); ++i) {
    const io::GroundTruthState& a = NearestTruth(gt, frames[i - 1].t_ns);
    const io::GroundTruthState& b = NearestTruth(gt, frames[i].t_ns);
    const core::SO3 truth = a.T_w_b.so3().Inverse() * b.T_w_b.so3();
    const double dt_s = 1e-9 * static_cast<double>(b.t_ns - a.t_ns);
    const double rate_deg_s = truth.Log().norm() * kRadToDeg / dt_s;
    if (rate_deg_s <= 150.0) continue;
    run.fastest_tracked_deg_s = std::max(run.fastest_tracked_deg_s, rate_deg_s);
    const core::SO3 est = frames[i - 1].T_w_b.so3().Inverse() * frames[i].T_w_b.so3();
    run.fast_errors_deg.push_back((est * truth.Inverse()).Log().norm() * kRadToDeg);
  }
  std::sort(run.fast_errors_deg.begin(), run.fast_errors_deg.end());
  std::vector<io::StampedPose> gt_poses;
  for (const io::GroundTruthState& s : gt) gt_poses.push_back({s.t_ns, s.T_w_b});
  eval::EvalOptions se3;
  se3.alignment = eval::AlignmentMode::kSE3;
  eval::EvalOptions sim3 = se3;
  sim3.alignment = eval::AlignmentMode::kSim3;
  const eval::EvalResult metric = eval::Evaluate(gt_poses, frames, se3);
  run.se3_ate_m = metric.ate.rmse;
  run.gt_length_m = metric.gt_length_m;
  run.sim3_scale = eval::Evaluate(gt_poses, frames, sim3).scale;
  const double median =
      run.fast_errors_deg.empty() ? -1.0 : run.fast_errors_deg[run.fast_errors_deg.size() / 2];
  const std::string tag = rolling_shutter_correction ? "corrected" : "uncorrected";
  std::cout << "aggressive yaw, " << tag << ": " << frames.size() << " frames, fastest "
            << run.fastest_tracked_deg_s << " deg/s, " << run.fast_errors_deg.size()
            << " fast frames, rotation error median " << median << " deg, worst "
            << (run.fast_errors_deg.empty() ? -1.0 : run.fast_errors_deg.back()) << " deg; SE3 ATE "
            << run.se3_ate_m << " m over " << run.gt_length_m << " m, sim3 scale " << run.sim3_scale
            << "\n";
  ::testing::Test::RecordProperty(tag + "_fast_rotation_error_median_deg", std::to_string(median));
  ::testing::Test::RecordProperty(tag + "_se3_ate_m", std::to_string(run.se3_ate_m));
  ::testing::Test::RecordProperty(tag + "_sim3_scale", std::to_string(run.sim3_scale));
  return run;
}

// Measured at the time of writing, corrected: 40 frames faster than
// 150 deg/s (up to 286 deg/s where a burst meets the loop's own turn), their rotation error
// median 0.092 deg and at most 0.19 deg (a frame turns by 5-9.5 deg), SE3 ATE 0.057 m over
// 74 m, sim3 scale 1.0014; without the correction the fast frames are as right (median 0.090
// deg, worst 0.26) but the map starts 2.2 % off in scale: SE3 ATE 0.82 m.
TEST_F(AggressiveYawE2E, TracksThroughTwoHundredDegreesPerSecondWithTheShutterCorrected) {
  ASSERT_GT(io::SequenceReader(*dir_).camera().line_delay_s, 0.0) << "a rolling shutter";
  const YawRun run = RunOn(*dir_, true);
  const SystemStats& stats = run.stats;
  EXPECT_EQ(stats.initialisations, 1) << "tracking was lost and restarted";
  EXPECT_EQ(stats.dead_reckoning_frames, 0);
  ASSERT_TRUE(stats.imu_initialized) << "the IMU was not initialised";
  EXPECT_EQ(run.frames_written, stats.tracked);
  // From the map's first keyframe (4.08 s: the hover gives no parallax) to the last frame.
  EXPECT_GE(stats.tracked, 300);
  EXPECT_GT(run.fastest_tracked_deg_s, 200.0);
  ASSERT_GE(run.fast_errors_deg.size(), 30u);
  EXPECT_LT(run.fast_errors_deg[run.fast_errors_deg.size() / 2], 0.25);
  EXPECT_LT(run.fast_errors_deg.back(), 1.0);
  EXPECT_GT(run.sim3_scale, 0.99);
  EXPECT_LT(run.sim3_scale, 1.01);
  EXPECT_LT(run.se3_ate_m, 0.003 * run.gt_length_m);

  // The same flight with every observation predicted at the frame's timestamp: the correction
  // is what keeps this flight metric.
  const YawRun uncorrected = RunOn(*dir_, false);
  EXPECT_GT(uncorrected.se3_ate_m, 3.0 * run.se3_ate_m);
}

}  // namespace
}  // namespace panoair::slam
