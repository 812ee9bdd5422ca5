// The image chain without the SLAM: renderer, ERP camera model, ORB extractor and matcher
// together must recover a known camera rotation. A mismatch anywhere between how the simulator
// draws a direction and how the front end reads it back (a row convention, a pyramid level's
// pixel centres, the seam or the poles) shows up here as a biased rotation, before it can hide
// in a SLAM run as a tilted or wrongly scaled map (docs/BENCHMARKS.md, session 11).

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <filesystem>
#include <vector>

#include "feature/matcher.h"
#include "feature/orb_extractor.h"
#include "geometry/pure_rotation.h"
#include "sim/scenario.h"
#include "sim/simulator.h"

namespace panoair {
namespace {

namespace fs = std::filesystem;

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

struct RecoveredRotation {
  Eigen::Vector3d true_rotvec_c1_c0;   // radians
  Eigen::Vector3d error_rotvec_c1_c0;  // Log(R_est R_true^T), radians
  int inliers = 0;
};

// Renders the camera at T_w_c0 and at T_w_c0 turned by `angle_rad` about its own `axis`, both
// with sensor noise (different seeds) and static (no blur), and estimates R_c1_c0 from the
// matched ORB bearings: RANSAC on the pure-rotation model, then Wahba's problem on the inliers.
RecoveredRotation RecoverRotation(const sim::Simulator& simulator, double t_s,
                                  const Eigen::Vector3d& axis, double angle_rad) {
  const sim::Renderer& renderer = simulator.renderer();
  const core::SE3 T_w_c0 = simulator.CameraPose(t_s);
  const core::SE3 T_c0_c1(core::SO3(Eigen::Quaterniond(Eigen::AngleAxisd(angle_rad, axis))),
                          Eigen::Vector3d::Zero());
  const core::SE3 T_w_c1 = T_w_c0 * T_c0_c1;
  const cv::Mat image0 = renderer.Render([&](double) { return T_w_c0; }, t_s, 1);
  const cv::Mat image1 = renderer.Render([&](double) { return T_w_c1; }, t_s, 2);

  const feature::OrbExtractor extractor(renderer.camera(), feature::OrbExtractorOptions{});
  const feature::FeatureSet features0 = extractor.Extract(image0);
  const feature::FeatureSet features1 = extractor.Extract(image1);
  std::vector<Eigen::Vector3d> bearings0, bearings1;
  for (const feature::Match& m : feature::MatchBruteForce(features0, features1)) {
    bearings0.push_back(features0.keypoints[m.query].bearing_c);
    bearings1.push_back(features1.keypoints[m.train].bearing_c);
  }
  geometry::RansacOptions ransac;
  ransac.threshold = 1.5 / renderer.camera().PixelsPerRadian();  // 1.5 px
  const auto model = geometry::EstimatePureRotation(bearings0, bearings1, ransac);
  RecoveredRotation out;
  if (!model.success) return out;
  std::vector<int> inliers;
  for (std::size_t i = 0; i < model.inliers.size(); ++i) {
    if (model.inliers[i]) inliers.push_back(static_cast<int>(i));
  }
  const auto R_c1_c0 = geometry::RotationFromBearings(bearings0, bearings1, inliers);
  if (!R_c1_c0) return out;
  const core::SO3 R_true = T_c0_c1.so3().Inverse();
  out.true_rotvec_c1_c0 = R_true.Log();
  out.error_rotvec_c1_c0 = (*R_c1_c0 * R_true.Inverse()).Log();
  out.inliers = static_cast<int>(inliers.size());
  return out;
}

// A cloudy city flight at 30 m, the scenario whose SLAM runs exaggerated the tilt by 0.3-1.1 %:
// tilting the camera by 2 degrees about its two horizontal axes at four places of the flight.
// Measured (session 11): per pair at most 0.027 deg off (729-832 inliers), and along the
// rotation axis 0.9949-1.0060 of the true angle, 1.0017 on average over the eight pairs (a
// standard error of about 0.0014; the bound on the mean is 3.5 of them). A 1 % exaggeration
// would be 0.02 deg on every pair, all of one sign: the test fails with the truth scaled by
// 1.01.
TEST(RenderedRotationE2E, OrbBearingsRecoverACameraTiltWithoutBias) {
  const sim::Scenario scenario =
      sim::LoadScenario(fs::path(PANOAIR_SOURCE_DIR) / "scenarios/panoair-like/seq02.yaml", 0.4);
  const sim::Simulator simulator(scenario);
  const double angle = 2.0 * kDegToRad;
  double sum_ratio = 0.0;
  int pairs = 0;
  for (const double t_s : {10.0, 20.0, 30.0, 40.0}) {
    // Camera frame: x right, y down, z forward (sequence-format.md); x pitches, z rolls.
    const std::array<Eigen::Vector3d, 2> axes = {Eigen::Vector3d::UnitX(),
                                                 Eigen::Vector3d::UnitZ()};
    for (const Eigen::Vector3d& axis : axes) {
      SCOPED_TRACE(testing::Message() << "t " << t_s << " s, axis " << axis.transpose());
      const RecoveredRotation r = RecoverRotation(simulator, t_s, axis, angle);
      ASSERT_GE(r.inliers, 300);
      EXPECT_LT(r.error_rotvec_c1_c0.norm(), 0.05 * kDegToRad);
      sum_ratio +=
          1.0 + r.error_rotvec_c1_c0.dot(r.true_rotvec_c1_c0) / r.true_rotvec_c1_c0.squaredNorm();
      ++pairs;
    }
  }
  EXPECT_NEAR(sum_ratio / pairs, 1.0, 0.005);
}

}  // namespace
}  // namespace panoair
