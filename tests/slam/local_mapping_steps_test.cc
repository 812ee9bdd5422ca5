// Unit tests of the pieces of LocalMapping: the epipolar gate on the sphere, the matching it
// restricts, the probation rules of recent landmarks and the options' checks.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

#include "camera/equirectangular.h"
#include "feature/matcher.h"
#include "slam/local_mapping_options.h"
#include "slam/local_mapping_recent.h"
#include "slam/triangulation_matching.h"

namespace panoair::slam {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

core::SE3 RelativePose() {
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.2, 1.0, -0.3).normalized()).toRotationMatrix();
  return core::SE3(core::SO3::FromMatrix(R), Eigen::Vector3d(0.5, -0.1, 0.2));
}

TEST(EpipolarAngle, IsZeroForATrueCorrespondenceOnEverySideOfTheSphere) {
  const core::SE3 T_c1_c0 = RelativePose();
  std::mt19937_64 rng(1);
  std::normal_distribution<double> normal;
  int behind = 0;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p_c0 = 5.0 * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    behind += p_c0.z() < 0.0;
    const Eigen::Vector3d p_c1 = T_c1_c0 * p_c0;
    EXPECT_LT(EpipolarAngle(T_c1_c0, p_c0.normalized(), p_c1.normalized()), 1e-9);
    // Tilting the second bearing out of the epipolar plane by 2 degrees reads 2 degrees.
    const Eigen::Vector3d t = T_c1_c0.translation();
    const Eigen::Vector3d normal_c1 = t.cross(T_c1_c0.rotation() * p_c0).normalized();
    const Eigen::Vector3d axis = normal_c1.cross(p_c1).normalized();
    const Eigen::Vector3d tilted = Eigen::AngleAxisd(2.0 * kDegToRad, axis) * p_c1.normalized();
    EXPECT_NEAR(EpipolarAngle(T_c1_c0, p_c0.normalized(), tilted), 2.0 * kDegToRad, 1e-9);
  }
  EXPECT_GT(behind, 50);
}

// Two views of points all around, each point with a look-alike elsewhere (same descriptor but
// for a few bits). In view 1 some originals are missing, so their nearest descriptor is the
// look-alike's; others are replaced by a decoy on the epipolar great circle but at negative
// depth (the antipode of the true bearing), with the original's descriptor.
struct TwinViews {
  core::SE3 T_c1_c0;
  feature::FeatureSet set0, set1;
  std::vector<int> point0, point1;  // world point of each keypoint, -1 for a decoy
};

TwinViews MakeTwinViews() {
  TwinViews v;
  v.T_c1_c0 = RelativePose();
  const camera::Equirectangular camera(1280, 640);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal;
  constexpr int kPoints = 300;
  std::vector<Eigen::Vector3d> points(kPoints);
  std::vector<cv::Mat> descriptors(kPoints);
  for (int i = 0; i < kPoints; ++i) {
    points[i] = 6.0 * Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
    if (i % 2 == 1) {
      descriptors[i] = descriptors[i - 1].clone();
      descriptors[i].at<std::uint8_t>(0, rng() % 32) ^= 0x5;  // a look-alike of point i - 1
    } else {
      descriptors[i] = cv::Mat(1, 32, CV_8U);
      for (int c = 0; c < 32; ++c) descriptors[i].at<std::uint8_t>(0, c) = rng() & 0xff;
    }
  }
  auto add = [&](feature::FeatureSet* set, std::vector<int>* truth, const Eigen::Vector3d& b,
                 const cv::Mat& d, int point) {
    feature::Keypoint kp;
    camera.Project(b, &kp.uv);
    kp.bearing_c = b.normalized();
    set->keypoints.push_back(kp);
    set->descriptors.push_back(d);
    truth->push_back(point);
  };
  for (int i = 0; i < kPoints; ++i) {
    add(&v.set0, &v.point0, points[i], descriptors[i], i);
    const Eigen::Vector3d b1 = v.T_c1_c0 * points[i];
    if (i % 6 == 0) continue;  // missing: twin is nearest
    if (i % 6 == 2)
      add(&v.set1, &v.point1, -b1, descriptors[i], -1);  // decoy at negative depth
    else
      add(&v.set1, &v.point1, b1, descriptors[i], i);
  }
  return v;
}

std::vector<int> All(const feature::FeatureSet& set) {
  std::vector<int> all(set.size());
  for (int i = 0; i < set.size(); ++i) all[i] = i;
  return all;
}

TEST(MatchForTriangulation, TheSphericalEpipolarGateRejectsLookAlikesAndDecoys) {
  const TwinViews v = MakeTwinViews();
  // Without geometry, descriptors alone pick look-alikes and decoys.
  feature::MatchOptions plain;
  plain.ratio = 1.f;
  plain.mutual = false;
  plain.check_orientation = false;
  int plain_wrong = 0;
  for (const feature::Match& m : feature::MatchBruteForce(v.set0, v.set1, plain)) {
    plain_wrong += v.point0[m.query] != v.point1[m.train];
  }
  EXPECT_GT(plain_wrong, 40);

  TriangulationMatchOptions options;
  const std::vector<feature::Match> matches =
      MatchForTriangulation(v.set0, All(v.set0), v.set1, All(v.set1), v.T_c1_c0, options);
  int right = 0, wrong = 0, decoys = 0;
  for (const feature::Match& m : matches) {
    (v.point0[m.query] == v.point1[m.train] ? right : wrong)++;
    decoys += v.point1[m.train] < 0;
    // Everything returned lies within the gate; a look-alike can only slip through by landing
    // in the 1-degree band of the epipolar half circle by chance (under 1% of the sphere).
    EXPECT_LT(EpipolarAngle(v.T_c1_c0, v.set0.keypoints[m.query].bearing_c,
                            v.set1.keypoints[m.train].bearing_c),
              options.max_epipolar_angle_rad);
  }
  EXPECT_EQ(decoys, 0);  // on the epipolar great circle, but at negative depth
  EXPECT_LE(wrong, 2);
  int matchable = 0;
  for (int p : v.point1) matchable += p >= 0;
  EXPECT_GT(right, 0.9 * matchable) << right << " of " << matchable;
}

TEST(MatchForTriangulation, HonoursTheCandidateLists) {
  const TwinViews v = MakeTwinViews();
  const std::vector<int> only = {3, 4, 5};
  const std::vector<feature::Match> matches =
      MatchForTriangulation(v.set0, only, v.set1, All(v.set1), v.T_c1_c0, {});
  for (const feature::Match& m : matches) {
    EXPECT_TRUE(m.query == 3 || m.query == 4 || m.query == 5);
  }
  EXPECT_TRUE(MatchForTriangulation(v.set0, All(v.set0), v.set1, {}, v.T_c1_c0, {}).empty());
}

// The gate of MatchForTriangulation as its contract states it, tested on every pair: the
// reference its azimuth index must reproduce exactly.
std::vector<feature::Match> MatchForTriangulationEveryPair(const feature::FeatureSet& set0,
                                                           const feature::FeatureSet& set1,
                                                           const core::SE3& T_c1_c0,
                                                           const TriangulationMatchOptions& o) {
  std::vector<feature::Match> matches;
  const Eigen::Vector3d t_hat = T_c1_c0.translation().normalized();
  for (int i0 = 0; i0 < set0.size(); ++i0) {
    const Eigen::Vector3d f0 = T_c1_c0.rotation() * set0.keypoints[i0].bearing_c.normalized();
    const Eigen::Vector3d n = t_hat.cross(f0).normalized();
    float best = 1e9f, second = 1e9f;
    int best_j = -1;
    for (int j = 0; j < set1.size(); ++j) {
      const Eigen::Vector3d f1 = set1.keypoints[j].bearing_c.normalized();
      const double s =
          std::sin(o.max_epipolar_angle_rad * std::pow(o.scale_factor, set1.keypoints[j].level));
      if (std::abs(f1.dot(n)) > s || f1.dot(n.cross(t_hat)) < -s || f1.dot(f0.cross(n)) < -s) {
        continue;
      }
      const float d = static_cast<float>(
          cv::norm(set0.descriptors.row(i0), set1.descriptors.row(j), cv::NORM_HAMMING));
      if (d < best) {
        second = best;
        best = d;
        best_j = j;
      } else if (d < second) {
        second = d;
      }
    }
    if (best_j < 0 || best > o.max_hamming || !(o.ratio >= 1.f || best < o.ratio * second)) {
      continue;
    }
    matches.push_back({i0, best_j, best});
  }
  std::vector<feature::Match> unique;  // one per keypoint of set1: the closest, then lower i0
  for (const feature::Match& m : matches) {
    bool beaten = false;
    for (const feature::Match& other : matches) {
      beaten |= other.train == m.train && (other.distance < m.distance ||
                                           (other.distance == m.distance && other.query < m.query));
    }
    if (!beaten) unique.push_back(m);
  }
  return unique;
}

TEST(MatchForTriangulation, FindsExactlyWhatTestingEveryPairFinds) {
  // Random bearings all over the sphere, random descriptors (so equal distances are common),
  // no ratio test: every keypoint of set0 with a candidate in its gate yields a match, so any
  // candidate the azimuth index missed or any tie broken differently shows.
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal;
  auto random_set = [&](int n) {
    feature::FeatureSet set;
    set.descriptors = cv::Mat(n, 32, CV_8U);
    for (int i = 0; i < n; ++i) {
      feature::Keypoint kp;
      kp.bearing_c = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
      kp.level = static_cast<int>(rng() % 8);
      set.keypoints.push_back(kp);
      for (int c = 0; c < 32; ++c) set.descriptors.at<std::uint8_t>(i, c) = rng() & 0xff;
    }
    return set;
  };
  const feature::FeatureSet set0 = random_set(400), set1 = random_set(1500);
  TriangulationMatchOptions options;
  options.ratio = 1.f;
  options.max_hamming = 256;
  const core::SO3 R = RelativePose().so3();
  // Baselines along and across the index's helper axes, and a general one.
  for (const Eigen::Vector3d& t :
       {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 0, -2), Eigen::Vector3d(0.5, -0.1, 0.2)}) {
    const core::SE3 T_c1_c0(R, t);
    for (double gate_deg : {1.0, 8.0}) {  // 8 deg at level 7 is too wide to index: all tested
      options.max_epipolar_angle_rad = gate_deg * kDegToRad;
      const std::vector<feature::Match> fast =
          MatchForTriangulation(set0, All(set0), set1, All(set1), T_c1_c0, options);
      const std::vector<feature::Match> reference =
          MatchForTriangulationEveryPair(set0, set1, T_c1_c0, options);
      EXPECT_GT(reference.size(), 100u);
      ASSERT_EQ(fast.size(), reference.size()) << "t " << t.transpose() << " gate " << gate_deg;
      for (std::size_t k = 0; k < fast.size(); ++k) {
        EXPECT_EQ(fast[k].query, reference[k].query);
        EXPECT_EQ(fast[k].train, reference[k].train);
        EXPECT_EQ(fast[k].distance, reference[k].distance);
      }
    }
  }
}

// --- Probation of recent landmarks ---

std::unique_ptr<map::Keyframe> TinyKeyframe() {
  auto kf = std::make_unique<map::Keyframe>();
  feature::FeatureSet set;
  set.keypoints.resize(4);
  set.descriptors = cv::Mat::zeros(4, 32, CV_8U);
  kf->features.sets.push_back(set);
  return kf;
}

TEST(RecentLandmarks, FollowOrbSlamsCullingRules) {
  map::Map map;
  for (int k = 0; k < 6; ++k) map.AddKeyframe(TinyKeyframe());
  auto landmark = [&](map::KeyframeId first, std::vector<map::KeyframeId> others, int slot) {
    const map::LandmarkId id = map.AddLandmark(Eigen::Vector3d(1, 2, 3), first, {0, slot});
    for (map::KeyframeId k : others) map.AddObservation(id, k, {0, slot});
    return id;
  };
  const map::LandmarkId rarely_found = landmark(1, {0, 2}, 0);
  map.mutable_landmark(rarely_found)->visible_count = 9;
  map.mutable_landmark(rarely_found)->found_count = 2;  // 0.22 < 0.25
  const map::LandmarkId two_views = landmark(1, {0}, 1);
  const map::LandmarkId three_views = landmark(1, {0, 2}, 2);
  const map::LandmarkId young_two_views = landmark(2, {1}, 3);

  RecentLandmarks recent;
  for (map::LandmarkId id : {rarely_found, two_views, three_views, young_two_views}) {
    recent.Add(id);
  }
  const LocalMappingOptions options;
  // At keyframe 2 only the found ratio culls: the others are too young to judge.
  EXPECT_EQ(recent.Cull(map, 2, options), 1);
  EXPECT_EQ(map.landmark(rarely_found), nullptr);
  EXPECT_EQ(recent.size(), 3u);
  // Two keyframes after its creation, a landmark still seen by 2 keyframes goes.
  EXPECT_EQ(recent.Cull(map, 3, options), 1);
  EXPECT_EQ(map.landmark(two_views), nullptr);
  EXPECT_NE(map.landmark(three_views), nullptr);
  EXPECT_NE(map.landmark(young_two_views), nullptr);
  // Three keyframes after, the survivor leaves probation; the younger one is culled now.
  EXPECT_EQ(recent.Cull(map, 4, options), 1);
  EXPECT_EQ(map.landmark(young_two_views), nullptr);
  EXPECT_NE(map.landmark(three_views), nullptr);
  EXPECT_EQ(recent.size(), 0u);
  // Landmarks erased elsewhere just leave the list.
  recent.Add(three_views);
  map.EraseLandmark(three_views);
  EXPECT_EQ(recent.Cull(map, 5, options), 0);
  EXPECT_EQ(recent.size(), 0u);
}

TEST(LocalMappingOptions, DefaultsAreValidAndBadValuesNameTheKey) {
  EXPECT_NO_THROW(LocalMappingOptions{}.Check());
  auto message = [](const LocalMappingOptions& o) -> std::string {
    try {
      o.Check();
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  LocalMappingOptions o;
  o.min_parallax_deg = -1.0;
  EXPECT_NE(message(o).find("min_parallax_deg"), std::string::npos);
  o = {};
  o.redundant_keyframe_ratio = 1.5;
  EXPECT_NE(message(o).find("redundant_keyframe_ratio"), std::string::npos);
  o = {};
  o.residual = camera::ResidualKind::kPixel;  // BA would classify outliers differently
  EXPECT_NE(message(o).find("ba.residual"), std::string::npos);
  o = {};
  o.max_epipolar_angle_deg = 0.0;
  EXPECT_NE(message(o).find("max_epipolar_angle_deg"), std::string::npos);
}

}  // namespace
}  // namespace panoair::slam
