// The visual-inertial pipeline on a short simulated flight: the map turns metric within the
// issue's 3 s and visual-inertial right after, every frame after the visual start is tracked,
// and the trajectory comes out in metres and gravity-aligned. Measured at the time of writing:
// SE3 ATE 0.082 m over 29.8 m (0.28 %), sim3 scale 0.988; the bounds leave room for the
// platform's floating-point differences, the aims (0.1 % ATE, 0.5 % scale) are tested
// on longer flights in docs/BENCHMARKS.md.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <optional>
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

class SystemViE2E : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(panoair::tests::UniqueTempPath("panoair_slam_vi_e2e"));
    // 6 s of the README's loop: 180 frames, about 30 m of flight, a 10 cm lever arm.
    const sim::Scenario scenario =
        sim::LoadScenario(fs::path(PANOAIR_SOURCE_DIR) / "scenarios/test/short_loop.yaml", 0.3);
    sim::Simulator(scenario).Write(*dir_);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static fs::path* dir_;
};
fs::path* SystemViE2E::dir_ = nullptr;

// A frame that became a keyframe is output where its keyframe is, however far local mapping
// moved that keyframe from the frame's tracked pose (inline in sequential mode, before Track
// returned). Before the fix the frame kept the inverse of that move: 0.3-2.1 m on the very dark
// night flight (docs/BENCHMARKS.md, session 30).
void ExpectKeyframeFramesAtTheirKeyframes(const std::vector<io::StampedPose>& frames,
                                          const std::vector<io::StampedPose>& keyframes) {
  std::size_t checked = 0;
  double worst_m = 0;
  for (const io::StampedPose& kf : keyframes) {
    for (const io::StampedPose& f : frames) {
      if (f.t_ns != kf.t_ns) continue;
      ++checked;
      worst_m = std::max(worst_m, (f.T_w_b.translation() - kf.T_w_b.translation()).norm());
      EXPECT_LT((f.T_w_b.so3().Inverse() * kf.T_w_b.so3()).Angle(), 1e-9) << "at " << kf.t_ns;
    }
  }
  EXPECT_EQ(checked, keyframes.size()) << "a keyframe without its frame in the trajectory";
  EXPECT_LT(worst_m, 1e-9) << "a keyframe's frame off its keyframe";
}

// The whole check, for local mapping inline (sequential) or on its own thread, where the IMU
// initialisation and refinements run too while tracking goes on; optionally with the VI BA over
// the whole map at the end (inertial.init.final_ba_iterations). Returns the SE3 ATE (m).
double ExpectMetricGravityAlignedRun(const fs::path& dir, bool sequential,
                                     int final_ba_iterations = 0) {
  io::SequenceReader reader(dir);
  SystemOptions options = LoadSystemOptions(fs::path(PANOAIR_SOURCE_DIR) / "config/erp_vi.yaml");
  EXPECT_TRUE(options.inertial.enabled);
  options.sequential = sequential;
  options.inertial.init.final_ba_iterations = final_ba_iterations;
  System system(reader.camera(), reader.imu(), options);
  FeedSequence(&reader, &system, true, 0);
  system.Finish();
  const SystemStats stats = system.stats();
  const std::vector<io::StampedPose> frames = system.FrameTrajectory();

  EXPECT_EQ(stats.initialisations, 1) << "tracking was lost and restarted";
  EXPECT_GE(stats.tracked, stats.frames - 15);
  EXPECT_EQ(stats.final_vi_ba_ms > 0, final_ba_iterations > 0);
  if (final_ba_iterations > 0) {  // every keyframe but the map's first, which holds the gauge
    EXPECT_EQ(stats.final_vi_ba_keyframes + 1, static_cast<int>(system.num_keyframes()));
  }
  ExpectKeyframeFramesAtTheirKeyframes(frames, system.KeyframeTrajectory());
  if (!stats.imu_initialized) {
    ADD_FAILURE() << "the IMU was not initialised";
    return 1e9;
  }
  EXPECT_LE(stats.imu_init_time_s, 3.0);
  EXPECT_GE(stats.imu_confirm_time_s, stats.imu_init_time_s);
  EXPECT_LE(stats.imu_confirm_scale_sigma, options.inertial.init.confirm_max_scale_sigma);

  std::vector<io::StampedPose> gt;
  for (const io::GroundTruthState& s : reader.ground_truth()) gt.push_back({s.t_ns, s.T_w_b});
  eval::EvalOptions se3;
  se3.alignment = eval::AlignmentMode::kSE3;
  eval::EvalOptions sim3 = se3;
  sim3.alignment = eval::AlignmentMode::kSim3;
  const eval::EvalResult metric = eval::Evaluate(gt, frames, se3);
  const eval::EvalResult scaled = eval::Evaluate(gt, frames, sim3);
  std::cout << (sequential ? "sequential" : "threaded") << " VI: init after "
            << stats.imu_init_time_s << " s, SE3 ATE " << metric.ate.rmse << " m over "
            << metric.gt_length_m << " m, sim3 scale " << scaled.scale << "\n";
  ::testing::Test::RecordProperty("se3_ate_rmse_m", std::to_string(metric.ate.rmse));
  ::testing::Test::RecordProperty("sim3_scale", std::to_string(scaled.scale));
  // Metric: the Sim3 alignment needs almost no scale (a monocular map's is ~1/50 here).
  EXPECT_GT(scaled.scale, 0.95);
  EXPECT_LT(scaled.scale, 1.05);
  EXPECT_LT(metric.ate.rmse, 0.01 * metric.gt_length_m);

  // Gravity-aligned: the estimated world's z is up. Over the flight the body's z axis stays
  // within a few degrees of the true one after a yaw-only alignment; compare its tilt.
  if (frames.empty()) {
    ADD_FAILURE() << "no trajectory";
    return 1e9;
  }
  const Eigen::Vector3d z_body_w = frames.back().T_w_b.so3() * Eigen::Vector3d::UnitZ();
  const io::GroundTruthState* last_gt = &reader.ground_truth().front();
  for (const io::GroundTruthState& s : reader.ground_truth()) {
    if (s.t_ns <= frames.back().t_ns) last_gt = &s;
  }
  const Eigen::Vector3d z_body_gt = last_gt->T_w_b.so3() * Eigen::Vector3d::UnitZ();
  const double tilt_est = std::acos(std::min(1.0, z_body_w.z()));
  const double tilt_gt = std::acos(std::min(1.0, z_body_gt.z()));
  EXPECT_NEAR(tilt_est, tilt_gt, 2.0 * 3.14159265358979 / 180.0);
  return metric.ate.rmse;
}

TEST_F(SystemViE2E, InitialisesTheImuAndEstimatesAMetricGravityAlignedTrajectory) {
  ExpectMetricGravityAlignedRun(*dir_, /*sequential=*/true);
}

// The VI BA over every keyframe once the run ends leaves the trajectory metric and no worse
// than without (on this 6 s flight the online VI BAs have already converged: it barely moves).
TEST_F(SystemViE2E, AFinalViBundleAdjustmentOverTheWholeMapKeepsItMetric) {
  const double online = ExpectMetricGravityAlignedRun(*dir_, /*sequential=*/true);
  const double final_ba = ExpectMetricGravityAlignedRun(*dir_, /*sequential=*/true, 20);
  std::cout << "SE3 ATE online " << online << " m, after the final VI BA " << final_ba << " m\n";
  EXPECT_LT(final_ba, 1.1 * online);
}

TEST_F(SystemViE2E, DoesTheSameWithTheImuInitialisedOnTheMappingThread) {
  ExpectMetricGravityAlignedRun(*dir_, /*sequential=*/false);
}

// With inertial.tracking_waits_before_init the threaded mode waits for local mapping at each
// frame until the visual-inertial phase, so its initialisation attempts see the keyframes of the
// sequential mode, the metric start comes at the same image with the same scale, and so does
// the start of the visual-inertial phase. Fed as fast as the machine goes, without the wait
// mapping falls behind the young map's dense keyframes and the attempts see others.
TEST_F(SystemViE2E, TheThreadedModeTurnsMetricWhereTheSequentialModeDoes) {
  std::vector<SystemStats> runs;
  for (const bool sequential : {true, false}) {
    io::SequenceReader reader(*dir_);
    SystemOptions options = LoadSystemOptions(fs::path(PANOAIR_SOURCE_DIR) / "config/erp_vi.yaml");
    options.inertial.tracking_waits_before_init = true;  // off by default (see its comment)
    options.sequential = sequential;
    options.inertial.init.final_ba_iterations = 0;
    System system(reader.camera(), reader.imu(), options);
    FeedSequence(&reader, &system, true, 150);  // 5 s: through the VI start
    system.Finish();
    runs.push_back(system.stats());
    ASSERT_TRUE(runs.back().imu_initialized);
  }
  std::cout << "metric after " << runs[0].imu_init_time_s << " / " << runs[1].imu_init_time_s
            << " s (sequential / threaded), scale " << runs[0].imu_init_scale << " / "
            << runs[1].imu_init_scale << ", visual-inertial after " << runs[0].imu_confirm_time_s
            << " / " << runs[1].imu_confirm_time_s << " s, aborted BAs " << runs[0].ba_aborted
            << " / " << runs[1].ba_aborted << "\n";
  // Tracking waited before each frame, so no keyframe arrived during a visual BA and none
  // stopped one (a keyframe stopping its own BA made the scales differ under load).
  EXPECT_EQ(runs[1].ba_aborted, 0);
  EXPECT_EQ(runs[1].imu_init_time_s, runs[0].imu_init_time_s);
  EXPECT_NEAR(runs[1].imu_init_scale, runs[0].imu_init_scale, 1e-6 * runs[0].imu_init_scale);
  EXPECT_EQ(runs[1].imu_confirm_time_s, runs[0].imu_confirm_time_s);
}

// FeedSequence's order of IMU samples and images, each image extracted inline by ProcessImage
// (as FeedSequence did before it extracted ahead on a thread of its own).
std::size_t FeedExtractingInline(io::SequenceReader* reader, System* system,
                                 std::size_t max_images) {
  std::size_t done = 0;
  std::optional<io::ImageFrame> pending;
  const auto process = [&](const io::ImageFrame& image) {
    system->ProcessImage(image.index, image.t_ns, image.gray);
    ++done;
  };
  io::SequenceEvent event;
  while (done < max_images && reader->Next(&event)) {
    if (!event.is_image()) {
      system->AddImu(event.imu);
      if (pending && event.imu.t_ns >= pending->t_ns) {
        process(*pending);
        pending.reset();
      }
      continue;
    }
    if (pending) process(*pending);
    pending = event.image;
    pending->gray = event.image.gray.clone();
  }
  if (pending && done < max_images) process(*pending);
  return done;
}

// Extracting ahead moves only the time features are ready: in sequential mode the trajectory
// is the same to the last bit as with every image extracted inline.
TEST_F(SystemViE2E, ExtractingAheadGivesTheTrajectoryOfExtractingInline) {
  constexpr std::size_t kImages = 150;  // 5 s: the two-view start and the IMU initialisation
  SystemOptions options = LoadSystemOptions(fs::path(PANOAIR_SOURCE_DIR) / "config/erp_vi.yaml");
  options.sequential = true;
  options.inertial.init.final_ba_iterations = 0;
  std::vector<std::vector<io::StampedPose>> runs;
  for (const bool ahead : {true, false}) {
    io::SequenceReader reader(*dir_);
    System system(reader.camera(), reader.imu(), options);
    const std::size_t done = ahead ? FeedSequence(&reader, &system, true, kImages)
                                   : FeedExtractingInline(&reader, &system, kImages);
    EXPECT_EQ(done, kImages);
    system.Finish();
    EXPECT_TRUE(system.stats().imu_initialized);
    runs.push_back(system.FrameTrajectory());
  }
  ASSERT_GT(runs[0].size(), 60u);
  ASSERT_EQ(runs[0].size(), runs[1].size());
  for (std::size_t i = 0; i < runs[0].size(); ++i) {
    EXPECT_EQ(runs[0][i].t_ns, runs[1][i].t_ns);
    EXPECT_EQ(runs[0][i].T_w_b.translation(), runs[1][i].T_w_b.translation()) << i;
    EXPECT_EQ(runs[0][i].T_w_b.so3().matrix(), runs[1][i].T_w_b.so3().matrix()) << i;
  }
}

// --real-time: the k-th image (stride 3: every third) is not handed over before its time after
// the first one on the wall clock, so each callback comes at least that late; without pacing
// the 20 images of this check take well under the 1.9 s they span on a 2-core machine.
TEST_F(SystemViE2E, TheRealTimeFeedHandsImagesOverAtTheCameraRate) {
  io::SequenceReaderOptions reader_options;
  reader_options.stride = 3;
  io::SequenceReader reader(*dir_, reader_options);
  SystemOptions options = LoadSystemOptions(fs::path(PANOAIR_SOURCE_DIR) / "config/erp_vi.yaml");
  System system(reader.camera(), reader.imu(), options);
  const std::vector<core::TimestampNs>& t_ns = reader.image_timestamps();
  const auto start = std::chrono::steady_clock::now();
  int early = 0;
  const std::size_t done = FeedSequence(
      &reader, &system, true, 20,
      [&](const TrackingResult&, std::size_t n) {
        const double wall_s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        const double image_s = 1e-9 * static_cast<double>(t_ns[3 * (n - 1)] - t_ns[0]);
        if (wall_s < image_s) ++early;
      },
      /*real_time=*/true);
  system.Finish();
  EXPECT_EQ(done, 20u);
  EXPECT_EQ(early, 0) << "images were handed over before their time";
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_GE(wall_s, 1e-9 * static_cast<double>(t_ns[57] - t_ns[0]));
}

}  // namespace
}  // namespace panoair::slam
