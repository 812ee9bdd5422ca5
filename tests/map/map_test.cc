#include "map/map.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>

namespace panoair::map {
namespace {

// A keyframe with n ORB keypoints whose descriptors are random but fixed by the seed.
std::unique_ptr<Keyframe> MakeKeyframe(int n, std::uint64_t seed, double x) {
  auto kf = std::make_unique<Keyframe>();
  kf->T_w_b = core::SE3(core::SO3(), Eigen::Vector3d(x, 0, 0));
  feature::FeatureSet set;
  set.type = feature::DescriptorType::kOrb;
  set.keypoints.resize(n);
  set.descriptors = cv::Mat(n, 32, CV_8U);
  std::mt19937_64 rng(seed);
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < 32; ++c) set.descriptors.at<std::uint8_t>(r, c) = rng() & 0xff;
  }
  kf->features.sets.push_back(set);
  return kf;
}

TEST(Map, CovisibilityCountsSharedLandmarksBothWays) {
  Map map;
  const KeyframeId a = map.AddKeyframe(MakeKeyframe(100, 1, 0));
  const KeyframeId b = map.AddKeyframe(MakeKeyframe(100, 2, 1));
  const KeyframeId c = map.AddKeyframe(MakeKeyframe(100, 3, 2));
  // a and b share 40 landmarks, b and c 20, a and c 5 (below the threshold of 15).
  for (int i = 0; i < 40; ++i) {
    const LandmarkId lm = map.AddLandmark(Eigen::Vector3d(i, 5, 0), a, {0, i});
    map.AddObservation(lm, b, {0, i});
    if (i < 5) map.AddObservation(lm, c, {0, i});
  }
  for (int i = 40; i < 60; ++i) {
    const LandmarkId lm = map.AddLandmark(Eigen::Vector3d(i, 5, 0), b, {0, i});
    map.AddObservation(lm, c, {0, i});
  }
  map.UpdateConnections(a);
  map.UpdateConnections(b);
  map.UpdateConnections(c);
  EXPECT_EQ(map.keyframe(a)->covisibility.at(b), 40);
  EXPECT_EQ(map.keyframe(b)->covisibility.at(a), 40);
  EXPECT_EQ(map.keyframe(b)->covisibility.at(c), 25);  // 20 + the 5 that a, b, c share
  EXPECT_EQ(map.keyframe(a)->covisibility.count(c), 0u);
  EXPECT_EQ(map.keyframe(b)->covisible_sorted, (std::vector<KeyframeId>{a, c}));
  EXPECT_EQ(map.keyframe(b)->parent, a);
  EXPECT_EQ(map.keyframe(c)->parent, b);
  EXPECT_EQ(map.LandmarksOf(b).size(), 60u);
  EXPECT_EQ(map.LandmarksOf(b, 3).size(), 5u);
}

TEST(Map, SortUniqueIdsEqualsSortThenUniqueForDenseAndSparseIds) {
  std::mt19937_64 rng(4);
  // Spans from a few times the count (the bitmap) to far beyond it (the sort), with
  // duplicates, around a large base as in a long run.
  for (const LandmarkId span : {LandmarkId{10}, LandmarkId{3000}, LandmarkId{1} << 40}) {
    for (const int n : {0, 1, 7, 2000}) {
      std::vector<LandmarkId> ids(n);
      for (LandmarkId& id : ids) id = 123456789 + rng() % span;
      if (n > 1) ids[n - 1] = ids[0];
      std::vector<LandmarkId> expected = ids;
      std::sort(expected.begin(), expected.end());
      expected.erase(std::unique(expected.begin(), expected.end()), expected.end());
      SortUniqueIds(&ids);
      EXPECT_EQ(ids, expected) << "span " << span << " n " << n;
    }
  }
}

TEST(Map, LandmarksOfManyKeyframesIsTheSortedUnionOfTheirs) {
  Map map;
  const KeyframeId a = map.AddKeyframe(MakeKeyframe(50, 1, 0));
  const KeyframeId b = map.AddKeyframe(MakeKeyframe(50, 2, 1));
  const KeyframeId c = map.AddKeyframe(MakeKeyframe(50, 3, 2));
  std::vector<LandmarkId> all;
  for (int i = 0; i < 50; ++i) {
    const LandmarkId lm = map.AddLandmark(Eigen::Vector3d(i, 5, 0), i % 2 ? a : c, {0, i});
    if (i % 3 == 0) map.AddObservation(lm, b, {0, i});
    all.push_back(lm);
  }
  map.EraseLandmark(all[6]);  // seen by c and b: in neither list afterwards
  for (const int min_obs : {1, 2}) {
    std::vector<LandmarkId> expected;
    for (const KeyframeId k : {c, b, a}) {
      const std::vector<LandmarkId> of_k = map.LandmarksOf(k, min_obs);
      expected.insert(expected.end(), of_k.begin(), of_k.end());
    }
    std::sort(expected.begin(), expected.end());
    expected.erase(std::unique(expected.begin(), expected.end()), expected.end());
    EXPECT_EQ(map.LandmarksOf(std::vector<KeyframeId>{c, b, a, 999}, min_obs), expected);
  }
  EXPECT_EQ(map.LandmarksOf(std::vector<KeyframeId>{a, b, c}).size(), 49u);
  EXPECT_EQ(map.LandmarksOf(std::vector<KeyframeId>{a, b, c}, 2).size(), 16u);
}

TEST(Map, ErasingALandmarkUnlinksEveryKeypoint) {
  Map map;
  const KeyframeId a = map.AddKeyframe(MakeKeyframe(10, 1, 0));
  const KeyframeId b = map.AddKeyframe(MakeKeyframe(10, 2, 1));
  const LandmarkId lm = map.AddLandmark(Eigen::Vector3d(1, 2, 3), a, {0, 3});
  map.AddObservation(lm, b, {0, 7});
  EXPECT_EQ(map.keyframe(b)->landmarks[0][7], lm);
  map.EraseLandmark(lm);
  EXPECT_EQ(map.landmark(lm), nullptr);
  EXPECT_EQ(map.keyframe(a)->landmarks[0][3], kNoId);
  EXPECT_EQ(map.keyframe(b)->landmarks[0][7], kNoId);
}

TEST(Map, ReplaceMovesObservationsAndKeepsOneKeypointPerKeyframe) {
  Map map;
  const KeyframeId a = map.AddKeyframe(MakeKeyframe(10, 1, 0));
  const KeyframeId b = map.AddKeyframe(MakeKeyframe(10, 2, 1));
  const KeyframeId c = map.AddKeyframe(MakeKeyframe(10, 3, 2));
  const LandmarkId keep = map.AddLandmark(Eigen::Vector3d(1, 2, 3), a, {0, 1});
  map.AddObservation(keep, b, {0, 1});
  const LandmarkId dup = map.AddLandmark(Eigen::Vector3d(1, 2, 3.01), b, {0, 2});
  map.AddObservation(dup, c, {0, 2});
  map.ReplaceLandmark(dup, keep);
  EXPECT_EQ(map.landmark(dup), nullptr);
  const Landmark* lm = map.landmark(keep);
  ASSERT_NE(lm, nullptr);
  EXPECT_EQ(lm->num_observations(), 3);
  EXPECT_EQ(lm->observations.at(b), (FeatureRef{0, 1}));  // b keeps its original keypoint
  EXPECT_EQ(map.keyframe(b)->landmarks[0][2], kNoId);
  EXPECT_EQ(map.keyframe(c)->landmarks[0][2], keep);
}

TEST(Map, ErasingAKeyframeReattachesChildrenAndMovesReferences) {
  Map map;
  const KeyframeId a = map.AddKeyframe(MakeKeyframe(50, 1, 0));
  const KeyframeId b = map.AddKeyframe(MakeKeyframe(50, 2, 1));
  const KeyframeId c = map.AddKeyframe(MakeKeyframe(50, 3, 2));
  for (int i = 0; i < 30; ++i) {
    const LandmarkId lm = map.AddLandmark(Eigen::Vector3d(i, 1, 0), b, {0, i});
    map.AddObservation(lm, a, {0, i});
    map.AddObservation(lm, c, {0, i});
  }
  for (KeyframeId k : {a, b, c}) map.UpdateConnections(k);
  ASSERT_EQ(map.keyframe(c)->parent, a);  // a and b tie at 30; the older wins
  map.EraseKeyframe(b);
  EXPECT_EQ(map.keyframe(b), nullptr);
  for (const auto& [id, lm] : map.landmarks()) {
    EXPECT_EQ(lm->observations.count(b), 0u);
    EXPECT_NE(lm->reference_keyframe, b);
  }
  EXPECT_EQ(map.keyframe(a)->covisibility.count(b), 0u);
  map.EraseKeyframe(a);  // the first keyframe stays
  EXPECT_NE(map.keyframe(a), nullptr);
}

TEST(Map, DistinctiveDescriptorIsTheMedoid) {
  Map map;
  std::vector<KeyframeId> kfs;
  for (int k = 0; k < 4; ++k) kfs.push_back(map.AddKeyframe(MakeKeyframe(1, 10 + k, k)));
  // Three observations share a descriptor; the fourth differs in every bit.
  cv::Mat common(1, 32, CV_8U, cv::Scalar(0x0f));
  for (int k = 0; k < 3; ++k) {
    common.copyTo(map.mutable_keyframe(kfs[k])->features.sets[0].descriptors.row(0));
  }
  cv::Mat odd(1, 32, CV_8U, cv::Scalar(0xf0));
  odd.copyTo(map.mutable_keyframe(kfs[3])->features.sets[0].descriptors.row(0));
  const LandmarkId lm = map.AddLandmark(Eigen::Vector3d(0, 0, 10), kfs[3], {0, 0});
  for (int k = 0; k < 3; ++k) map.AddObservation(lm, kfs[k], {0, 0});
  map.UpdateLandmarkAppearance(lm);
  EXPECT_EQ(cv::norm(map.landmark(lm)->descriptor, common, cv::NORM_HAMMING), 0);
}

// An inertial chain over `n` keyframes 0.1 s apart; interval k (into keyframe k) integrates
// 100 steps of a rotating, accelerating body that differs per interval, so merging has
// something to get wrong.
std::vector<KeyframeId> AddInertialChain(Map* map, int n) {
  std::vector<KeyframeId> ids;
  for (int k = 0; k < n; ++k) {
    auto kf = MakeKeyframe(5, 100 + k, k);
    kf->t_ns = k * 100'000'000;
    kf->inertial.emplace();
    kf->inertial->v_w = Eigen::Vector3d(k, 0.5, -0.25);
    if (k > 0) {
      auto pre = std::make_shared<imu::Preintegrated>(imu::ImuBias{}, imu::NoiseParams{});
      for (int step = 0; step < 100; ++step) {
        pre->Integrate(Eigen::Vector3d(0.1 * k, -0.2, 0.3 + 0.01 * step),
                       Eigen::Vector3d(0.5, 0.2 * k, 9.81 - 0.003 * step), 1e-3);
      }
      kf->inertial->from_previous = pre;
      kf->inertial->previous = ids.back();
    }
    const KeyframeId id = map->AddKeyframe(std::move(kf));
    if (!ids.empty()) map->mutable_keyframe(ids.back())->inertial->next = id;
    ids.push_back(id);
  }
  return ids;
}

TEST(Map, ErasingAKeyframeMergesTheInertialChain) {
  Map map;
  const std::vector<KeyframeId> ids = AddInertialChain(&map, 4);
  const auto erased_pre = map.keyframe(ids[2])->inertial->from_previous;
  const auto next_pre = map.keyframe(ids[3])->inertial->from_previous;
  const double next_dT = next_pre->delta_time();
  // The joint interval integrated at once, to compare with the merge.
  imu::Preintegrated joint(imu::ImuBias{}, imu::NoiseParams{});
  for (int k : {2, 3}) {
    for (int step = 0; step < 100; ++step) {
      joint.Integrate(Eigen::Vector3d(0.1 * k, -0.2, 0.3 + 0.01 * step),
                      Eigen::Vector3d(0.5, 0.2 * k, 9.81 - 0.003 * step), 1e-3);
    }
  }

  map.EraseKeyframe(ids[2]);
  const Keyframe* before = map.keyframe(ids[1]);
  const Keyframe* after = map.keyframe(ids[3]);
  ASSERT_TRUE(before->inertial && after->inertial);
  EXPECT_EQ(before->inertial->next, ids[3]);
  EXPECT_EQ(after->inertial->previous, ids[1]);
  const imu::Preintegrated& merged = *after->inertial->from_previous;
  EXPECT_NEAR(merged.delta_time(), 0.2, 1e-12);
  EXPECT_EQ(merged.num_steps(), 200u);
  EXPECT_LT((merged.delta_rotation().Inverse() * joint.delta_rotation()).Angle(), 1e-12);
  EXPECT_LT((merged.delta_velocity() - joint.delta_velocity()).norm(), 1e-12);
  EXPECT_LT((merged.delta_position() - joint.delta_position()).norm(), 1e-12);
  EXPECT_LT((merged.covariance() - joint.covariance()).norm(), 1e-9 * joint.covariance().norm());
  // A copy was merged: whoever holds the old preintegrations still sees them unchanged.
  EXPECT_NE(after->inertial->from_previous, next_pre);
  EXPECT_EQ(next_pre->delta_time(), next_dT);
  EXPECT_EQ(erased_pre->num_steps(), 100u);

  // Erasing the newest keyframe ends the chain at the one before.
  map.EraseKeyframe(ids[3]);
  EXPECT_EQ(map.keyframe(ids[1])->inertial->next, kNoId);
  EXPECT_EQ(map.last_keyframe(), ids[1]);
}

TEST(Map, ErasingTheStartOfAnInertialChainMakesTheNextOneItsStart) {
  Map map;
  map.AddKeyframe(MakeKeyframe(5, 1, -1));  // a visual-only first keyframe (never erased)
  const std::vector<KeyframeId> ids = AddInertialChain(&map, 3);
  map.mutable_keyframe(ids[0])->inertial->from_previous.reset();  // chain start
  map.EraseKeyframe(ids[0]);
  const KeyframeInertial& start = *map.keyframe(ids[1])->inertial;
  EXPECT_EQ(start.previous, kNoId);
  EXPECT_EQ(start.from_previous, nullptr);
  EXPECT_EQ(start.next, ids[2]);
  EXPECT_NE(map.keyframe(ids[2])->inertial->from_previous, nullptr);
}

TEST(Map, ApplyScaledRotationMovesPosesLandmarksVelocitiesAndErasedPoses) {
  Map map;
  const std::vector<KeyframeId> ids = AddInertialChain(&map, 3);
  map.mutable_keyframe(ids[1])->T_w_b =
      core::SE3(core::SO3::Exp(Eigen::Vector3d(0.1, 0.2, 0.3)), Eigen::Vector3d(1, 2, 3));
  map.mutable_keyframe(ids[2])->T_w_b =
      core::SE3(core::SO3::Exp(Eigen::Vector3d(-0.3, 0.1, 0.9)), Eigen::Vector3d(2, -1, 0.5));
  const LandmarkId lm = map.AddLandmark(Eigen::Vector3d(4, 5, 6), ids[1], {0, 0});
  map.AddObservation(lm, ids[2], {0, 1});
  map.UpdateConnections(ids[1]);
  map.UpdateConnections(ids[2]);
  ASSERT_EQ(map.keyframe(ids[2])->parent, ids[1]);
  map.EraseKeyframe(ids[2]);
  const core::SE3 erased_before = map.KeyframePose(ids[2]);
  const core::SE3 kf1_before = map.keyframe(ids[1])->T_w_b;
  const Eigen::Vector3d v1_before = map.keyframe(ids[1])->inertial->v_w;
  const double max_distance_before = map.landmark(lm)->max_distance;
  const Eigen::Vector3d view_before = map.landmark(lm)->mean_view_w;
  const auto bias_before = map.keyframe(ids[1])->inertial->bias.accel;
  map.set_imu_initialized(true);

  const core::SO3 R = core::SO3::Exp(Eigen::Vector3d(0.4, -0.2, 1.1));
  const double s = 2.7;
  map.ApplyScaledRotation(R, s);

  const Keyframe* kf1 = map.keyframe(ids[1]);
  EXPECT_LT((kf1->T_w_b.so3().Inverse() * (R * kf1_before.so3())).Angle(), 1e-12);
  EXPECT_LT((kf1->T_w_b.translation() - s * (R * kf1_before.translation())).norm(), 1e-12);
  EXPECT_LT((kf1->inertial->v_w - s * (R * v1_before)).norm(), 1e-12);
  EXPECT_EQ(kf1->inertial->bias.accel, bias_before);
  EXPECT_LT((map.landmark(lm)->p_w - s * (R * Eigen::Vector3d(4, 5, 6))).norm(), 1e-12);
  EXPECT_LT((map.landmark(lm)->mean_view_w - R * view_before).norm(), 1e-12);
  EXPECT_NEAR(map.landmark(lm)->max_distance, s * max_distance_before, 1e-12);
  // The erased keyframe's pose follows the same similarity.
  const core::SE3 erased_after = map.KeyframePose(ids[2]);
  EXPECT_LT((erased_after.so3().Inverse() * (R * erased_before.so3())).Angle(), 1e-12);
  EXPECT_LT((erased_after.translation() - s * (R * erased_before.translation())).norm(), 1e-12);
  // Distances scale, angles stay: the body-frame bearing of the landmark is unchanged.
  const Eigen::Vector3d bearing_after = (kf1->T_w_b.Inverse() * map.landmark(lm)->p_w).normalized();
  const Eigen::Vector3d bearing_before =
      (kf1_before.Inverse() * Eigen::Vector3d(4, 5, 6)).normalized();
  EXPECT_LT((bearing_after - bearing_before).norm(), 1e-12);

  EXPECT_TRUE(map.imu_initialized());
  map.Clear();
  EXPECT_FALSE(map.imu_initialized());
}

TEST(Map, TransformBodyFramesMovesLiveAndErasedKeyframesAlike) {
  Map map;
  const std::vector<KeyframeId> ids = AddInertialChain(&map, 3);
  map.mutable_keyframe(ids[1])->T_w_b =
      core::SE3(core::SO3::Exp(Eigen::Vector3d(0.1, 0.2, 0.3)), Eigen::Vector3d(1, 2, 3));
  map.mutable_keyframe(ids[2])->T_w_b =
      core::SE3(core::SO3::Exp(Eigen::Vector3d(-0.3, 0.1, 0.9)), Eigen::Vector3d(2, -1, 0.5));
  const LandmarkId lm = map.AddLandmark(Eigen::Vector3d(4, 5, 6), ids[1], {0, 0});
  map.AddObservation(lm, ids[2], {0, 1});
  map.UpdateConnections(ids[1]);
  map.UpdateConnections(ids[2]);
  map.EraseKeyframe(ids[2]);
  const core::SE3 erased_before = map.KeyframePose(ids[2]);
  const core::SE3 kf1_before = map.keyframe(ids[1])->T_w_b;

  // A lever arm with a rotation: every body, erased or not, is right-multiplied by it.
  const core::SE3 T_old_new(core::SO3::Exp(Eigen::Vector3d(0.05, -0.02, 0.3)),
                            Eigen::Vector3d(0.1, -0.03, 0.02));
  map.TransformBodyFrames(T_old_new);
  const core::SE3 expected_kf1 = kf1_before * T_old_new;
  const core::SE3 expected_erased = erased_before * T_old_new;
  EXPECT_LT((map.keyframe(ids[1])->T_w_b.Inverse() * expected_kf1).Log().norm(), 1e-12);
  EXPECT_LT((map.KeyframePose(ids[2]).Inverse() * expected_erased).Log().norm(), 1e-12);
  EXPECT_EQ(map.landmark(lm)->p_w, Eigen::Vector3d(4, 5, 6));  // landmarks stay
}

TEST(Map, AKeyframeErasedBeforeItWasConnectedKeepsAPose) {
  Map map;
  const KeyframeId a = map.AddKeyframe(MakeKeyframe(10, 1, 0));
  const KeyframeId b = map.AddKeyframe(MakeKeyframe(10, 2, 1));
  const KeyframeId c = map.AddKeyframe(MakeKeyframe(10, 3, 2));  // never connected: no parent
  ASSERT_EQ(map.keyframe(c)->parent, kNoId);
  const core::SE3 T_w_c = map.keyframe(c)->T_w_b;
  map.EraseKeyframe(c);
  ASSERT_EQ(map.keyframe(c), nullptr);
  EXPECT_LT((map.KeyframePose(c).Inverse() * T_w_c).Log().norm(), 1e-12);
  // It follows the newest older keyframe when that one moves.
  const core::SE3 shift(core::SO3::Exp(Eigen::Vector3d(0, 0, 0.2)), Eigen::Vector3d(0.5, 0, 0));
  map.mutable_keyframe(b)->T_w_b = shift * map.keyframe(b)->T_w_b;
  EXPECT_LT((map.KeyframePose(c).Inverse() * (shift * T_w_c)).Log().norm(), 1e-12);
  (void)a;
}

TEST(Map, AnErasedKeyframeIsInterpolatedBetweenItsNeighboursInTime) {
  Map map;
  std::vector<KeyframeId> ids;
  for (int i = 0; i < 5; ++i) {
    auto kf = MakeKeyframe(10, i + 1, i);
    kf->t_ns = 1'000'000'000LL * i;
    ids.push_back(map.AddKeyframe(std::move(kf)));
  }
  // ids[1] hangs on the first keyframe in the spanning tree, as after a two-view start.
  for (int i = 0; i < 20; ++i) {
    const LandmarkId lm = map.AddLandmark(Eigen::Vector3d(i, 5, 0), ids[0], {0, i % 10});
    map.AddObservation(lm, ids[1], {0, i % 10});
  }
  map.UpdateConnections(ids[1]);
  ASSERT_EQ(map.keyframe(ids[1])->parent, ids[0]);
  // A run of culled keyframes, the middle one first: ids[2] refers to ids[1] and ids[3],
  // both erased later, and ids[1] to ids[3] as well.
  map.EraseKeyframe(ids[2]);
  map.EraseKeyframe(ids[1]);
  map.EraseKeyframe(ids[3]);
  for (int i = 1; i <= 3; ++i) {
    EXPECT_LT((map.KeyframePose(ids[i]).translation() - Eigen::Vector3d(i, 0, 0)).norm(), 1e-12);
  }
  // A BA bends the map: the first keyframe stays, the last moves 0.8 m sideways. Each erased
  // keyframe moves by its share of the bend, i / 4 at time i (with a rigid hold on its
  // parent, the first keyframe, it would not move at all).
  const core::SE3 T_w_first = map.keyframe(ids[0])->T_w_b;
  map.mutable_keyframe(ids[4])->T_w_b = core::SE3(core::SO3(), Eigen::Vector3d(4, 0.8, 0));
  for (int i = 1; i <= 3; ++i) {
    const Eigen::Vector3d expected(i, 0.2 * i, 0);
    EXPECT_LT((map.KeyframePose(ids[i]).translation() - expected).norm(), 1e-12) << i;
    EXPECT_LT(map.KeyframePose(ids[i]).so3().Angle(), 1e-12) << i;
  }
  // With a turn too, each is interpolated between its neighbours as they were at its
  // erasure, recursively: ids[3] between the ends, ids[1] between the first and ids[3],
  // ids[2] between ids[1] and ids[3].
  const core::SE3 T_w_last(core::SO3::Exp(Eigen::Vector3d(0, 0, 0.4)), Eigen::Vector3d(4, 0.8, 0));
  map.mutable_keyframe(ids[4])->T_w_b = T_w_last;
  auto along = [](const core::SE3& T_w_a, double dx) {
    return T_w_a * core::SE3(core::SO3(), Eigen::Vector3d(dx, 0, 0));
  };
  const core::SE3 p3 =
      core::InterpolateDecoupled(along(T_w_first, 3), along(T_w_last, -1), 3.0 / 4.0);
  const core::SE3 p1 = core::InterpolateDecoupled(along(T_w_first, 1), along(p3, -2), 1.0 / 3.0);
  const core::SE3 p2 = core::InterpolateDecoupled(along(p1, 1), along(p3, -1), 0.5);
  const core::SE3 expected[3] = {p1, p2, p3};
  for (int i = 1; i <= 3; ++i) {
    EXPECT_LT((map.KeyframePose(ids[i]).Inverse() * expected[i - 1]).Log().norm(), 1e-12) << i;
  }
  EXPECT_THROW(map.KeyframePose(999), std::out_of_range);
}

}  // namespace
}  // namespace panoair::map
