#include "eval/run_table.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "common/temp_path.h"
#include "core/error.h"
#include "io/ground_truth.h"
#include "io/image_list.h"
#include "io/tum.h"

namespace panoair::eval {
namespace {

using ::testing::HasSubstr;

constexpr core::TimestampNs kImageStepNs = 100'000'000;  // 10 Hz camera
constexpr int kImages = 200;                             // 20 s
constexpr double kSpeed = 5.0, kRadius = 20.0;           // a circle at 5 m/s

core::SE3 TruePose(double t) {
  const double a = kSpeed * t / kRadius;
  return core::SE3(core::SO3::Exp(Eigen::Vector3d(0.02 * std::sin(t), 0.0, a)),
                   Eigen::Vector3d(kRadius * std::cos(a), kRadius * std::sin(a), 0.3 * t));
}

// A sequence folder with a 100 Hz ground truth and a 10 Hz image list (the images themselves
// are not needed).
std::filesystem::path MakeSequence() {
  const std::filesystem::path dir = tests::UniqueTempPath("run_table_seq");
  std::filesystem::create_directories(dir / "cam0");
  std::filesystem::create_directories(dir / "state_groundtruth_estimate0");
  std::vector<io::GroundTruthState> gt;
  for (int k = 0; k <= 100 * kImages / 10; ++k) {
    io::GroundTruthState s;
    s.t_ns = static_cast<core::TimestampNs>(k) * 10'000'000;
    s.T_w_b = TruePose(1e-9 * static_cast<double>(s.t_ns));
    gt.push_back(s);
  }
  io::WriteEurocGroundTruth(dir / "state_groundtruth_estimate0" / "data.csv", gt);
  std::ofstream images(dir / "cam0" / "data.csv");
  images << io::ImageListHeader() << "\n";
  for (int i = 0; i < kImages; ++i) images << i * kImageStepNs << "," << i << ".png\n";
  return dir;
}

struct FakeRun {
  std::string sensor = "visual-inertial";
  std::string config = "config/erp_vi.yaml";
  int maps = 1;
  int stride = 1;
  double first_s = 2.0;    // the map's start
  int keep_every = 1;      // 2: every other frame has a pose
  double map_scale = 1.0;  // the estimate's size against the truth
  double wobble_m = 0.0;   // a shape error no similarity takes out
  double fps = 41.0;
};

// A `panoair run` folder: the true poses from first_s on, shrunk or grown about a point and
// moved by a rigid transform (any map frame), with its stats.json.
std::filesystem::path MakeRun(const std::filesystem::path& sequence, const FakeRun& f) {
  const std::filesystem::path dir = tests::UniqueTempPath("run_table_run");
  std::filesystem::create_directories(dir);
  const core::SE3 T_map_w(core::SO3::Exp(Eigen::Vector3d(0.01, -0.02, 0.7)),
                          Eigen::Vector3d(3.0, -1.0, 2.0));
  const Eigen::Vector3d centre(5.0, 2.0, 1.0);
  std::vector<io::StampedPose> est;
  int frames = 0;
  for (int i = 0; i < kImages; i += f.stride, ++frames) {
    const double t = 0.1 * i;
    if (t < f.first_s - 1e-9 || frames % f.keep_every != 0) continue;
    const core::SE3 T = TruePose(t);
    const Eigen::Vector3d p = centre + f.map_scale * (T.translation() - centre) +
                              Eigen::Vector3d(f.wobble_m * std::sin(2.0 * t), 0.0, 0.0);
    est.push_back({i * kImageStepNs, T_map_w * core::SE3(T.so3(), p)});
  }
  io::WriteTum(dir / "trajectory.txt", est);
  nlohmann::json stats = {{"sequence", sequence.string()},
                          {"config", f.config},
                          {"sensor", f.sensor},
                          {"mode", "threaded"},
                          {"stride", f.stride},
                          {"maps", f.maps},
                          {"frames", frames},
                          {"fps", f.fps},
                          {"fps_without_final_ba", f.fps + 2.0},
                          {"peak_memory_mib", 400.0},
                          {"time_ms",
                           {{"extraction", {{"mean", 11.0}}},
                            {"tracking", {{"mean", 7.0}}},
                            {"local_mapping_per_keyframe", {{"mean", 250.0}}},
                            {"final_vi_ba", 3500.0}}}};
  if (f.sensor == "visual-inertial") stats["inertial"] = {{"init_after_map_start_s", 2.5}};
  std::ofstream(dir / "stats.json") << stats.dump(2);
  return dir;
}

class RunTableTest : public ::testing::Test {
 protected:
  std::filesystem::path sequence_ = MakeSequence();
};

TEST_F(RunTableTest, MeasuresTheSizeErrorAndBothAlignmentsOfAGrownMap) {
  FakeRun f;
  f.map_scale = 1.01;  // 1 % too large
  const RunMeasurement r = MeasureRun(MakeRun(sequence_, f));
  EXPECT_NEAR(r.size_error, 0.01, 1e-9);
  EXPECT_LT(r.ate_sim3_m, 1e-9);  // a Sim3 fit undoes a uniform scale exactly
  // A rigid fit leaves 1 % of each position's spread about the centroid (about 20 m here).
  EXPECT_GT(r.ate_se3_m, 0.1);
  EXPECT_LT(r.ate_se3_m, 0.3);
  EXPECT_DOUBLE_EQ(r.ate_m(), r.ate_se3_m);  // metric: the SE3 figure counts
  EXPECT_EQ(r.frames, kImages);
  EXPECT_EQ(r.frames_from_start, kImages - 20);  // from 2 s on
  EXPECT_EQ(r.trajectory_poses, kImages - 20);
  EXPECT_NEAR(r.path_length_m, std::hypot(kSpeed, 0.3) * 17.9, 0.01);  // 2.0 to 19.9 s
  EXPECT_TRUE(r.succeeded());
  EXPECT_FALSE(r.under_aim(0.001));  // 0.1 % of 90 m is 0.09 m
  EXPECT_TRUE(r.under_aim(0.01));
  EXPECT_DOUBLE_EQ(*r.metric_after_s, 2.5);
  EXPECT_DOUBLE_EQ(r.final_ba_s, 3.5);
}

TEST_F(RunTableTest, AnExactRunIsUnderTheAim) {
  const RunMeasurement r = MeasureRun(MakeRun(sequence_, FakeRun{}));
  EXPECT_LT(r.ate_se3_m, 1e-9);
  EXPECT_NEAR(r.size_error, 0.0, 1e-9);
  EXPECT_TRUE(r.under_aim(0.001));
}

TEST_F(RunTableTest, ASecondMapOrMissingPosesIsAFailure) {
  FakeRun two_maps;
  two_maps.maps = 2;
  EXPECT_FALSE(MeasureRun(MakeRun(sequence_, two_maps)).succeeded());
  FakeRun gaps;
  gaps.keep_every = 2;
  const RunMeasurement r = MeasureRun(MakeRun(sequence_, gaps));
  EXPECT_NEAR(r.coverage(), 0.5, 0.01);
  EXPECT_FALSE(r.succeeded());
  EXPECT_FALSE(r.under_aim(1.0));
}

TEST_F(RunTableTest, CountsTheFramesOfAStridedRun) {
  FakeRun f;
  f.stride = 3;
  const RunMeasurement r = MeasureRun(MakeRun(sequence_, f));
  EXPECT_EQ(r.frames, 67);             // images 0, 3, ..., 198
  EXPECT_EQ(r.frames_from_start, 60);  // images 21, 24, ..., 198 (from 2 s on)
  EXPECT_TRUE(r.succeeded());
}

TEST_F(RunTableTest, AMonocularRunIsJudgedOnItsSim3Ate) {
  FakeRun f;
  f.sensor = "monocular";
  f.map_scale = 0.02;  // a monocular map's units are arbitrary
  const RunMeasurement r = MeasureRun(MakeRun(sequence_, f));
  EXPECT_LT(r.ate_m(), 1e-9);
  EXPECT_TRUE(r.under_aim(0.001));
  EXPECT_FALSE(r.metric_after_s.has_value());
}

TEST_F(RunTableTest, GroupsRunsAndCountsSuccessesInTheTable) {
  FakeRun grown, failed, mono;
  grown.map_scale = 1.01;
  failed.maps = 2;
  mono.sensor = "monocular";
  mono.wobble_m = 0.05;
  std::vector<RunMeasurement> runs = {
      MeasureRun(MakeRun(sequence_, FakeRun{})), MeasureRun(MakeRun(sequence_, mono)),
      MeasureRun(MakeRun(sequence_, grown)), MeasureRun(MakeRun(sequence_, failed))};
  const std::vector<RunGroup> groups = GroupRuns(runs);
  ASSERT_EQ(groups.size(), 2u);
  EXPECT_EQ(groups[0].sensor, "visual-inertial");
  EXPECT_EQ(groups[0].runs.size(), 3u);
  EXPECT_EQ(groups[1].runs.size(), 1u);

  const std::string text = FormatRunTables(groups, 0.001);
  // Success: the exact and the grown run (the failed one has two maps); under 0.1 %: the
  // exact one only.
  EXPECT_THAT(text, HasSubstr("| 3 | 2 of 3 |"));
  EXPECT_THAT(text, HasSubstr("| 1 of 3 |"));
  EXPECT_THAT(text, HasSubstr("| +0.00 to +1.00 % |"));
  EXPECT_THAT(text, HasSubstr("| 1 | 1 of 1 |"));
  EXPECT_THAT(text, HasSubstr("0.188 (over)"));
  // The IMU must only help: the exact and the failed run (both 0.000 m) are below the
  // wobbling monocular run, the grown one (0.188 m) is not.
  EXPECT_THAT(text, HasSubstr("| 2 of 3 (monocular 0.03"));  // the grown run
  EXPECT_THAT(text, HasSubstr("0.000 (failed)"));            // exact, but on a second map

  const nlohmann::json j = RunTablesJson(groups, 0.001);
  EXPECT_EQ(j.at("groups").at(0).at("succeeded"), 2);
  EXPECT_EQ(j.at("groups").at(0).at("under_aim"), 1);
  EXPECT_EQ(j.at("groups").at(0).at("runs").size(), 3u);
  EXPECT_TRUE(j.at("groups").at(1).at("runs").at(0).at("size_error").is_null());
}

TEST_F(RunTableTest, RunsOfTwoConfigurationsFormTwoGroups) {
  FakeRun other;
  other.config = "/tmp/elsewhere/variant.yaml";
  const std::vector<RunGroup> groups =
      GroupRuns({MeasureRun(MakeRun(sequence_, FakeRun{})), MeasureRun(MakeRun(sequence_, other)),
                 MeasureRun(MakeRun(sequence_, FakeRun{}))});
  ASSERT_EQ(groups.size(), 2u);
  EXPECT_EQ(groups[0].runs.size(), 2u);
  EXPECT_EQ(groups[1].config, other.config);
  EXPECT_THAT(FormatRunTables(groups, 0.001), HasSubstr("stride 1, variant.yaml)"));
}

TEST(RunTableMedian, UsesNumpysDefinition) {
  EXPECT_DOUBLE_EQ(Median({3.0, 1.0, 2.0}), 2.0);
  EXPECT_DOUBLE_EQ(Median({4.0, 1.0, 3.0, 2.0}), 2.5);
  EXPECT_THROW(Median({}), std::invalid_argument);
}

TEST_F(RunTableTest, NamesTheMissingFile) {
  const std::filesystem::path empty = tests::UniqueTempPath("run_table_empty");
  std::filesystem::create_directories(empty);
  try {
    MeasureRun(empty);
    FAIL() << "no error";
  } catch (const core::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr((empty / "stats.json").string()));
  }
  const std::filesystem::path run = MakeRun(sequence_, FakeRun{});
  std::filesystem::remove_all(sequence_);
  try {
    MeasureRun(run);
    FAIL() << "no error";
  } catch (const core::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr((run / "stats.json").string()));
    EXPECT_THAT(e.what(), HasSubstr("--gt"));
  }
}

}  // namespace
}  // namespace panoair::eval
