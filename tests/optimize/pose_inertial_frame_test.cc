// OptimizePoseInertialFromFrame: the frame-to-frame VI pose optimisation (ORB-SLAM3's
// PoseInertialOptimizationLastFrame) and the prior it hands on.

#include <gtest/gtest.h>

#include <random>

#include "optimize/pose_inertial.h"
#include "pose_observations.h"
#include "vi_test_scene.h"

namespace panoair::optimize {
namespace {

using namespace panoair::optimize::testing;

constexpr double kT0 = 1.0;        // first frame, s
constexpr double kFrameDt = 0.05;  // 20 Hz

class PoseInertialFrameTest : public ::testing::Test {
 protected:
  const camera::Equirectangular camera_{1280, 640};
  const core::SE3 T_b_c_ = TestMount();
  const ViTrajectory trajectory_;

  InertialState TrueState(double t) const { return TrueInertialState(trajectory_, t); }

  // Noise-free IMU with the true biases from t_i to t_j, linearised at zero.
  std::shared_ptr<const imu::Preintegrated> Imu(double t_i, double t_j) const {
    return Preintegrate(trajectory_, t_i, t_j, TrueBias(), {});
  }

  // `count` points 3-10 m around the body at time t, with `noise_px` of pixel noise.
  std::vector<PoseObservation> Observations(double t, int count, double noise_px,
                                            std::uint64_t seed) const {
    return RandomObservations(camera_, trajectory_.T_w_b(t) * T_b_c_, count, noise_px, seed);
  }

  static InertialState Predict(const InertialState& from, const imu::Preintegrated& imu) {
    imu::NavState nav;
    nav.R_w_b = from.T_w_b.so3();
    nav.p_w = from.T_w_b.translation();
    nav.v_w = from.v_w;
    const imu::NavState predicted = imu.Predict(nav, kGravityW, from.bias);
    InertialState s = from;
    s.T_w_b = core::SE3(predicted.R_w_b, predicted.p_w);
    s.v_w = predicted.v_w;
    return s;
  }

  // A prior as loose as a young estimate: 1 cm, 0.1 deg, 0.5 m/s, the biases to 1e-3 / 1e-2.
  static Eigen::Matrix<double, 15, 15> LooseInformation() {
    Eigen::Matrix<double, 15, 1> sigma;
    sigma << Eigen::Vector3d::Constant(0.01), Eigen::Vector3d::Constant(0.1 * kDeg),
        Eigen::Vector3d::Constant(0.5), Eigen::Vector3d::Constant(1e-3),
        Eigen::Vector3d::Constant(1e-2);
    return sigma.cwiseInverse().cwiseAbs2().asDiagonal();
  }
};

TEST_F(PoseInertialFrameTest, RecoversTheTrueStateNoiseFree) {
  const double t1 = kT0 + kFrameDt;
  InertialPrior previous{TrueState(kT0), LooseInformation()};
  const InertialState truth = TrueState(t1);
  InertialState initial = truth;
  initial.T_w_b = core::SE3(truth.T_w_b.so3() * core::SO3::Exp(Eigen::Vector3d(0.02, -0.01, 0.03)),
                            truth.T_w_b.translation() + Eigen::Vector3d(0.05, -0.04, 0.02));
  initial.v_w += Eigen::Vector3d(0.2, -0.1, 0.1);
  const PoseInertialResult result =
      OptimizePoseInertialFromFrame(camera_, T_b_c_, kGravityW, previous, Imu(kT0, t1), initial,
                                    Observations(t1, 80, 0.0, 1), PoseInertialOptions{});
  EXPECT_TRUE(result.converged);
  EXPECT_EQ(result.num_inliers, 80);
  EXPECT_LT(TranslationError(result.state.T_w_b, truth.T_w_b), 1e-4);
  EXPECT_LT(RotationErrorDeg(result.state.T_w_b, truth.T_w_b), 1e-3);
  EXPECT_LT((result.state.v_w - truth.v_w).norm(), 1e-3);
  // The information is symmetric positive definite: the next frame's prior.
  EXPECT_LT((result.information - result.information.transpose()).norm(),
            1e-9 * result.information.norm());
  const Eigen::LLT<Eigen::Matrix<double, 15, 15>> llt(result.information);
  EXPECT_EQ(llt.info(), Eigen::Success);
}

// The property the variant is for: the first frame's velocity is 0.5 m/s off. Against that
// frame held fixed, every later frame's velocity only follows it through the IMU; frame to
// frame, the observations of 20 frames (1 s) bring it back to the truth.
TEST_F(PoseInertialFrameTest, ObservationsCorrectAWrongVelocityFrameToFrame) {
  constexpr int kFrames = 20;
  const Eigen::Vector3d velocity_error(0.5, 0.0, 0.0);
  InertialState first = TrueState(kT0);
  first.v_w += velocity_error;

  InertialPrior previous{first, LooseInformation()};
  double t = kT0;
  for (int k = 1; k <= kFrames; ++k) {
    const double t_next = kT0 + k * kFrameDt;
    const auto imu = Imu(t, t_next);
    const PoseInertialResult result = OptimizePoseInertialFromFrame(
        camera_, T_b_c_, kGravityW, previous, imu, Predict(previous.state, *imu),
        Observations(t_next, 60, 0.5, 100 + k), PoseInertialOptions{});
    ASSERT_TRUE(result.converged) << "frame " << k;
    previous = InertialPrior{result.state, result.information};
    t = t_next;
  }
  const double frame_to_frame = (previous.state.v_w - trajectory_.v_w(t)).norm();

  // The same frames, each against the first frame held fixed (OptimizePoseInertial).
  const double t_last = kT0 + kFrames * kFrameDt;
  const auto imu = Imu(kT0, t_last);
  const PoseInertialResult fixed =
      OptimizePoseInertial(camera_, T_b_c_, kGravityW, first, imu, Predict(first, *imu),
                           Observations(t_last, 60, 0.5, 100 + kFrames), PoseInertialOptions{});
  ASSERT_TRUE(fixed.converged);
  const double against_fixed = (fixed.state.v_w - trajectory_.v_w(t_last)).norm();

  RecordProperty("velocity_error_frame_to_frame_mps", std::to_string(frame_to_frame));
  RecordProperty("velocity_error_against_fixed_mps", std::to_string(against_fixed));
  EXPECT_LT(frame_to_frame, 0.1 * velocity_error.norm());
  EXPECT_GT(against_fixed, 0.8 * velocity_error.norm());
}

// Marginalising the previous frame keeps what its prior knew: with no observations, the
// frame's information is the prior's carried through the IMU, so the velocity is not
// better known than the prior said (to within the IMU's own noise), and not worse.
TEST_F(PoseInertialFrameTest, WithoutObservationsThePriorCarriesOver) {
  const double t1 = kT0 + kFrameDt;
  InertialPrior previous{TrueState(kT0), LooseInformation()};
  const auto imu = Imu(kT0, t1);
  const PoseInertialResult result =
      OptimizePoseInertialFromFrame(camera_, T_b_c_, kGravityW, previous, imu,
                                    Predict(previous.state, *imu), {}, PoseInertialOptions{});
  ASSERT_TRUE(result.converged);
  const Eigen::Matrix<double, 15, 15> covariance = result.information.inverse();
  for (int axis = 0; axis < 3; ++axis) {
    const double sigma_v = std::sqrt(covariance(6 + axis, 6 + axis));
    EXPECT_GT(sigma_v, 0.5) << axis;
    EXPECT_LT(sigma_v, 0.52) << axis;
  }
  // The optimum is the prediction from the prior's state.
  const InertialState predicted = Predict(previous.state, *imu);
  EXPECT_LT((result.state.T_w_b.translation() - predicted.T_w_b.translation()).norm(), 1e-8);
  EXPECT_LT((result.state.v_w - predicted.v_w).norm(), 1e-8);
}

}  // namespace
}  // namespace panoair::optimize
