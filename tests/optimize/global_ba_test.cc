#include "optimize/global_ba.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <optional>

#include "ba_test_scene.h"

namespace panoair::optimize {
namespace {

using camera::ResidualKind;
using namespace panoair::optimize::testing;

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// sigma^2 |r|^2 of every observation the map keeps (1e9 where undefined).
std::vector<double> Chi2s(const map::Map& map, const camera::Equirectangular& camera,
                          const core::SE3& T_b_c, ResidualKind kind) {
  std::vector<double> out;
  for (const auto& [id, lm] : map.landmarks()) {
    for (const auto& [kf_id, ref] : lm->observations) {
      const map::Keyframe* kf = map.keyframe(kf_id);
      out.push_back(ObservationChi2(camera, kf->T_w_b, T_b_c, ObservationOf(kf->KeypointAt(ref)),
                                    kind, lm->p_w)
                        .value_or(1e9));
    }
  }
  return out;
}
double MeanChi2(const map::Map& map, const camera::Equirectangular& camera, const core::SE3& T_b_c,
                ResidualKind kind) {
  const std::vector<double> chi2 = Chi2s(map, camera, T_b_c, kind);
  double sum = 0.0;
  for (double c : chi2) sum += c;
  return sum / std::max<std::size_t>(chi2.size(), 1);
}
double MaxChi2(const map::Map& map, const camera::Equirectangular& camera, const core::SE3& T_b_c,
               ResidualKind kind) {
  const std::vector<double> chi2 = Chi2s(map, camera, T_b_c, kind);
  return chi2.empty() ? 0.0 : *std::max_element(chi2.begin(), chi2.end());
}

class GlobalBATest : public ::testing::TestWithParam<ResidualKind> {};

// The two-view initialisation's BA: the first pose fixed, the second and the triangulated
// points off by what a noisy essential matrix and triangulation give.
TEST_P(GlobalBATest, ConvergesOnTwoViewsWithTheFirstPoseFixed) {
  const camera::Equirectangular camera(1280, 640);
  const core::SE3 T_b_c = TestMount();
  std::mt19937_64 rng(21);
  const core::SE3 T_w_b0(core::SO3::Exp(Eigen::Vector3d(0.1, -0.2, 0.3)), Eigen::Vector3d::Zero());
  const core::SE3 T_w_b1(core::SO3::Exp(Eigen::Vector3d(0.2, 0.1, -0.1)),
                         Eigen::Vector3d(1.0, 0.2, -0.1));
  std::vector<Eigen::Vector3d> points;
  std::uniform_real_distribution<double> depth(2.0, 6.0);
  while (points.size() < 400) {
    const Eigen::Vector3d p = depth(rng) * RandomUnit(rng);
    // Keep away from the baseline's line, where two views cannot triangulate.
    const Eigen::Vector3d b = T_w_b1.translation().normalized();
    if ((p - p.dot(b) * b).norm() > 1.0) points.push_back(p);
  }
  SceneOptions scene_options;
  scene_options.visibility_radius = 100.0;
  scene_options.outlier_ratio = 0.02;
  Scene scene = MakeScene(camera, T_b_c, {T_w_b0, T_w_b1}, points, scene_options);
  map::Map& map = *scene.map;
  const map::KeyframeId k0 = map.first_keyframe(), k1 = map.last_keyframe();
  PerturbKeyframe(map, k1, 0.05, 1.0, rng);
  std::vector<map::LandmarkId> ids;
  for (const auto& [id, lm] : map.landmarks()) ids.push_back(id);
  PerturbLandmarks(map, ids, 0.2, rng);
  std::vector<double> point_before;
  for (const auto& [id, lm] : map.landmarks()) {
    point_before.push_back((lm->p_w - scene.p_w_true.at(id)).norm());
  }
  const core::SE3 first = map.keyframe(k0)->T_w_b;
  const double rot_before = RotationErrorDeg(map.keyframe(k1)->T_w_b, T_w_b1);

  GlobalBAOptions options;
  options.residual = GetParam();
  const BAStats stats = GlobalBundleAdjustment(map, camera, T_b_c, options);
  EXPECT_EQ(stats.keyframes, 1);
  EXPECT_EQ(stats.fixed_keyframes, 1);
  const core::SE3& first_after = map.keyframe(k0)->T_w_b;
  EXPECT_EQ(first_after.translation(), first.translation());
  EXPECT_EQ(first_after.quaternion().coeffs(), first.quaternion().coeffs());

  // Monocular: the scale is the gauge's last freedom; measure up to it.
  const core::SE3& T1 = map.keyframe(k1)->T_w_b;
  const double scale = T1.translation().norm() / T_w_b1.translation().norm();
  const double direction_deg =
      std::acos(std::clamp(T1.translation().normalized().dot(T_w_b1.translation().normalized()),
                           -1.0, 1.0)) /
      kDeg;
  const double rot_after = RotationErrorDeg(T1, T_w_b1);
  // Two views 1 m apart: at 0.5 px the relative rotation is known to ~0.1 deg, the
  // translation direction likewise (both errors scale linearly with the noise).
  EXPECT_LT(rot_after, 0.2);
  EXPECT_LT(rot_after, 0.3 * rot_before);
  EXPECT_LT(direction_deg, 0.3);
  EXPECT_NEAR(scale, 1.0, 0.1);
  std::vector<double> point_after;
  for (const auto& [id, lm] : map.landmarks()) {
    point_after.push_back((lm->p_w / scale - scene.p_w_true.at(id)).norm());
  }
  // Medians: the depth of the farthest points is uncertain (error ~ d^2 sigma / baseline).
  EXPECT_LT(Median(point_after), 0.3 * Median(point_before));
  int removed = 0;
  for (const auto& [kf, lm] : scene.outliers) removed += !Observes(map, kf, lm);
  ASSERT_GT(scene.outliers.size(), 5u);
  // Two views cannot see the part of an outlier along its epipolar line (the depth absorbs
  // it), so a few may stay.
  EXPECT_GE(removed, 0.8 * scene.outliers.size());
  EXPECT_LE(MaxChi2(map, camera, T_b_c, GetParam()), options.chi2_threshold);
  // A two-view landmark that loses an observation cannot stay.
  EXPECT_EQ(stats.landmarks_erased, stats.outliers_removed);
  // At the solution the fit is the noise's: E sigma^2 |r|^2 = 2 * 0.5^2 at 0.5 px on the
  // equator, less where latitude and pyramid level make sigma < 1.
  EXPECT_LT(MeanChi2(map, camera, T_b_c, GetParam()), 0.5);
}

// The whole corridor at once: outliers go, the first keyframe stays, the fit reaches noise.
TEST_P(GlobalBATest, RefinesAWholeMapAndRemovesOutliers) {
  const camera::Equirectangular camera(1280, 640);
  const core::SE3 T_b_c = TestMount();
  SceneOptions scene_options;
  scene_options.outlier_ratio = 0.03;
  Scene scene = MakeCorridorScene(camera, T_b_c, 8, 1000, scene_options);
  map::Map& map = *scene.map;
  std::mt19937_64 rng(22);
  std::vector<map::LandmarkId> ids;
  for (const auto& [id, lm] : map.landmarks()) ids.push_back(id);
  double rot_before = 0.0;
  for (const auto& [id, kf] : map.keyframes()) {
    if (id == map.first_keyframe()) continue;
    PerturbKeyframe(map, id, 0.05, 0.5, rng);
    rot_before += RotationErrorDeg(kf->T_w_b, scene.T_w_b_true.at(id));
  }
  PerturbLandmarks(map, ids, 0.05, rng);
  const core::SE3 first = map.keyframe(map.first_keyframe())->T_w_b;

  GlobalBAOptions options;
  options.residual = GetParam();
  const BAStats stats = GlobalBundleAdjustment(map, camera, T_b_c, options);
  EXPECT_EQ(stats.keyframes, 7);
  EXPECT_EQ(stats.fixed_keyframes, 1);
  EXPECT_EQ(map.keyframe(map.first_keyframe())->T_w_b.translation(), first.translation());
  double rot_after = 0.0;
  for (const auto& [id, kf] : map.keyframes()) {
    if (id != map.first_keyframe()) {
      rot_after += RotationErrorDeg(kf->T_w_b, scene.T_w_b_true.at(id));
    }
  }
  EXPECT_LT(rot_after, 0.3 * rot_before);
  int removed = 0;
  for (const auto& [kf, lm] : scene.outliers) removed += !Observes(map, kf, lm);
  // A landmark seen from nearly one direction can follow its outlier in depth, and then its
  // true observations fail instead; ORB-SLAM's scheme accepts that, so not all 100 %.
  EXPECT_GE(removed, 0.95 * scene.outliers.size());
  // Whatever stays fits: the test after the solve leaves nothing above the threshold.
  EXPECT_LE(MaxChi2(map, camera, T_b_c, GetParam()), options.chi2_threshold);
  EXPECT_LT(MeanChi2(map, camera, T_b_c, GetParam()), 0.5);
}

// Distance from the first keyframe to the farthest one: the map's scale about its fixed pose.
double Spread(const map::Map& map) {
  const Eigen::Vector3d p0 = map.keyframe(map.first_keyframe())->T_w_b.translation();
  double spread = 0;
  for (const auto& [id, kf] : map.keyframes()) {
    spread = std::max(spread, (kf->T_w_b.translation() - p0).norm());
  }
  return spread;
}

// The refinements' BA on a metric map: landmarks 15 % too far pull a free gauge's scale along
// (the cost is the same at every scale); hold_scale_sigma keeps it and still fits.
TEST_P(GlobalBATest, HoldsTheScaleWhenAsked) {
  const camera::Equirectangular camera(1280, 640);
  const core::SE3 T_b_c = TestMount();
  auto run = [&](double hold_scale_sigma) {
    Scene scene = MakeCorridorScene(camera, T_b_c, 8, 1000, SceneOptions{});
    map::Map& map = *scene.map;
    std::mt19937_64 rng(23);
    for (const auto& [id, kf] : map.keyframes()) {
      if (id != map.first_keyframe()) PerturbKeyframe(map, id, 0.02, 0.2, rng);
    }
    const Eigen::Vector3d p0 = map.keyframe(map.first_keyframe())->T_w_b.translation();
    for (const auto& [id, lm] : map.landmarks()) {
      map.mutable_landmark(id)->p_w = p0 + 1.15 * (lm->p_w - p0);
    }
    const double before = Spread(map);
    GlobalBAOptions options;
    options.residual = GetParam();
    options.hold_scale_sigma = hold_scale_sigma;
    GlobalBundleAdjustment(map, camera, T_b_c, options);
    EXPECT_LT(MeanChi2(map, camera, T_b_c, GetParam()), 0.5);
    return Spread(map) / before;
  };
  const double free_ratio = run(0.0);
  const double held_ratio = run(1e-4);
  EXPECT_GT(std::abs(free_ratio - 1.0), 0.02) << "the free gauge did not move: no test";
  EXPECT_NEAR(held_ratio, 1.0, 1e-3);
}

INSTANTIATE_TEST_SUITE_P(BothResiduals, GlobalBATest,
                         ::testing::Values(ResidualKind::kPixel, ResidualKind::kTangent),
                         [](const ::testing::TestParamInfo<ResidualKind>& info) {
                           return info.param == ResidualKind::kPixel ? "Pixel" : "Tangent";
                         });

}  // namespace
}  // namespace panoair::optimize
