// InertialTracker: which reference each frame's VI pose optimisation takes in each
// FrameReference mode as the map's newest keyframe changes or a new one is made.

#include "slam/inertial_tracker.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "optimize/pose_observations.h"
#include "optimize/vi_test_scene.h"

namespace panoair::slam {
namespace {

using optimize::testing::kGravityW;
using optimize::testing::TrueBias;
using optimize::testing::ViTrajectory;

constexpr double kT0 = 1.0;        // the first keyframe, s
constexpr double kFrameDt = 0.05;  // 20 Hz

class InertialTrackerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const imu::ImuSample& s :
         trajectory_.Sample(kT0 - 0.1, kT0 + 5.0, 1'000'000, TrueBias())) {
      buffer_.Add(s);
    }
    map_.set_imu_initialized(true);
  }

  static core::TimestampNs Ns(double t) { return core::SecondsToNs(t); }
  double FrameTime(int k) const { return kT0 + k * kFrameDt; }

  // Makes the current frame (at t, state as the tracker estimated it, pose T_w_b) a keyframe,
  // as Tracking does.
  map::KeyframeId MakeKeyframe(double t, const core::SE3& T_w_b) {
    tracker_.AdvanceTo(Ns(t));
    auto kf = std::make_unique<map::Keyframe>();
    kf->t_ns = Ns(t);
    kf->T_w_b = T_w_b;
    kf->inertial = tracker_.MakeKeyframeInertial();
    newest_ = map_.AddKeyframe(std::move(kf));
    tracker_.OnKeyframe(newest_, Ns(t), T_w_b);
    return newest_;
  }

  // The first keyframe at kT0 with the true state.
  void StartAtKeyframe() {
    tracker_.AdvanceTo(Ns(kT0));
    tracker_.SetFrameEstimate(trajectory_.v_w(kT0), TrueBias());
    MakeKeyframe(kT0, trajectory_.T_w_b(kT0));
    tracker_.OnFrameDone(Ns(kT0), true);
  }

  // Tracks frame k as Tracking does: predict, refine with 100 observations (0.5 px noise),
  // make it a keyframe when asked. Returns the refined state; *from_last_frame says which
  // reference Predict chose.
  optimize::InertialState TrackFrame(int k, FrameReference mode, bool make_keyframe,
                                     bool* from_last_frame) {
    const double t = FrameTime(k);
    EXPECT_TRUE(tracker_.AdvanceTo(Ns(t)));
    const std::optional<optimize::InertialState> predicted =
        tracker_.Predict(map_, kGravityW, mode);
    EXPECT_TRUE(predicted.has_value());
    if (!predicted) return {};
    *from_last_frame = tracker_.uses_last_frame();
    const std::optional<optimize::InertialState> reference = tracker_.KeyframeState(map_);
    const optimize::PoseInertialResult result = tracker_.Refine(
        camera_, T_b_c_, kGravityW, *reference, *predicted,
        optimize::testing::RandomObservations(camera_, trajectory_.T_w_b(t) * T_b_c_, 100, 0.5,
                                              static_cast<std::uint64_t>(k + 1)),
        optimize::PoseInertialOptions{});
    EXPECT_TRUE(result.converged) << "frame " << k;
    if (make_keyframe) MakeKeyframe(t, result.state.T_w_b);
    tracker_.OnFrameDone(Ns(t), result.converged);
    return result.state;
  }

  // 'F' (previous frame) or 'K' (keyframe) for each of the frames first..last. Before each
  // frame in `mapped_before` local mapping's BA moves the newest keyframe a little; each frame
  // in `keyframes` is made a keyframe.
  std::string References(FrameReference mode, int first, int last,
                         const std::vector<int>& mapped_before,
                         const std::vector<int>& keyframes = {}) {
    const auto contains = [](const std::vector<int>& frames, int k) {
      return std::find(frames.begin(), frames.end(), k) != frames.end();
    };
    std::string references;
    for (int k = first; k <= last; ++k) {
      if (contains(mapped_before, k)) {
        map_.mutable_keyframe(newest_)->inertial->v_w += Eigen::Vector3d(0.001, 0.0, 0.0);
      }
      bool from_last_frame = false;
      const optimize::InertialState state =
          TrackFrame(k, mode, contains(keyframes, k), &from_last_frame);
      EXPECT_LT((state.T_w_b.translation() - trajectory_.p_w(FrameTime(k))).norm(), 0.02)
          << "frame " << k;
      references += from_last_frame ? 'F' : 'K';
    }
    return references;
  }

  const camera::Equirectangular camera_{1280, 640};
  const core::SE3 T_b_c_ = optimize::testing::TestMount();
  const ViTrajectory trajectory_;
  ImuBuffer buffer_;
  map::Map map_;
  map::KeyframeId newest_ = map::kNoId;
  InertialTracker tracker_{imu::NoiseParams{}, &buffer_};
};

TEST_F(InertialTrackerTest, KeyframeModeAlwaysRefersToTheKeyframe) {
  StartAtKeyframe();
  EXPECT_EQ(References(FrameReference::kKeyframe, 1, 8, {4}, {6}), "KKKKKKKK");
}

TEST_F(InertialTrackerTest, UntilMappedGoesFrameToFrameUntilTheKeyframeIsMapped) {
  StartAtKeyframe();
  // Frame 1 has no previous frame's prior yet. The keyframe's BA before frame 4 ends the
  // frame-to-frame run for good; frame 6 is a new keyframe, a copy of a tracked frame, so
  // frames go on from the previous one until its BA (before frame 9).
  EXPECT_EQ(References(FrameReference::kLastFrameUntilMapped, 1, 10, {4, 9}, {6}), "KFFKKKFFKK");
}

TEST_F(InertialTrackerTest, LastFrameReturnsToTheKeyframeForOneFrameAfterEachChange) {
  StartAtKeyframe();
  // A new keyframe (frame 5) is no change: it holds the frame's own state.
  EXPECT_EQ(References(FrameReference::kLastFrame, 1, 9, {4, 7}, {5}), "KFFKFFKFF");
}

TEST_F(InertialTrackerTest, AFrameWithoutAnOptimisedPoseOrANewBiasIsNoReference) {
  StartAtKeyframe();
  EXPECT_EQ(References(FrameReference::kLastFrame, 1, 2, {}), "KF");
  // Frame 3 kept only an IMU guess (Tracking: OnFrameDone(t, false)).
  ASSERT_TRUE(tracker_.AdvanceTo(Ns(FrameTime(3))));
  ASSERT_TRUE(tracker_.Predict(map_, kGravityW, FrameReference::kLastFrame).has_value());
  tracker_.OnFrameDone(Ns(FrameTime(3)), false);
  EXPECT_EQ(References(FrameReference::kLastFrame, 4, 5, {}), "KF");
  // A map transform sets a new bias: the previous frame's state is in the old world.
  tracker_.SetBias(TrueBias());
  EXPECT_EQ(References(FrameReference::kLastFrame, 6, 7, {}), "KF");
}

}  // namespace
}  // namespace panoair::slam
