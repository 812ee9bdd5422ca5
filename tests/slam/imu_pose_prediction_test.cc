// PredictPosesFromState: the poses the IMU alone gives from a keyframe's state, which the
// frames tracked since that keyframe take after an IMU update (System).

#include "slam/imu_pose_prediction.h"

#include <gtest/gtest.h>

#include <vector>

#include "optimize/vi_test_scene.h"

namespace panoair::slam {
namespace {

using optimize::testing::kGravityW;
using optimize::testing::TrueBias;
using optimize::testing::ViTrajectory;

class PredictPosesFromStateTest : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const imu::ImuSample& s : trajectory_.Sample(0.9, 3.0, 1'000'000, TrueBias())) {
      buffer_.Add(s);
    }
  }
  optimize::InertialState TrueState(double t) const {
    optimize::InertialState state;
    state.T_w_b = trajectory_.T_w_b(t);
    state.v_w = trajectory_.v_w(t);
    state.bias = TrueBias();
    return state;
  }
  static std::vector<core::TimestampNs> Times(double from, double to, double step) {
    std::vector<core::TimestampNs> times;
    for (double t = from; t <= to + 1e-9; t += step) times.push_back(core::SecondsToNs(t));
    return times;
  }

  const ViTrajectory trajectory_;
  ImuBuffer buffer_;
};

TEST_F(PredictPosesFromStateTest, TheTrueStateGivesTheTruePosesForASecond) {
  const std::vector<core::TimestampNs> times = Times(1.1, 2.0, 0.1);
  const std::vector<core::SE3> poses =
      PredictPosesFromState(TrueState(1.0), core::SecondsToNs(1.0), times, buffer_, {}, kGravityW);
  ASSERT_EQ(poses.size(), times.size());
  for (std::size_t k = 0; k < times.size(); ++k) {
    const double t = 1e-9 * static_cast<double>(times[k]);
    const core::SE3 truth = trajectory_.T_w_b(t);
    // Noise-free 1 kHz samples: what is left is the integration's discretisation.
    EXPECT_LT((poses[k].translation() - truth.translation()).norm(), 2e-3) << t;
    EXPECT_LT((poses[k].so3().Inverse() * truth.so3()).Angle(), 1e-4) << t;
  }
}

TEST_F(PredictPosesFromStateTest, AVelocityErrorMovesThePosesByItTimesTheTime) {
  // The state's velocity carries the scale: 0.3 m/s off puts the pose 0.3 dt off.
  optimize::InertialState state = TrueState(1.0);
  const Eigen::Vector3d dv(0.3, 0.0, 0.0);
  state.v_w += dv;
  const std::vector<core::TimestampNs> times = Times(1.5, 2.0, 0.5);
  const std::vector<core::SE3> poses =
      PredictPosesFromState(state, core::SecondsToNs(1.0), times, buffer_, {}, kGravityW);
  ASSERT_EQ(poses.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    const double t = 1e-9 * static_cast<double>(times[k]);
    const Eigen::Vector3d offset = poses[k].translation() - trajectory_.p_w(t);
    EXPECT_LT((offset - dv * (t - 1.0)).norm(), 2e-3) << t;
  }
}

TEST_F(PredictPosesFromStateTest, StopsWhereTheImuEnds) {
  const std::vector<core::TimestampNs> times = {core::SecondsToNs(2.5), core::SecondsToNs(3.5),
                                                core::SecondsToNs(3.6)};
  const std::vector<core::SE3> poses =
      PredictPosesFromState(TrueState(1.0), core::SecondsToNs(1.0), times, buffer_, {}, kGravityW);
  ASSERT_EQ(poses.size(), 1u);  // the buffer ends at 3.0 s
  EXPECT_LT((poses[0].translation() - trajectory_.p_w(2.5)).norm(), 5e-3);
}

TEST_F(PredictPosesFromStateTest, RecordsOfTheKeyframeSinceItTakeTheImuPosesAndNoOthers) {
  // Keyframe 7 at 1.0 s with its true state; every record starts 5 m off.
  constexpr map::KeyframeId kKeyframe = 7;
  const core::SE3 off(core::SO3(), Eigen::Vector3d(5.0, 5.0, 5.0));
  const auto record = [&](double t, map::KeyframeId reference) {
    FrameRecord r;
    r.t_ns = core::SecondsToNs(t);
    r.reference = reference;
    r.T_ref_b = off;
    return r;
  };
  std::vector<FrameRecord> records = {
      record(1.05, kKeyframe),  // before `first`: already linked to a next keyframe
      record(1.0, kKeyframe),   // the keyframe's own frame
      record(1.2, kKeyframe),   // re-predicted
      record(1.4, 5),           // another keyframe's
      record(1.6, kKeyframe),   // re-predicted
      record(2.9, kKeyframe),   // beyond the span
  };
  const RepredictedRecords result =
      RepredictRecordsFromState(&records, 1, kKeyframe, core::SecondsToNs(1.0), TrueState(1.0),
                                buffer_, {}, kGravityW, core::SecondsToNs(1.5));
  EXPECT_EQ(result.moved, 2);
  const core::SE3 T_kf_w = trajectory_.T_w_b(1.0).Inverse();
  for (std::size_t i : {std::size_t{2}, std::size_t{4}}) {
    const double t = 1e-9 * static_cast<double>(records[i].t_ns);
    const core::SE3 truth = T_kf_w * trajectory_.T_w_b(t);
    EXPECT_LT((records[i].T_ref_b.translation() - truth.translation()).norm(), 2e-3) << t;
    EXPECT_LT((records[i].T_ref_b.so3().Inverse() * truth.so3()).Angle(), 1e-4) << t;
  }
  EXPECT_GT(result.largest_move_m, 5.0);
  for (std::size_t i : {std::size_t{0}, std::size_t{1}, std::size_t{3}, std::size_t{5}}) {
    EXPECT_EQ(records[i].T_ref_b.translation(), off.translation()) << "record " << i;
  }
}

}  // namespace
}  // namespace panoair::slam
