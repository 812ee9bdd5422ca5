// When ViInitializer's refinements fall due: counted from the first keyframe, shifted by a late
// visual-inertial start (inertial.init.refine_shift_after_late_start), or from the start of the
// visual-inertial phase (inertial.init.refine_after_init, ORB-SLAM3's mTinit).

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "core/time.h"
#include "imu/preintegration.h"
#include "map/map.h"
#include "slam/vi_initializer.h"

namespace panoair::slam {
namespace {

// Appends a keyframe at t_s, 0.5 s after `previous`, to the map's inertial chain: at rest, the
// accelerometer reading gravity (Due reads only the times; Solve needs samples to solve on).
map::KeyframeId AddChainKeyframe(map::Map* map, double t_s, map::KeyframeId previous) {
  auto kf = std::make_unique<map::Keyframe>();
  kf->t_ns = core::SecondsToNs(t_s);
  kf->features.sets.emplace_back();
  kf->inertial.emplace();
  kf->inertial->previous = previous;
  if (previous != map::kNoId) {
    auto delta = std::make_shared<imu::Preintegrated>(imu::ImuBias{}, imu::NoiseParams{});
    for (int k = 0; k < 50; ++k) delta->Integrate(Eigen::Vector3d::Zero(), {0, 0, 9.81}, 0.01);
    kf->inertial->from_previous = std::move(delta);
  }
  const map::KeyframeId id = map->AddKeyframe(std::move(kf));
  if (previous != map::kNoId) map->mutable_keyframe(previous)->inertial->next = id;
  return id;
}

enum class Schedule { kFromFirstKeyframe, kShiftedAfterLateStart, kFromViStart };

// The visual-inertial phase starts vi_start_s into the map (30 s: a late initialisation, as on
// a flight that starts straight at constant speed). Returns the times (s of map) at which the
// two refinements, at 5.2 and 15.1 s (off the keyframes' 0.5 s grid, so that no comparison
// falls on a rounding), fall due; a refinement is taken as soon as it is due.
std::vector<double> RefinementTimesS(Schedule schedule, double vi_start_s) {
  ViInitializerOptions options;
  options.refine_after_s = {5.2, 15.1};
  options.refine_after_init = schedule == Schedule::kFromViStart;
  options.refine_shift_after_late_start = schedule == Schedule::kShiftedAfterLateStart;
  ViInitializer initializer(options, core::SE3(), core::SE3());
  map::Map map;
  map::KeyframeId last = map::kNoId;
  double t_s = 0.0;
  for (; t_s <= vi_start_s; t_s += 0.5) last = AddChainKeyframe(&map, t_s, last);
  MapTransform confirm;  // identity: the phase starts, nothing moves
  confirm.confirms = true;
  initializer.Apply(confirm, &map);
  EXPECT_TRUE(initializer.initialized());
  std::vector<double> due_s;
  for (; t_s <= 80.0; t_s += 0.5) {  // as local mapping asks: once per new keyframe
    last = AddChainKeyframe(&map, t_s, last);
    if (initializer.Due(map)) {
      due_s.push_back(std::round(map.keyframe(last)->t_ns * 1e-8) / 10);  // to 0.1 s
      // Solve counts the refinement (at rest the scale is unobservable: it fails, which is
      // still a refinement done, as a failed one is not retried).
      initializer.Solve(map);
    }
  }
  return due_s;
}

TEST(ViInitializerSchedule, RefinementsAlreadyDueAtALateStartFireAtOnceUnshifted) {
  // 30 s of map is past both times already: they come on the next two keyframes.
  EXPECT_EQ(RefinementTimesS(Schedule::kFromFirstKeyframe, 30.0),
            (std::vector<double>{30.5, 31.0}));
}

TEST(ViInitializerSchedule, ALateStartShiftsTheScheduleAndKeepsItsSpacing) {
  // 24.8 s late for the first: it comes on the next keyframe, the second 9.9 s after the
  // shifted first time (5.2 + 24.8 s).
  EXPECT_EQ(RefinementTimesS(Schedule::kShiftedAfterLateStart, 30.0),
            (std::vector<double>{30.5, 40.0}));
}

TEST(ViInitializerSchedule, AStartThatFindsOneRefinementDueKeepsTheSchedule) {
  // 8 s: late for the first (5.2 s), not for the second (15.1 s): nothing piles up.
  EXPECT_EQ(RefinementTimesS(Schedule::kShiftedAfterLateStart, 8.0),
            (std::vector<double>{8.5, 15.5}));
}

TEST(ViInitializerSchedule, AnEarlyStartKeepsTheScheduleOfTheFirstKeyframe) {
  EXPECT_EQ(RefinementTimesS(Schedule::kShiftedAfterLateStart, 3.0),
            (std::vector<double>{5.5, 15.5}));
  EXPECT_EQ(RefinementTimesS(Schedule::kFromFirstKeyframe, 3.0), (std::vector<double>{5.5, 15.5}));
}

TEST(ViInitializerSchedule, RefinementsCanCountFromTheVisualInertialStart) {
  EXPECT_EQ(RefinementTimesS(Schedule::kFromViStart, 30.0), (std::vector<double>{35.5, 45.5}));
}

}  // namespace
}  // namespace panoair::slam
