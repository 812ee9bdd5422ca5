// When ViInitializer's refinements fall due: counted from the first keyframe, or from the start
// of the visual-inertial phase (inertial.init.refine_after_init, ORB-SLAM3's mTinit).

#include <gtest/gtest.h>

#include <memory>

#include "core/time.h"
#include "imu/preintegration.h"
#include "map/map.h"
#include "slam/vi_initializer.h"

namespace panoair::slam {
namespace {

// Appends a keyframe at t_s to the map's inertial chain (no IMU samples: Due only reads times).
map::KeyframeId AddChainKeyframe(map::Map* map, double t_s, map::KeyframeId previous) {
  auto kf = std::make_unique<map::Keyframe>();
  kf->t_ns = core::SecondsToNs(t_s);
  kf->features.sets.emplace_back();
  kf->inertial.emplace();
  kf->inertial->previous = previous;
  if (previous != map::kNoId) {
    kf->inertial->from_previous =
        std::make_shared<imu::Preintegrated>(imu::ImuBias{}, imu::NoiseParams{});
  }
  const map::KeyframeId id = map->AddKeyframe(std::move(kf));
  if (previous != map::kNoId) map->mutable_keyframe(previous)->inertial->next = id;
  return id;
}

// The visual-inertial phase starts 30 s into the map (a late initialisation, as on a flight
// that starts straight at constant speed); the first refinement is due 5 s after one of the
// two origins.
double FirstRefinementTimeS(bool refine_after_init) {
  ViInitializerOptions options;
  options.refine_after_s = {5.0, 15.0};
  options.refine_after_init = refine_after_init;
  ViInitializer initializer(options, core::SE3(), core::SE3());
  map::Map map;
  map::KeyframeId last = map::kNoId;
  double t_s = 0.0;
  for (; t_s <= 30.0; t_s += 0.5) last = AddChainKeyframe(&map, t_s, last);
  MapTransform confirm;  // identity: the phase starts, nothing moves
  confirm.confirms = true;
  initializer.Apply(confirm, &map);
  EXPECT_TRUE(initializer.initialized());
  for (; t_s <= 60.0; t_s += 0.5) {
    if (initializer.Due(map)) return map.keyframe(last)->t_ns * 1e-9;
    last = AddChainKeyframe(&map, t_s, last);
  }
  return -1.0;
}

TEST(ViInitializerSchedule, RefinementsCountFromTheFirstKeyframeByDefault) {
  // 30 s of map is past 5 s already: due at once.
  EXPECT_DOUBLE_EQ(FirstRefinementTimeS(false), 30.0);
}

TEST(ViInitializerSchedule, RefinementsCanCountFromTheVisualInertialStart) {
  EXPECT_DOUBLE_EQ(FirstRefinementTimeS(true), 35.0);
}

}  // namespace
}  // namespace panoair::slam
