#include "optimize/pose_inertial.h"

#include <gtest/gtest.h>

#include <random>

#include "pose_observations.h"
#include "vi_test_scene.h"

namespace panoair::optimize {
namespace {

using namespace panoair::optimize::testing;

constexpr double kTi = 1.0;   // reference (last keyframe) time, s
constexpr double kTj = 1.05;  // frame time: 20 Hz after it

class PoseInertialTest : public ::testing::Test {
 protected:
  const camera::Equirectangular camera_{1280, 640};
  const core::SE3 T_b_c_ = TestMount();
  const ViTrajectory trajectory_;
  // Noise-free IMU with the true biases, linearised at zero (the correction is exercised).
  const std::shared_ptr<const imu::Preintegrated> preintegrated_ =
      Preintegrate(trajectory_, kTi, kTj, TrueBias(), {});

  InertialState TrueState(double t) const { return TrueInertialState(trajectory_, t); }

  // `count` points 3-10 m around the frame, seen with `noise_px` of pixel noise.
  std::vector<PoseObservation> Observations(int count, double noise_px, std::uint64_t seed) const {
    return RandomObservations(camera_, trajectory_.T_w_b(kTj) * T_b_c_, count, noise_px, seed);
  }

  static InertialState Perturbed(const InertialState& s, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    InertialState p = s;
    p.T_w_b = core::SE3(s.T_w_b.so3() * core::SO3::Exp(2.0 * kDeg * RandomUnit(rng)),
                        s.T_w_b.translation() + 0.1 * RandomUnit(rng));
    p.v_w += 0.3 * RandomUnit(rng);
    p.bias.gyro += 0.005 * RandomUnit(rng);
    p.bias.accel += 0.1 * RandomUnit(rng);
    return p;
  }

  PoseInertialResult Run(const InertialState& initial,
                         const std::vector<PoseObservation>& observations) const {
    return OptimizePoseInertial(camera_, T_b_c_, kGravityW, TrueState(kTi), preintegrated_, initial,
                                observations, PoseInertialOptions{});
  }
};

TEST_F(PoseInertialTest, RecoversTheTrueStateNoiseFree) {
  const InertialState truth = TrueState(kTj);
  const std::vector<PoseObservation> observations = Observations(80, 0.0, 1);
  const PoseInertialResult result = Run(Perturbed(truth, 2), observations);
  EXPECT_TRUE(result.converged);
  EXPECT_EQ(result.num_inliers, 80);
  EXPECT_LT(TranslationError(result.state.T_w_b, truth.T_w_b), 1e-4);
  EXPECT_LT(RotationErrorDeg(result.state.T_w_b, truth.T_w_b), 1e-3);
  EXPECT_LT((result.state.v_w - truth.v_w).norm(), 1e-3);
  // b_j follows b_i (= the truth) through the random walk.
  EXPECT_LT((result.state.bias.gyro - truth.bias.gyro).norm(), 1e-6);
  EXPECT_LT((result.state.bias.accel - truth.bias.accel).norm(), 1e-5);
}

TEST_F(PoseInertialTest, WithoutObservationsTheImuPredictionIsTheOptimum) {
  imu::NavState ref;
  ref.R_w_b = trajectory_.R_w_b(kTi);
  ref.p_w = trajectory_.p_w(kTi);
  ref.v_w = trajectory_.v_w(kTi);
  const imu::NavState predicted = preintegrated_->Predict(ref, kGravityW, TrueBias());
  const PoseInertialResult result = Run(Perturbed(TrueState(kTj), 3), {});
  EXPECT_TRUE(result.converged);
  EXPECT_EQ(result.num_inliers, 0);
  EXPECT_LT((result.state.T_w_b.translation() - predicted.p_w).norm(), 1e-8);
  EXPECT_LT((result.state.T_w_b.so3().Inverse() * predicted.R_w_b).Angle(), 1e-8);
  EXPECT_LT((result.state.v_w - predicted.v_w).norm(), 1e-8);
}

TEST_F(PoseInertialTest, FewObservationsStillConstrainThePose) {
  const InertialState truth = TrueState(kTj);
  double pose_only_error = 0.0, inertial_error = 0.0;
  constexpr int kTrials = 10;
  for (int trial = 0; trial < kTrials; ++trial) {
    const std::vector<PoseObservation> observations = Observations(5, 1.0, 100 + trial);
    const InertialState initial = Perturbed(truth, 200 + trial);
    const PoseOnlyResult pose_only =
        OptimizePose(camera_, T_b_c_, initial.T_w_b, observations, PoseOnlyOptions{});
    const PoseInertialResult inertial = Run(initial, observations);
    EXPECT_TRUE(inertial.converged);
    pose_only_error += TranslationError(pose_only.T_w_b, truth.T_w_b) / kTrials;
    inertial_error += TranslationError(inertial.state.T_w_b, truth.T_w_b) / kTrials;
  }
  RecordProperty("pose_only_error_m", std::to_string(pose_only_error));
  RecordProperty("inertial_error_m", std::to_string(inertial_error));
  EXPECT_LT(inertial_error, 1e-3);
  EXPECT_LT(inertial_error, 0.1 * pose_only_error);

  // Two observations: pose-only gives up (6 dof need 3 points), the IMU does not.
  const std::vector<PoseObservation> two = Observations(2, 1.0, 7);
  const InertialState initial = Perturbed(truth, 8);
  const PoseOnlyResult pose_only = OptimizePose(camera_, T_b_c_, initial.T_w_b, two, {});
  EXPECT_FALSE(pose_only.converged);
  const PoseInertialResult inertial = Run(initial, two);
  EXPECT_TRUE(inertial.converged);
  EXPECT_LT(TranslationError(inertial.state.T_w_b, truth.T_w_b), 1e-3);
}

// The reference's velocity is 1 m/s off, so the IMU predicts the frame 5 cm from where its
// exact observations put it: visual_noise_px decides which of the two wins. 50 ms of IMU
// place the frame to ~4 um (sigma_a t^1.5 / sqrt(3)); 20 points 3-10 m away, to ~5 mm per
// pixel of noise: the observations win only when trusted to ~1e-4 px.
TEST_F(PoseInertialTest, VisualNoiseWeighsTheObservationsAgainstTheImu) {
  const InertialState truth = TrueState(kTj);
  InertialState reference = TrueState(kTi);
  reference.v_w += Eigen::Vector3d(1.0, 0.0, 0.0);
  const std::vector<PoseObservation> observations = Observations(20, 0.0, 11);
  const auto error_with = [&](double noise_px) {
    PoseInertialOptions options;
    options.visual_noise_px = noise_px;
    const PoseInertialResult result = OptimizePoseInertial(
        camera_, T_b_c_, kGravityW, reference, preintegrated_, truth, observations, options);
    EXPECT_TRUE(result.converged);
    return TranslationError(result.state.T_w_b, truth.T_w_b);
  };
  const double trusted = error_with(1e-5), balanced = error_with(1e-3), doubted = error_with(1.0);
  RecordProperty("errors_m", std::to_string(trusted) + " " + std::to_string(balanced) + " " +
                                 std::to_string(doubted));
  EXPECT_LT(trusted, 1e-3);
  EXPECT_LT(trusted, balanced);
  EXPECT_LT(balanced, doubted);
  EXPECT_GT(doubted, 0.04);  // the IMU prediction: 1 m/s x 0.05 s
}

TEST_F(PoseInertialTest, FlagsAnOutlier) {
  const InertialState truth = TrueState(kTj);
  std::vector<PoseObservation> observations = Observations(60, 0.5, 11);
  // A gross mismatch near the equator (where sigma ~ 1: 60 px stay 60 sigma-weighted px).
  int outlier = -1;
  for (std::size_t k = 0; k < observations.size(); ++k) {
    if (std::abs(observations[k].obs.uv.y() - 320.0) < 100.0) {
      outlier = static_cast<int>(k);
      break;
    }
  }
  ASSERT_GE(outlier, 0);
  ErpObservation& obs = observations[outlier].obs;
  obs.uv.x() = camera_.WrapU(obs.uv.x() + 60.0);
  obs.bearing_c = camera_.Unproject(obs.uv);
  const PoseInertialResult result = Run(Perturbed(truth, 12), observations);
  EXPECT_TRUE(result.converged);
  EXPECT_FALSE(result.inlier[outlier]);
  EXPECT_GE(result.num_inliers, 55);
  EXPECT_LT(TranslationError(result.state.T_w_b, truth.T_w_b), 1e-3);
  EXPECT_LT((result.state.v_w - truth.v_w).norm(), 0.01);
}

TEST_F(PoseInertialTest, IsDeterministic) {
  const std::vector<PoseObservation> observations = Observations(40, 1.0, 21);
  const InertialState initial = Perturbed(TrueState(kTj), 22);
  const PoseInertialResult a = Run(initial, observations);
  const PoseInertialResult b = Run(initial, observations);
  EXPECT_EQ(a.state.T_w_b.translation(), b.state.T_w_b.translation());
  EXPECT_EQ(a.state.T_w_b.quaternion().coeffs(), b.state.T_w_b.quaternion().coeffs());
  EXPECT_EQ(a.state.v_w, b.state.v_w);
  EXPECT_EQ(a.inlier, b.inlier);
}

}  // namespace
}  // namespace panoair::optimize
