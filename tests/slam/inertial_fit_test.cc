// FitInertialTrajectory on a closed-form flight with the spec's IMU noise: the true poses fit
// at scale 1 with the true biases, a trajectory 2 % too large fits at 1 / 1.02, camera-centred
// poses fit as the body's once the lever arm is given, and bad input is refused.
#include "slam/inertial_fit.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include "optimize/imu_trajectory_util.h"

namespace panoair::slam {
namespace {

using optimize::testing::ImuSynthesis;
using optimize::testing::SynthesizeImu;
using optimize::testing::UavTrajectory;

struct Flight {
  std::vector<imu::ImuSample> samples;
  std::vector<io::StampedPose> poses;  // body in world, every 0.25 s
  ImuSynthesis imu;
};

Flight MakeFlight() {
  Flight f;
  f.imu.bias.accel = Eigen::Vector3d(0.03, -0.02, 0.04);
  f.imu.bias.gyro = Eigen::Vector3d(0.002, -0.001, 0.003);
  const UavTrajectory trajectory;
  f.samples = SynthesizeImu(trajectory, 10.5, f.imu);
  for (int k = 1; k <= 40; ++k) {
    const double t = 0.25 * k;
    f.poses.push_back({core::SecondsToNs(t), core::SE3(trajectory.R_w_b(t), trajectory.p_w(t))});
  }
  return f;
}

// The poses are exact: their stated noise is small in position and rotation alike (the gyro
// bias comes from the rotations; since the positions' noise is modelled as per-pose offsets
// they no longer over-inform it, and the solver's 1e-3 rad default left 6.2e-4 rad/s of error).
InertialFitOptions ExactPoses() {
  InertialFitOptions options;
  options.solver.visual_position_sigma_m = 1e-3;
  options.solver.visual_rotation_sigma_rad = 1e-5;
  return options;
}

TEST(InertialFit, TruePosesFitAtScaleOneWithTheTrueBiases) {
  const Flight f = MakeFlight();
  const optimize::InertialInitResult r =
      FitInertialTrajectory(f.poses, f.samples, f.imu.noise, ExactPoses());
  ASSERT_TRUE(r.success) << optimize::ToString(r.status);
  EXPECT_NEAR(r.scale, 1.0, std::max(3 * r.scale_sigma, 1e-4));
  EXPECT_LT(r.scale_sigma, 0.005);
  EXPECT_LT((r.bias.accel - f.imu.bias.accel).norm(), 0.01);
  EXPECT_LT((r.bias.gyro - f.imu.bias.gyro).norm(), 5e-4);
  EXPECT_EQ(r.velocities.size(), f.poses.size());
}

TEST(InertialFit, ATrajectoryTooLargeFitsAtTheInverseScale) {
  const Flight f = MakeFlight();
  std::vector<io::StampedPose> large = f.poses;
  for (io::StampedPose& p : large) {
    p.T_w_b = core::SE3(p.T_w_b.so3(), 1.02 * p.T_w_b.translation());
  }
  const optimize::InertialInitResult truth =
      FitInertialTrajectory(f.poses, f.samples, f.imu.noise, ExactPoses());
  const optimize::InertialInitResult r =
      FitInertialTrajectory(large, f.samples, f.imu.noise, ExactPoses());
  ASSERT_TRUE(r.success);
  EXPECT_NEAR(r.scale, 1.0 / 1.02, 3 * r.scale_sigma);
  EXPECT_NEAR(r.scale * 1.02, truth.scale, 2e-3);  // the fit sees the size, not the frame
}

TEST(InertialFit, CameraCentredPosesFitOnceTheLeverArmIsGiven) {
  const Flight f = MakeFlight();
  const Eigen::Vector3d t_b_c(0.3, -0.2, 0.25);
  std::vector<io::StampedPose> camera = f.poses;
  for (io::StampedPose& p : camera) {
    p.T_w_b = core::SE3(p.T_w_b.so3(), p.T_w_b.translation() + p.T_w_b.so3() * t_b_c);
  }
  InertialFitOptions options = ExactPoses();
  const optimize::InertialInitResult ignored =
      FitInertialTrajectory(camera, f.samples, f.imu.noise, options);
  options.t_b_c = t_b_c;
  const optimize::InertialInitResult r =
      FitInertialTrajectory(camera, f.samples, f.imu.noise, options);
  ASSERT_TRUE(r.success);
  EXPECT_NEAR(r.scale, 1.0, std::max(3 * r.scale_sigma, 1e-4));
  EXPECT_LT(r.normalized_cost, ignored.normalized_cost);
}

TEST(InertialFit, RefusesTooFewUnorderedOrUncoveredPoses) {
  const Flight f = MakeFlight();
  const std::vector<io::StampedPose> two(f.poses.begin(), f.poses.begin() + 2);
  EXPECT_THROW(FitInertialTrajectory(two, f.samples, f.imu.noise), std::invalid_argument);
  std::vector<io::StampedPose> unordered = f.poses;
  std::swap(unordered[3], unordered[4]);
  EXPECT_THROW(FitInertialTrajectory(unordered, f.samples, f.imu.noise), std::invalid_argument);
  std::vector<io::StampedPose> late = f.poses;
  late.push_back({core::SecondsToNs(11.0), late.back().T_w_b});
  EXPECT_THROW(FitInertialTrajectory(late, f.samples, f.imu.noise), std::invalid_argument);
}

}  // namespace
}  // namespace panoair::slam
