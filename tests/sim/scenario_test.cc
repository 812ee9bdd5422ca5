#include "sim/scenario.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "common/temp_path.h"
#include "core/error.h"

namespace panoair::sim {
namespace {

namespace fs = std::filesystem;

const fs::path kScenarios = fs::path(PANOAIR_SOURCE_DIR) / "scenarios";

// The sequence table of the PanoAir paper (issue 3): condition, m/s, m, s.
struct TableRow {
  const char* condition;
  double speed, length, duration;
};
constexpr std::array<TableRow, 17> kTable = {{
    {"cloudy", 3.0, 257, 87},
    {"cloudy", 5.5, 822, 150},
    {"cloudy", 7.3, 1168, 159},
    {"cloudy", 8.0, 1262, 158},
    {"cloudy", 10.0, 1602, 160},
    {"sunny", 4.0, 803, 200},
    {"sunny", 4.5, 510, 114},
    {"sunny", 5.2, 849, 164},
    {"sunny", 8.0, 1718, 215},
    {"night", 2.9, 391, 133},
    {"night", 3.0, 481, 161},
    {"night", 3.5, 415, 117},
    {"night", 3.7, 472, 127},
    {"night", 4.9, 852, 172},
    {"night", 5.7, 917, 161},
    {"night", 7.4, 1365, 185},
    {"night", 8.1, 1901, 234},
}};

fs::path SeqFile(int n) {
  char name[32];
  std::snprintf(name, sizeof(name), "seq%02d.yaml", n);
  return kScenarios / "panoair-like" / name;
}

fs::path WriteTemp(const std::string& name, const std::string& text) {
  const fs::path p =
      panoair::tests::UniqueTempPath("panoair_scenario_test_" + name).concat(".yaml");
  std::ofstream(p) << text;
  return p;
}

std::string ErrorOf(const fs::path& file) {
  try {
    LoadScenario(file);
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ScenarioTest, PanoAirLikeSequencesMatchThePaperTable) {
  int rolling = 0, with_bursts = 0;
  double lowest = 1e9, highest = -1e9;
  for (int n = 1; n <= 17; ++n) {
    const TableRow& row = kTable[n - 1];
    const Scenario s = LoadScenario(SeqFile(n));
    EXPECT_EQ(s.render.lighting, row.condition) << "seq " << n;
    EXPECT_EQ(s.duration_s(), row.duration) << "seq " << n;
    const Trajectory traj = BuildScenarioTrajectory(s);
    const double length = traj.Length();
    EXPECT_NEAR(length / row.length, 1.0, 0.05) << "seq " << n << ": " << length << " m";
    EXPECT_NEAR(length / row.duration / row.speed, 1.0, 0.05) << "seq " << n;
    rolling += s.render.shutter == "rolling";
    with_bursts += !traj.yaw_bursts().empty();
    for (double t = 0.0; t <= traj.duration_s(); t += 1.0) {
      lowest = std::min(lowest, traj.Evaluate(t).p_w.z());
      highest = std::max(highest, traj.Evaluate(t).p_w.z());
    }
  }
  EXPECT_GE(rolling, 5);
  EXPECT_EQ(with_bursts, 17);
  EXPECT_GE(lowest, 19.9);
  EXPECT_LE(highest, 60.1);
}

TEST(ScenarioTest, HandHeldLoopsStartAndEndAtTheSamePlace) {
  const struct {
    const char* file;
    double length, duration;
  } loops[] = {{"indoor.yaml", 330.0, 230.0}, {"outdoor.yaml", 5500.0, 880.0}};
  for (const auto& loop : loops) {
    const Scenario s = LoadScenario(kScenarios / "handheld" / loop.file);
    EXPECT_EQ(s.duration_s(), loop.duration);
    const Trajectory traj = BuildScenarioTrajectory(s);
    EXPECT_NEAR(traj.Length() / loop.length, 1.0, 0.05) << loop.file;
    const Eigen::Vector3d start = traj.Evaluate(0.0).p_w, end = traj.Evaluate(s.duration_s()).p_w;
    EXPECT_LT((start - end).norm(), 0.5) << loop.file;
  }
}

TEST(ScenarioTest, DurationScaleKeepsTheSpeed) {
  for (int n : {1, 5, 9, 12, 16}) {
    const Scenario full = LoadScenario(SeqFile(n));
    const Scenario tenth = LoadScenario(SeqFile(n), 0.1);
    EXPECT_NEAR(tenth.duration_s(), 0.1 * full.duration_s(), 1e-9);
    const Trajectory traj = BuildScenarioTrajectory(tenth);
    const double speed = traj.Length() / traj.duration_s();
    EXPECT_NEAR(speed / kTable[n - 1].speed, 1.0, 0.05) << "seq " << n;
    EXPECT_GE(traj.yaw_bursts().size(), 1u);
  }
  const Scenario s = LoadScenario(kScenarios / "test" / "short_loop.yaml");
  EXPECT_EQ(s.duration_s(), 20.0);
  const Trajectory traj = BuildScenarioTrajectory(s);
  EXPECT_NEAR(traj.Length() / 20.0, 5.0, 0.25);
  EXPECT_LT((traj.Evaluate(0.0).p_w - traj.Evaluate(20.0).p_w).norm(), 0.5) << "revisits start";
}

// scenarios/test/aggressive_yaw.yaml is the fastest rotation the project flies: its comment
// and scenarios/README.md promise yaw rates past 200 deg/s (issue 5 quotes 150) with a
// rolling shutter, on a 300 m loop.
TEST(ScenarioTest, AggressiveYawFlightTurnsFasterThan200DegreesPerSecond) {
  const Scenario s = LoadScenario(kScenarios / "test" / "aggressive_yaw.yaml");
  EXPECT_EQ(s.render.shutter, "rolling");
  const Trajectory traj = BuildScenarioTrajectory(s);
  EXPECT_NEAR(traj.Length() / 300.0, 1.0, 0.05);
  EXPECT_EQ(traj.yaw_bursts().size(), 6u);
  double fastest_deg_s = 0.0, seconds_above_150 = 0.0;
  const double dt = 0.001;
  for (double t = 0.0; t <= traj.duration_s(); t += dt) {
    const double rate_deg_s = traj.Evaluate(t).omega_b.norm() * 180.0 / M_PI;
    fastest_deg_s = std::max(fastest_deg_s, rate_deg_s);
    if (rate_deg_s > 150.0) seconds_above_150 += dt;
  }
  RecordProperty("fastest_deg_s", std::to_string(fastest_deg_s));
  RecordProperty("seconds_above_150_deg_s", std::to_string(seconds_above_150));
  EXPECT_GT(fastest_deg_s, 200.0);
  EXPECT_GT(seconds_above_150, 3.0);
}

TEST(ScenarioTest, SeedDefaultsToTheScenarioAndCanBeReplaced) {
  EXPECT_EQ(LoadScenario(SeqFile(3)).seed, 103u);
  EXPECT_EQ(LoadScenario(SeqFile(3), 1.0, 77).seed, 77u);
}

TEST(ScenarioTest, CameraMountIsForwardLookingTiltedWithALeverArm) {
  const Scenario s = LoadScenario(kScenarios / "test" / "short_loop.yaml");
  const core::SE3& T_b_c = s.rig.T_b_c;
  const Eigen::Matrix3d R = T_b_c.rotation();
  // Camera z (forward) close to body x, camera y (down) close to body -z, but not exactly.
  const double forward = std::acos(R.col(2).dot(Eigen::Vector3d::UnitX()));
  const double down = std::acos(R.col(1).dot(-Eigen::Vector3d::UnitZ()));
  EXPECT_GT(forward, 1.0 * M_PI / 180.0);
  EXPECT_LT(forward, 10.0 * M_PI / 180.0);
  EXPECT_LT(down, 10.0 * M_PI / 180.0);
  EXPECT_NEAR(T_b_c.translation().norm(), 0.1, 0.03);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  // Without tilt the mount is exactly the forward camera.
  const core::SE3 straight = MakeCameraMount(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_LT((straight.rotation() * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitX()).norm(),
            1e-15);
  EXPECT_LT((straight.rotation() * Eigen::Vector3d::UnitY() + Eigen::Vector3d::UnitZ()).norm(),
            1e-15);
}

TEST(ScenarioTest, ErrorsNameTheFileLineAndKey) {
  const fs::path unknown =
      WriteTemp("unknown", "duration_s: 10\ntrajectory:\n  length_m: 50\n  speeed: 3\n");
  const std::string e1 = ErrorOf(unknown);
  EXPECT_NE(e1.find(unknown.string() + ":4"), std::string::npos) << e1;
  EXPECT_NE(e1.find("trajectory.speeed"), std::string::npos) << e1;

  const fs::path pattern =
      WriteTemp("pattern", "duration_s: 10\ntrajectory:\n  pattern: spiral\n  length_m: 50\n");
  const std::string e2 = ErrorOf(pattern);
  EXPECT_NE(e2.find(":3"), std::string::npos) << e2;
  EXPECT_NE(e2.find("trajectory.pattern"), std::string::npos) << e2;

  const fs::path missing = WriteTemp("missing", "trajectory:\n  length_m: 50\n");
  EXPECT_NE(ErrorOf(missing).find("duration_s"), std::string::npos);

  const fs::path yaw = WriteTemp(
      "yaw", "duration_s: 10\ntrajectory:\n  length_m: 50\n  yaw:\n    max_rate_deg_s: -5\n");
  const std::string e3 = ErrorOf(yaw);
  EXPECT_NE(e3.find(":5"), std::string::npos) << e3;
  EXPECT_NE(e3.find("trajectory.yaw.max_rate_deg_s"), std::string::npos) << e3;

  const fs::path camera = WriteTemp(
      "camera", "duration_s: 10\ntrajectory:\n  length_m: 50\ncamera:\n  lightning: night\n");
  EXPECT_NE(ErrorOf(camera).find("camera.lightning"), std::string::npos) << ErrorOf(camera);

  // An impossible flight is reported at the trajectory's line.
  const fs::path hover = WriteTemp("hover",
                                   "seed: 1\nduration_s: 10\ntrajectory:\n  length_m: 50\n  "
                                   "start_hover_s: 6\n  end_hover_s: 6\n");
  const Scenario s = LoadScenario(hover);
  try {
    BuildScenarioTrajectory(s);
    ADD_FAILURE() << "expected an InputError";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(hover.string() + ":3: trajectory:"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace panoair::sim
