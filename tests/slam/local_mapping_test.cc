#include "slam/local_mapping.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <numbers>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "camera/equirectangular.h"
#include "feature/feature_grid.h"
#include "geometry/triangulation.h"

namespace panoair::slam {
namespace {

// A synthetic panoramic world: points all around a short path (full sphere, so some lie
// behind each camera's z axis and some across the seam), seen by keyframes whose keypoints are
// the true projections with 0.5 px noise. Every world point has its own random rBRIEF
// descriptor (different points differ in ~128 bits); each detection flips a few of its bits.
// A share of the points are "twins" of another point: the same descriptor with a few more bits
// flipped, as repeated texture gives, so that only geometry can tell them apart.
constexpr int kWidth = 1280;
constexpr int kHeight = 640;
constexpr double kScaleFactor = 1.2;
constexpr double kPixelNoise = 0.5;
constexpr double kDegToRad = std::numbers::pi / 180.0;

struct ScenePoint {
  Eigen::Vector3d p_w;
  int level = 0;                    // pyramid level at reference_distance
  double reference_distance = 1.0;  // from the middle of the path
  float angle_deg = 0.f;
  cv::Mat descriptor;  // 1 x 32 bytes
};

struct SceneKeyframe {
  core::SE3 T_w_b;
  feature::FeatureSet set;
  std::vector<int> point_of;       // keypoint -> world point, -1 for clutter
  std::map<int, int> keypoint_of;  // world point -> keypoint
};

struct Scene {
  camera::Equirectangular camera{kWidth, kHeight};
  core::SE3 T_b_c;
  std::vector<ScenePoint> points;
  std::vector<SceneKeyframe> keyframes;

  Eigen::Vector3d CameraCentre(int k) const { return (keyframes[k].T_w_b * T_b_c).translation(); }
};

// Camera z forward along body x, camera x right (body -y), camera y down (body -z), with a
// lever arm, so that body and camera poses differ.
core::SE3 Mount() {
  Eigen::Matrix3d R_b_c;
  R_b_c.col(0) = -Eigen::Vector3d::UnitY();
  R_b_c.col(1) = -Eigen::Vector3d::UnitZ();
  R_b_c.col(2) = Eigen::Vector3d::UnitX();
  return core::SE3(core::SO3::FromMatrix(R_b_c), Eigen::Vector3d(0.05, 0.0, 0.02));
}

double Uniform(std::mt19937_64& rng, double a, double b) {
  return a + (b - a) * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
}

double Gaussian(std::mt19937_64& rng) {
  // Box-Muller on our own uniform: the same numbers with every standard library.
  const double u1 = std::max(Uniform(rng, 0.0, 1.0), 1e-300), u2 = Uniform(rng, 0.0, 1.0);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

void FlipBits(cv::Mat* descriptor, int bits, std::mt19937_64& rng) {
  for (int b = 0; b < bits; ++b) {
    const int bit = static_cast<int>(rng() % 256);
    descriptor->at<std::uint8_t>(0, bit / 8) ^= static_cast<std::uint8_t>(1u << (bit % 8));
  }
}

cv::Mat RandomDescriptor(std::mt19937_64& rng) {
  cv::Mat d(1, 32, CV_8U);
  for (int c = 0; c < 32; ++c) d.at<std::uint8_t>(0, c) = static_cast<std::uint8_t>(rng() & 0xff);
  return d;
}

core::SE3 PathPose(int k) {
  const Eigen::Vector3d p_w(0.5 * k, 0.1 * std::sin(k), 0.03 * k);
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.15 * k, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(0.05 * std::sin(k), Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  return core::SE3(core::SO3::FromMatrix(R), p_w);
}

using DetectFn = std::function<bool(int keyframe, int point, std::mt19937_64& rng)>;

struct SceneOptions {
  int num_points = 800;
  int num_keyframes = 4;
  double twin_share = 0.2;
  double clutter_share = 0.15;
  int max_level = 3;
  /// A patch seen from closer is detected on a coarser level (ORB-SLAM's scale invariance):
  /// each detection's level follows the distance, as a real pyramid's would.
  bool levels_follow_distance = true;
};

Scene MakeScene(std::uint64_t seed, const SceneOptions& options, const DetectFn& detect) {
  std::mt19937_64 rng(seed);
  Scene scene;
  scene.T_b_c = Mount();
  const Eigen::Vector3d centre(0.45, 0.05, 0.0);
  for (int i = 0; i < options.num_points; ++i) {
    ScenePoint p;
    const Eigen::Vector3d dir(Gaussian(rng), Gaussian(rng), Gaussian(rng));
    p.reference_distance = Uniform(rng, 3.0, 10.0);
    p.p_w = centre + p.reference_distance * dir.normalized();
    p.level = static_cast<int>(rng() % (options.max_level + 1));
    p.angle_deg = static_cast<float>(Uniform(rng, 0.0, 360.0));
    if (i > 0 && Uniform(rng, 0.0, 1.0) < options.twin_share) {
      p.descriptor = scene.points[rng() % i].descriptor.clone();
      FlipBits(&p.descriptor, 6, rng);
    } else {
      p.descriptor = RandomDescriptor(rng);
    }
    scene.points.push_back(p);
  }
  for (int k = 0; k < options.num_keyframes; ++k) {
    SceneKeyframe kf;
    kf.T_w_b = PathPose(k);
    const core::SE3 T_c_w = (kf.T_w_b * scene.T_b_c).Inverse();
    std::vector<feature::Keypoint> keypoints;
    std::vector<cv::Mat> rows;
    std::vector<int> point_of;
    auto add = [&](const Eigen::Vector2d& uv_raw, int level, float angle, const cv::Mat& desc,
                   int point) {
      feature::Keypoint kp;
      kp.uv = Eigen::Vector2d(scene.camera.WrapU(uv_raw.x()),
                              std::clamp(uv_raw.y(), 0.0, kHeight - 1.0));
      kp.bearing_c = scene.camera.Unproject(kp.uv);
      kp.level = level;
      kp.scale = std::pow(kScaleFactor, level);
      kp.angle_deg = angle;
      kp.sigma = scene.camera.DistortionWeight(kp.uv.y(), level, kScaleFactor);
      keypoints.push_back(kp);
      rows.push_back(desc);
      point_of.push_back(point);
    };
    for (int i = 0; i < options.num_points; ++i) {
      if (!detect(k, i, rng)) continue;
      const ScenePoint& p = scene.points[i];
      Eigen::Vector2d uv;
      EXPECT_TRUE(scene.camera.Project(T_c_w * p.p_w, &uv));
      uv += kPixelNoise * Eigen::Vector2d(Gaussian(rng), Gaussian(rng));
      cv::Mat desc = p.descriptor.clone();
      FlipBits(&desc, 4, rng);
      int level = p.level;
      if (options.levels_follow_distance) {
        const double distance = (T_c_w * p.p_w).norm();
        const double shift = std::log(p.reference_distance / distance) / std::log(kScaleFactor);
        level = std::clamp(static_cast<int>(std::lround(p.level + shift)), 0, 7);
      }
      add(uv, level, p.angle_deg + static_cast<float>(Gaussian(rng)), desc, i);
    }
    const int clutter = static_cast<int>(options.clutter_share * keypoints.size());
    for (int c = 0; c < clutter; ++c) {
      add(Eigen::Vector2d(Uniform(rng, 0, kWidth), Uniform(rng, 0, kHeight - 1)),
          static_cast<int>(rng() % (options.max_level + 1)),
          static_cast<float>(Uniform(rng, 0, 360)), RandomDescriptor(rng), -1);
    }
    // Keypoint order unrelated to point order (Fisher-Yates on our own generator).
    std::vector<int> order(keypoints.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
    for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng() % i]);
    std::vector<cv::Mat> shuffled_rows;
    for (int idx : order) {
      kf.set.keypoints.push_back(keypoints[idx]);
      shuffled_rows.push_back(rows[idx]);
      kf.point_of.push_back(point_of[idx]);
    }
    cv::vconcat(shuffled_rows, kf.set.descriptors);
    kf.set.type = feature::DescriptorType::kOrb;
    for (int j = 0; j < static_cast<int>(kf.point_of.size()); ++j) {
      if (kf.point_of[j] >= 0) kf.keypoint_of[kf.point_of[j]] = j;
    }
    scene.keyframes.push_back(std::move(kf));
  }
  return scene;
}

// The map a tracker would hand over: every keyframe, and landmarks at the true positions for
// the points `mapped` says, observed wherever they were detected (at least twice).
std::unique_ptr<map::Map> BuildMap(const Scene& scene, const std::function<bool(int)>& mapped) {
  auto map = std::make_unique<map::Map>();
  for (const SceneKeyframe& s : scene.keyframes) {
    auto kf = std::make_unique<map::Keyframe>();
    kf->T_w_b = s.T_w_b;
    kf->features.sets.push_back(s.set);
    kf->grids.push_back(std::make_shared<feature::FeatureGrid>(scene.camera, s.set.keypoints));
    map->AddKeyframe(std::move(kf));
  }
  for (int i = 0; i < static_cast<int>(scene.points.size()); ++i) {
    if (!mapped(i)) continue;
    std::vector<int> observers;
    for (int k = 0; k < static_cast<int>(scene.keyframes.size()); ++k) {
      if (scene.keyframes[k].keypoint_of.count(i)) observers.push_back(k);
    }
    if (observers.size() < 2) continue;
    const map::LandmarkId lm = map->AddLandmark(
        scene.points[i].p_w, observers[0], {0, scene.keyframes[observers[0]].keypoint_of.at(i)});
    for (std::size_t o = 1; o < observers.size(); ++o) {
      map->AddObservation(lm, observers[o], {0, scene.keyframes[observers[o]].keypoint_of.at(i)});
    }
    map->UpdateLandmarkAppearance(lm);
  }
  for (const auto& [id, kf] : map->keyframes()) map->UpdateConnections(id);
  return map;
}

// The world point every observation of the landmark comes from, or -1 if they disagree or any
// is clutter (a wrong match).
int PointOf(const map::Map& map, const Scene& scene, map::LandmarkId id) {
  const map::Landmark* lm = map.landmark(id);
  int point = -2;
  for (const auto& [kf, ref] : lm->observations) {
    const int p = scene.keyframes[kf].point_of[ref.index];
    if (p < 0 || (point != -2 && p != point)) return -1;
    point = p;
  }
  return point;
}

double Parallax(const Scene& scene, int point, int k0, int k1) {
  const Eigen::Vector3d& p = scene.points[point].p_w;
  const Eigen::Vector3d a = p - scene.CameraCentre(k0), b = p - scene.CameraCentre(k1);
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

double Median(std::vector<double> values) {
  const auto mid = values.begin() + values.size() / 2;
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

// --- The partially mapped world of the main scenario ---

struct Scenario {
  Scene scene;
  std::unique_ptr<map::Map> map;
  std::set<map::LandmarkId> initial;  // landmarks before ProcessKeyframe
  std::vector<bool> mapped;
  int duplicate_point = -1;  // split into two landmarks, to be fused
  int bad_point = -1;        // carries a landmark with a low found ratio, to be culled
  map::LandmarkId bad_landmark = map::kNoId;
  LocalMappingStats stats;
};

Scenario RunScenario(std::uint64_t seed) {
  Scenario s;
  s.scene = MakeScene(seed, SceneOptions{},
                      [](int, int, std::mt19937_64& rng) { return Uniform(rng, 0.0, 1.0) < 0.9; });
  std::mt19937_64 rng(seed + 1);
  const int n = static_cast<int>(s.scene.points.size());
  s.mapped.resize(n);
  for (int i = 0; i < n; ++i) s.mapped[i] = Uniform(rng, 0.0, 1.0) < 0.5;
  auto seen_by_all = [&](int i) {
    for (const SceneKeyframe& kf : s.scene.keyframes) {
      if (!kf.keypoint_of.count(i)) return false;
    }
    return true;
  };
  // Planted cases: a mapped point of a coarse level seen everywhere, and an unmapped one.
  for (int i = 0; i < n && (s.duplicate_point < 0 || s.bad_point < 0); ++i) {
    if (!seen_by_all(i) || s.scene.points[i].level < 2) continue;
    if (s.mapped[i] && s.duplicate_point < 0) s.duplicate_point = i;
    if (!s.mapped[i] && s.bad_point < 0) s.bad_point = i;
  }
  s.map = BuildMap(s.scene, [&](int i) { return static_cast<bool>(s.mapped[i]); });
  map::Map& map = *s.map;
  {
    // The duplicate: keyframes 2 and 3 see the point through a second landmark (as when
    // tracking lost and re-created it), 2 cm off.
    const auto& ref = s.scene.keyframes;
    const int p = s.duplicate_point;
    const map::LandmarkId dup = map.AddLandmark(
        s.scene.points[p].p_w + Eigen::Vector3d(0.02, 0.0, 0.0), 3, {0, ref[3].keypoint_of.at(p)});
    map.AddObservation(dup, 2, {0, ref[2].keypoint_of.at(p)});
    map.UpdateLandmarkAppearance(dup);
    const map::LandmarkId original = map.keyframe(0)->landmarks[0][ref[0].keypoint_of.at(p)];
    map.UpdateLandmarkAppearance(original);
    // The bad one: created with keyframe 3, tracking then found it in 2 of 20 frames.
    const int b = s.bad_point;
    s.bad_landmark = map.AddLandmark(s.scene.points[b].p_w, 3, {0, ref[3].keypoint_of.at(b)});
    map.AddObservation(s.bad_landmark, 2, {0, ref[2].keypoint_of.at(b)});
    map.mutable_landmark(s.bad_landmark)->visible_count = 20;
    map.mutable_landmark(s.bad_landmark)->found_count = 2;
    for (const auto& [id, kf] : map.keyframes()) map.UpdateConnections(id);
  }
  for (const auto& [id, lm] : map.landmarks()) s.initial.insert(id);

  LocalMapping mapping(s.map.get(), s.scene.camera, s.scene.T_b_c, LocalMappingOptions{});
  mapping.ProcessKeyframe(3);
  s.stats = mapping.last_stats();
  return s;
}

TEST(LocalMapping, TriangulatesMostUnmappedPointsAccurately) {
  const Scenario s = RunScenario(7);
  const Scene& scene = s.scene;
  const map::Map& map = *s.map;
  const map::Keyframe* kf3 = map.keyframe(3);
  ASSERT_NE(kf3, nullptr);
  const Eigen::Vector3d c3 = scene.CameraCentre(3);
  const core::SE3 T_c3_w = (scene.keyframes[3].T_w_b * scene.T_b_c).Inverse();
  int eligible = 0, triangulated = 0, behind = 0, behind_triangulated = 0, seam = 0,
      seam_triangulated = 0;
  std::vector<double> relative_errors, oracle_errors;
  for (int i = 0; i < static_cast<int>(scene.points.size()); ++i) {
    if (s.mapped[i] || i == s.bad_point || !scene.keyframes[3].keypoint_of.count(i)) continue;
    bool parallax = false;
    for (int k = 0; k < 3; ++k) {
      if (scene.keyframes[k].keypoint_of.count(i) && Parallax(scene, i, k, 3) > kDegToRad) {
        parallax = true;
      }
    }
    if (!parallax) continue;
    ++eligible;
    const int kp = scene.keyframes[3].keypoint_of.at(i);
    const bool is_behind = (T_c3_w * scene.points[i].p_w).z() < 0.0;
    const double u = scene.keyframes[3].set.keypoints[kp].uv.x();
    const bool at_seam = u < 40.0 || u > kWidth - 40.0;
    behind += is_behind;
    seam += at_seam;
    const map::LandmarkId id = kf3->landmarks[0][kp];
    if (id == map::kNoId) continue;
    ASSERT_EQ(s.initial.count(id), 0u);
    ++triangulated;
    behind_triangulated += is_behind;
    seam_triangulated += at_seam;
    const Eigen::Vector3d& truth = scene.points[i].p_w;
    relative_errors.push_back((map.landmark(id)->p_w - truth).norm() / (truth - c3).norm());
    // What the data allows: all of the point's noisy bearings, triangulated with true poses.
    std::vector<core::SE3> T_c_w;
    std::vector<Eigen::Vector3d> bearings;
    for (const SceneKeyframe& kf : scene.keyframes) {
      if (!kf.keypoint_of.count(i)) continue;
      T_c_w.push_back((kf.T_w_b * scene.T_b_c).Inverse());
      bearings.push_back(kf.set.keypoints[kf.keypoint_of.at(i)].bearing_c);
    }
    const geometry::MultiViewPoint oracle = geometry::TriangulateMultiView(T_c_w, bearings, 0.0);
    oracle_errors.push_back((oracle.p_w - truth).norm() / (truth - c3).norm());
  }
  ASSERT_GT(eligible, 150);
  EXPECT_GT(triangulated, 0.8 * eligible) << triangulated << " of " << eligible;
  // The sphere has no blind side and no seam: both kinds are triangulated like the rest.
  ASSERT_GT(behind, 50);
  ASSERT_GT(seam, 3);
  EXPECT_GT(behind_triangulated, 0.8 * behind) << behind_triangulated << " of " << behind;
  EXPECT_GT(seam_triangulated, 0.6 * seam) << seam_triangulated << " of " << seam;
  // Local BA brings the two-view triangulations close to the best the noise allows.
  const double median = Median(relative_errors), oracle_median = Median(oracle_errors);
  EXPECT_LT(median, 0.02);
  EXPECT_LT(median, 1.5 * oracle_median) << median << " vs " << oracle_median;
  EXPECT_GE(s.stats.new_landmarks, triangulated);
}

TEST(LocalMapping, NoLandmarkJoinsKeypointsOfDifferentPoints) {
  const Scenario s = RunScenario(7);
  int checked = 0;
  for (const auto& [id, lm] : s.map->landmarks()) {
    EXPECT_GE(PointOf(*s.map, s.scene, id), 0) << "landmark " << id;
    EXPECT_GE(lm->num_observations(), 2);
    ++checked;
  }
  EXPECT_GT(checked, 500);
}

TEST(LocalMapping, FusesAPlantedDuplicate) {
  const Scenario s = RunScenario(7);
  const int p = s.duplicate_point;
  ASSERT_GE(p, 0);
  std::set<map::LandmarkId> holders;
  for (int k = 0; k < 4; ++k) {
    holders.insert(s.map->keyframe(k)->landmarks[0][s.scene.keyframes[k].keypoint_of.at(p)]);
  }
  ASSERT_EQ(holders.size(), 1u);
  const map::LandmarkId id = *holders.begin();
  ASSERT_NE(id, map::kNoId);
  EXPECT_EQ(s.map->landmark(id)->num_observations(), 4);
  EXPECT_GE(s.stats.fused, 1);
}

TEST(LocalMapping, CullsARecentLandmarkThatTrackingRarelyFinds) {
  const Scenario s = RunScenario(7);
  EXPECT_EQ(s.map->landmark(s.bad_landmark), nullptr);
  EXPECT_GE(s.stats.culled_landmarks, 1);
}

TEST(LocalMapping, RunsAreIdentical) {
  const Scenario a = RunScenario(11);
  const Scenario b = RunScenario(11);
  ASSERT_EQ(a.map->num_keyframes(), b.map->num_keyframes());
  ASSERT_EQ(a.map->num_landmarks(), b.map->num_landmarks());
  for (const auto& [id, kf] : a.map->keyframes()) {
    const map::Keyframe* other = b.map->keyframe(id);
    ASSERT_NE(other, nullptr);
    EXPECT_EQ(kf->T_w_b.matrix(), other->T_w_b.matrix());
    EXPECT_EQ(kf->landmarks, other->landmarks);
    EXPECT_EQ(kf->covisible_sorted, other->covisible_sorted);
  }
  for (const auto& [id, lm] : a.map->landmarks()) {
    const map::Landmark* other = b.map->landmark(id);
    ASSERT_NE(other, nullptr);
    EXPECT_EQ(lm->p_w, other->p_w);
    EXPECT_EQ(lm->observations, other->observations);
  }
  EXPECT_EQ(a.stats.new_landmarks, b.stats.new_landmarks);
  EXPECT_EQ(a.stats.fused, b.stats.fused);
}

// --- Redundant keyframes ---

// Five keyframes, every point mapped. "Common" points are seen by all keyframes; the "shared"
// points only by keyframes 1 and 3 (15% of what they see), so 1 and 3 carry information of
// their own. Keyframe 2 sees only common points: each of its landmarks has >= 3 other
// observers and it is redundant. Keyframe 0 (the first) and 4 (the current) are as redundant
// as 2 but must stay. `coarser_elsewhere` makes every other keyframe see the common points two
// levels coarser than keyframe 2 does, so that 2 is the finest view and must stay too.
std::unique_ptr<map::Map> RedundancyMap(bool coarser_elsewhere, Scene* scene) {
  constexpr int kCommon = 600, kShared = 110;
  SceneOptions options;
  options.num_points = kCommon + kShared;
  options.num_keyframes = 5;
  options.twin_share = 0.0;
  options.clutter_share = 0.0;
  options.max_level = 0;
  options.levels_follow_distance = false;
  *scene = MakeScene(
      3, options, [](int k, int i, std::mt19937_64&) { return i < kCommon || k == 1 || k == 3; });
  if (coarser_elsewhere) {
    for (int k : {0, 1, 3, 4}) {
      for (feature::Keypoint& kp : scene->keyframes[k].set.keypoints) {
        kp.level = 2;
        kp.scale = kScaleFactor * kScaleFactor;
        kp.sigma = scene->camera.DistortionWeight(kp.uv.y(), kp.level, kScaleFactor);
      }
    }
  }
  return BuildMap(*scene, [](int) { return true; });
}

TEST(LocalMapping, CullsTheRedundantKeyframeOnly) {
  Scene scene;
  std::unique_ptr<map::Map> map = RedundancyMap(false, &scene);
  LocalMapping mapping(map.get(), scene.camera, scene.T_b_c, LocalMappingOptions{});
  mapping.ProcessKeyframe(4);
  EXPECT_EQ(mapping.last_stats().culled_keyframes, 1);
  EXPECT_EQ(map->keyframe(2), nullptr);
  for (map::KeyframeId k : {0, 1, 3, 4}) EXPECT_NE(map->keyframe(k), nullptr) << k;
  for (const auto& [id, lm] : map->landmarks()) EXPECT_EQ(lm->observations.count(2), 0u);
  // Its landmarks live on in the other keyframes.
  EXPECT_EQ(map->num_landmarks(), scene.points.size());
}

// Visual-inertial, before the IMU is initialised: the redundant keyframe of the scene above is
// kept while the map holds no more than min_keyframes_before_culling keyframes (the
// initialiser needs them), and culled when the limit is lower (its neighbours 0.4 s apart).
TEST(LocalMapping, KeepsAYoungInertialMapsKeyframesForTheInitialiser) {
  for (int limit : {5, 4}) {
    Scene scene;
    std::unique_ptr<map::Map> map = RedundancyMap(false, &scene);
    for (map::KeyframeId k = 0; k < 5; ++k) {
      map::Keyframe* kf = map->mutable_keyframe(k);
      kf->t_ns = core::SecondsToNs(0.2 * static_cast<double>(k));
      kf->inertial.emplace();
      kf->inertial->previous = k == 0 ? map::kNoId : k - 1;
      kf->inertial->next = k == 4 ? map::kNoId : k + 1;
    }
    LocalMapping mapping(map.get(), scene.camera, scene.T_b_c, LocalMappingOptions{});
    InertialOptions inertial;
    inertial.enabled = true;
    inertial.min_keyframes_before_culling = limit;
    mapping.EnableInertial(inertial, Eigen::Vector3d(0, 0, -9.81), 0.0);
    mapping.ProcessKeyframe(4);
    SCOPED_TRACE("limit " + std::to_string(limit));
    if (limit >= 5) {
      EXPECT_EQ(mapping.last_stats().culled_keyframes, 0);
      EXPECT_NE(map->keyframe(2), nullptr);
    } else {
      EXPECT_EQ(mapping.last_stats().culled_keyframes, 1);
      EXPECT_EQ(map->keyframe(2), nullptr);
    }
  }
}

TEST(LocalMapping, KeepsAKeyframeThatSeesPointsMoreFinelyThanOthers) {
  Scene scene;
  std::unique_ptr<map::Map> map = RedundancyMap(true, &scene);
  LocalMapping mapping(map.get(), scene.camera, scene.T_b_c, LocalMappingOptions{});
  mapping.ProcessKeyframe(4);
  EXPECT_NE(map->keyframe(2), nullptr);
}

TEST(LocalMapping, RejectsAPyramidOtherThanTheMaps) {
  map::Map map;
  LocalMappingOptions options;
  options.scale_factor = 1.3;
  EXPECT_THROW(
      { LocalMapping bad(&map, camera::Equirectangular(kWidth, kHeight), core::SE3(), options); },
      std::invalid_argument);
  LocalMapping ok(&map, camera::Equirectangular(kWidth, kHeight), core::SE3(), {});
  EXPECT_THROW(ok.ProcessKeyframe(0), std::invalid_argument);  // no such keyframe
}

}  // namespace
}  // namespace panoair::slam
