#include "optimize/inertial_init.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <string>

#include "map/map.h"
#include "optimize/imu_trajectory_util.h"
#include "optimize/inertial_init_lever_arm.h"

namespace panoair::optimize {
namespace {

using testing::ImuSynthesis;
using testing::InitScene;
using testing::MakeInitScene;
using testing::UavTrajectory;
using testing::VisualWorld;

constexpr double kDeg = M_PI / 180.0;

// The biases of the tests: of the size the simulator draws for the X3 (sigma 0.002 rad/s and
// 0.05 m/s^2 per axis).
imu::ImuBias TrueBias() {
  imu::ImuBias b;
  b.gyro = Eigen::Vector3d(0.002, -0.0015, 0.003);
  b.accel = Eigen::Vector3d(0.04, -0.05, 0.03);
  return b;
}

struct Errors {
  double scale = 0.0;        // relative
  double gravity_rad = 0.0;  // angle between the estimated and the true gravity direction
  double velocity = 0.0;     // max over keyframes, m/s
  double gyro_bias = 0.0;    // rad/s
  double accel_bias = 0.0;   // m/s^2
};

Errors Evaluate(const InertialInitResult& r, const InitScene& scene, const VisualWorld& visual,
                const imu::ImuBias& bias) {
  Errors e;
  e.scale = std::abs(r.scale * visual.scale - 1.0);
  const Eigen::Vector3d g_est = r.R_wg * Eigen::Vector3d(0, 0, -1);
  e.gravity_rad = std::acos(std::clamp(g_est.dot(visual.GravityDirection()), -1.0, 1.0));
  // N = R_wg^T V and V = R_v_w W (up to scale and offset): the true velocity in N.
  const core::SO3 R_n_w = r.R_wg.Inverse() * visual.R_v_w;
  for (std::size_t i = 0; i < scene.v_w.size() && i < r.velocities.size(); ++i) {
    e.velocity = std::max(e.velocity, (r.velocities[i] - R_n_w * scene.v_w[i]).norm());
  }
  e.gyro_bias = (r.bias.gyro - bias.gyro).norm();
  e.accel_bias = (r.bias.accel - bias.accel).norm();
  return e;
}

std::string Describe(const InertialInitResult& r, const Errors& e) {
  std::ostringstream out;
  out << ToString(r.status) << ": scale err " << e.scale << ", gravity err " << e.gravity_rad / kDeg
      << " deg, vel err " << e.velocity << " m/s, bg err " << e.gyro_bias << ", ba err "
      << e.accel_bias << ", scale sigma " << r.scale_sigma << ", gravity sigma "
      << r.gravity_sigma_rad / kDeg << " deg, excitation " << r.acceleration_excitation
      << ", normalized cost " << r.normalized_cost << ", iterations " << r.iterations
      << ", linear scale " << r.linear_scale << ", |g| linear " << r.linear_gravity_norm
      << ", time " << r.solve_time_s * 1e3 << " ms";
  return out.str();
}

TEST(InertialInit, NoiseFreeRecoversScaleGravityVelocitiesAndGyroBias) {
  ImuSynthesis imu;
  imu.add_noise = false;
  imu.bias = TrueBias();
  const VisualWorld visual;
  const InitScene scene = MakeInitScene(UavTrajectory{}, 3.0, 0.15, imu, visual);
  InertialInitOptions options;  // the poses are exact: say so
  options.visual_position_sigma_m = 0.0;
  options.visual_rotation_sigma_rad = 0.0;
  const InertialInitResult r = InitializeInertial(scene.keyframes, options);
  const Errors e = Evaluate(r, scene, visual, imu.bias);
  SCOPED_TRACE(Describe(r, e));
  ASSERT_TRUE(r.success);
  EXPECT_LT(e.scale, 1e-4);
  EXPECT_LT(e.gravity_rad, 0.01 * kDeg);
  EXPECT_LT(e.velocity, 1e-3);
  EXPECT_LT(e.gyro_bias, 1e-5);
  ASSERT_EQ(r.velocities.size(), scene.keyframes.size());
}

// Five noise seeds with the spec's densities and non-zero biases, 3 s, keyframes every 0.2 s,
// default options (visual poses exact here, modelled at 2 mm / 0.06 deg).
TEST(InertialInit, NoisyImuRecoversScaleWithinTwoPercentAndGravityWithinHalfADegree) {
  const VisualWorld visual;
  Errors worst;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    ImuSynthesis imu;
    imu.bias = TrueBias();
    imu.seed = seed;
    const InitScene scene = MakeInitScene(UavTrajectory{}, 3.0, 0.2, imu, visual);
    const InertialInitResult r = InitializeInertial(scene.keyframes);
    const Errors e = Evaluate(r, scene, visual, imu.bias);
    SCOPED_TRACE("seed " + std::to_string(seed) + ": " + Describe(r, e));
    ASSERT_TRUE(r.success);
    EXPECT_LT(e.scale, 0.02);
    EXPECT_LT(e.gravity_rad, 0.5 * kDeg);
    EXPECT_LT(e.velocity, 0.05);
    EXPECT_LT(e.gyro_bias, 5e-4);
    worst.scale = std::max(worst.scale, e.scale);
    worst.gravity_rad = std::max(worst.gravity_rad, e.gravity_rad);
    worst.velocity = std::max(worst.velocity, e.velocity);
    worst.gyro_bias = std::max(worst.gyro_bias, e.gyro_bias);
  }
  RecordProperty("worst_scale_error", std::to_string(worst.scale));
  RecordProperty("worst_gravity_error_deg", std::to_string(worst.gravity_rad / kDeg));
  RecordProperty("worst_velocity_error", std::to_string(worst.velocity));
  RecordProperty("worst_gyro_bias_error", std::to_string(worst.gyro_bias));
}

// Any visual scale, large or small, and another visual world orientation.
TEST(InertialInit, RecoversLargeAndSmallVisualScales) {
  for (double scale : {0.05, 12.0}) {
    ImuSynthesis imu;
    imu.bias = TrueBias();
    VisualWorld visual;
    visual.scale = scale;
    visual.R_v_w = core::SO3::Exp(Eigen::Vector3d(-2.0, 0.3, 0.1));
    const InitScene scene = MakeInitScene(UavTrajectory{}, 2.5, 0.25, imu, visual);
    const InertialInitResult r = InitializeInertial(scene.keyframes);
    const Errors e = Evaluate(r, scene, visual, imu.bias);
    SCOPED_TRACE("visual scale " + std::to_string(scale) + ": " + Describe(r, e));
    ASSERT_TRUE(r.success);
    EXPECT_LT(e.scale, 0.02);
    EXPECT_LT(e.gravity_rad, 0.5 * kDeg);
  }
}

// Visual keyframe poses with noise (position sigma in metres, 0.05 deg in rotation), modelled
// in the options at their true level: a result either claims success and is accurate to
// within a few of its own scale sigmas, or reports poor conditioning. Millimetre noise must
// still initialise within the 2 % / 0.5 deg bounds.
TEST(InertialInit, NoisyVisualPosesAreEitherAccurateOrFlagged) {
  const VisualWorld visual;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  const auto gaussian = [&]() { return Eigen::Vector3d(normal(rng), normal(rng), normal(rng)); };
  for (double sigma_p : {0.0005, 0.002, 0.005, 0.01, 0.03}) {
    ImuSynthesis imu;
    imu.bias = TrueBias();
    InitScene scene = MakeInitScene(UavTrajectory{}, 3.0, 0.2, imu, visual);
    const double sigma_r = 0.05 * kDeg;
    for (InertialInitKeyframe& kf : scene.keyframes) {
      kf.T_w_b = core::SE3(kf.T_w_b.so3() * core::SO3::Exp(sigma_r * gaussian()),
                           kf.T_w_b.translation() + visual.scale * sigma_p * gaussian());
    }
    InertialInitOptions options;
    options.visual_position_sigma_m = sigma_p;
    options.visual_rotation_sigma_rad = sigma_r;
    const InertialInitResult r = InitializeInertial(scene.keyframes, options);
    const Errors e = Evaluate(r, scene, visual, imu.bias);
    SCOPED_TRACE("visual sigma " + std::to_string(sigma_p) + " m: " + Describe(r, e));
    if (sigma_p <= 0.002) {
      ASSERT_TRUE(r.success);
      EXPECT_LT(e.scale, 0.02);
      EXPECT_LT(e.gravity_rad, 0.5 * kDeg);
    }
    if (r.success) {
      EXPECT_LT(e.scale, 4.0 * r.scale_sigma + 0.005);
      EXPECT_LT(e.gravity_rad, 4.0 * r.gravity_sigma_rad + 0.1 * kDeg);
    } else {
      EXPECT_EQ(r.status, InertialInitStatus::kPoorlyConditioned);
    }
  }
}

// The keyframe positions' noise as offsets with a prior (model_position_offsets): over noise
// seeds the scale errors spread as the stated scale sigma says, and keyframes twice as dense
// give a smaller sigma, as more measurements of the same motion must. The added covariance per
// interval (the other model) ignores that neighbouring intervals share a keyframe's noise:
// its sigma grows instead when the keyframes are denser.
TEST(InertialInit, PositionOffsetsStateAnHonestScaleSigmaThatShrinksWithDenserKeyframes) {
  const VisualWorld visual;
  constexpr double kSigmaP = 0.01;
  constexpr int kSeeds = 12;
  double median_sigma[2][2];  // [offsets][period]
  const double periods[2] = {0.2, 0.1};
  for (int offsets = 0; offsets < 2; ++offsets) {
    for (int p = 0; p < 2; ++p) {
      std::vector<double> sigmas;
      double sum_z2 = 0.0;
      for (int seed = 0; seed < kSeeds; ++seed) {
        std::mt19937_64 rng(100 + seed);
        std::normal_distribution<double> normal;
        ImuSynthesis imu;
        imu.bias = TrueBias();
        imu.seed = 1 + seed;
        InitScene scene = MakeInitScene(UavTrajectory{}, 3.0, periods[p], imu, visual);
        for (InertialInitKeyframe& kf : scene.keyframes) {
          const Eigen::Vector3d noise(normal(rng), normal(rng), normal(rng));
          kf.T_w_b =
              core::SE3(kf.T_w_b.so3(), kf.T_w_b.translation() + visual.scale * kSigmaP * noise);
        }
        InertialInitOptions options;
        options.visual_position_sigma_m = kSigmaP;
        options.model_position_offsets = offsets == 1;
        options.max_scale_sigma = 1.0;  // judge the sigma, not the gate
        const InertialInitResult r = InitializeInertial(scene.keyframes, options);
        SCOPED_TRACE("offsets " + std::to_string(offsets) + ", period " +
                     std::to_string(periods[p]) + ", seed " + std::to_string(seed) + ": " +
                     Describe(r, Evaluate(r, scene, visual, imu.bias)));
        ASSERT_TRUE(r.success);
        const double z = std::log(r.scale * visual.scale) / r.scale_sigma;
        sum_z2 += z * z;
        sigmas.push_back(r.scale_sigma);
      }
      std::nth_element(sigmas.begin(), sigmas.begin() + kSeeds / 2, sigmas.end());
      median_sigma[offsets][p] = sigmas[kSeeds / 2];
      if (offsets == 1) {
        // rms of error / sigma near 1: 12 seeds leave a chi-square spread of about +-40 %.
        const double rms_z = std::sqrt(sum_z2 / kSeeds);
        EXPECT_GT(rms_z, 0.4) << "period " << periods[p];
        EXPECT_LT(rms_z, 1.8) << "period " << periods[p];
      }
    }
  }
  EXPECT_LT(median_sigma[1][1], 0.9 * median_sigma[1][0]);
  EXPECT_GT(median_sigma[0][1], median_sigma[0][0]);
}

// A monocular map's keyframes are camera centres; the IMU sits t_b_c away in the body. Solved
// as if they were the IMU's, the turning lever arm biases the scale; the fixed point of
// InitializeInertialWithLeverArm (positions moved by the lever arm at the last pass's scale)
// removes the bias.
TEST(InertialInit, LeverArmPassesRemoveTheCameraOffsetsBias) {
  const Eigen::Vector3d t_b_c(0.06, 0.02, -0.30);  // m, camera centre in the body
  VisualWorld visual;
  visual.scale = 0.05;
  ImuSynthesis imu;
  imu.bias = TrueBias();
  InitScene scene = MakeInitScene(UavTrajectory{}, 3.0, 0.2, imu, visual);
  for (InertialInitKeyframe& kf : scene.keyframes) {
    kf.T_w_b =
        core::SE3(kf.T_w_b.so3(), kf.T_w_b.translation() + visual.scale * (kf.T_w_b.so3() * t_b_c));
  }
  InertialInitOptions options;
  const InertialInitResult plain = InitializeInertial(scene.keyframes, options);
  const InertialInitResult with_arm =
      InitializeInertialWithLeverArm(scene.keyframes, t_b_c, options);
  const Errors e_plain = Evaluate(plain, scene, visual, imu.bias);
  const Errors e_arm = Evaluate(with_arm, scene, visual, imu.bias);
  SCOPED_TRACE("plain: " + Describe(plain, e_plain));
  SCOPED_TRACE("with the lever arm: " + Describe(with_arm, e_arm));
  // Measured: scale 1.3 % -> 0.14 %, gravity 0.85 -> 0.08 deg, accel bias 0.20 -> 0.01 m/s^2.
  ASSERT_TRUE(with_arm.success);
  EXPECT_LT(e_arm.scale, 0.005);
  EXPECT_LT(e_arm.gravity_rad, 0.2 * kDeg);
  EXPECT_LT(e_arm.accel_bias, 0.03);
  // Without the passes the offset shows: the test has something to remove.
  EXPECT_GT(e_plain.gravity_rad, 4.0 * e_arm.gravity_rad);
  EXPECT_GT(plain.normalized_cost, 5.0 * with_arm.normalized_cost);
}

TEST(InertialInit, HoverIsRejectedForLackOfExcitation) {
  ImuSynthesis imu;
  imu.bias = TrueBias();
  const VisualWorld visual;
  const InitScene scene = MakeInitScene(UavTrajectory::Unexcited(0.0), 3.0, 0.2, imu, visual);
  const InertialInitResult r = InitializeInertial(scene.keyframes);
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.status, InertialInitStatus::kInsufficientExcitation) << ToString(r.status);
  EXPECT_LT(r.acceleration_excitation, 0.1);
}

// At constant velocity the scale is unobservable (s u_i absorbs it): with the excitation gate
// off the solver must still not claim success, the conditioning check flags it.
TEST(InertialInit, ConstantVelocityIsFlaggedAsPoorlyConditioned) {
  ImuSynthesis imu;
  imu.bias = TrueBias();
  const VisualWorld visual;
  const InitScene scene = MakeInitScene(UavTrajectory::Unexcited(4.0), 3.0, 0.2, imu, visual);
  InertialInitOptions options;
  options.min_acceleration_excitation = 0.0;
  const InertialInitResult r = InitializeInertial(scene.keyframes, options);
  const Errors e = Evaluate(r, scene, visual, imu.bias);
  SCOPED_TRACE(Describe(r, e));
  EXPECT_FALSE(r.success);
  EXPECT_GT(r.scale_sigma, options.max_scale_sigma);
  // With the gate on it is rejected before solving.
  EXPECT_EQ(InitializeInertial(scene.keyframes).status,
            InertialInitStatus::kInsufficientExcitation);
}

TEST(InertialInit, ShortOrSparseWindowsAreRejected) {
  ImuSynthesis imu;
  imu.bias = TrueBias();
  const VisualWorld visual;
  const InitScene short_scene = MakeInitScene(UavTrajectory{}, 1.5, 0.1, imu, visual);
  EXPECT_EQ(InitializeInertial(short_scene.keyframes).status, InertialInitStatus::kTooShort);
  const InitScene sparse = MakeInitScene(UavTrajectory{}, 3.0, 0.5, imu, visual);
  EXPECT_EQ(InitializeInertial(sparse.keyframes).status, InertialInitStatus::kTooFewKeyframes);
  std::vector<InertialInitKeyframe> broken = short_scene.keyframes;
  broken[3].from_previous.reset();
  EXPECT_THROW(InitializeInertial(broken), std::invalid_argument);
}

TEST(InertialInit, IsDeterministic) {
  ImuSynthesis imu;
  imu.bias = TrueBias();
  const VisualWorld visual;
  const InitScene scene = MakeInitScene(UavTrajectory{}, 3.0, 0.2, imu, visual);
  const InertialInitResult a = InitializeInertial(scene.keyframes);
  const InertialInitResult b = InitializeInertial(scene.keyframes);
  EXPECT_EQ(a.scale, b.scale);
  EXPECT_EQ(a.R_wg.quaternion().coeffs(), b.R_wg.quaternion().coeffs());
  EXPECT_EQ(a.bias.gyro, b.bias.gyro);
  EXPECT_EQ(a.final_cost, b.final_cost);
  ASSERT_EQ(a.velocities.size(), b.velocities.size());
  for (std::size_t i = 0; i < a.velocities.size(); ++i) EXPECT_EQ(a.velocities[i], b.velocities[i]);
}

// The refinement after VI BA: the map is gravity-aligned and metric but off by 3 % of scale
// and 1 degree of tilt, the velocities roughly right; RefineInertial finds the correction.
TEST(InertialInit, RefinementCorrectsAResidualScaleAndTilt) {
  ImuSynthesis imu;
  imu.bias = TrueBias();
  VisualWorld off;  // the "initialised" world: metric up to 3 %, tilted by 1 degree
  off.scale = 1.03;
  off.R_v_w = core::SO3::Exp(Eigen::Vector3d(0.0, 0.0, 0.8)) *
              core::SO3::Exp(Eigen::Vector3d(1.0 * kDeg, 0.0, 0.0));
  off.t_v_w.setZero();
  InitScene scene = MakeInitScene(UavTrajectory{}, 4.0, 0.2, imu, off);
  for (std::size_t i = 0; i < scene.keyframes.size(); ++i) {
    scene.keyframes[i].v_w = off.R_v_w * scene.v_w[i] + Eigen::Vector3d(0.05, -0.03, 0.02);
  }
  InertialInitOptions options;
  options.prior_gyro_bias_information = 1.0;  // ORB-SLAM3's first refinement
  options.prior_accel_bias_information = 1e5;
  options.visual_position_sigma_m = 0.0;  // exact poses
  options.visual_rotation_sigma_rad = 0.0;
  imu::ImuBias start;
  start.gyro = imu.bias.gyro + Eigen::Vector3d(3e-4, -2e-4, 1e-4);
  const InertialInitResult r = RefineInertial(scene.keyframes, start, options);
  const Errors e = Evaluate(r, scene, off, imu.bias);
  SCOPED_TRACE(Describe(r, e));
  ASSERT_TRUE(r.success);
  EXPECT_LT(e.scale, 0.01);
  EXPECT_LT(e.gravity_rad, 0.25 * kDeg);
  EXPECT_LT(e.velocity, 0.05);
  EXPECT_GT(r.initial_cost, r.final_cost);
}

// The whole path through the map: keyframes with an inertial chain, collected, initialised and
// applied with Map::ApplyScaledRotation; the poses end metric and gravity-aligned.
TEST(InertialInit, AppliedToAMapGivesAMetricGravityAlignedMap) {
  ImuSynthesis imu;
  imu.bias = TrueBias();
  const VisualWorld visual;
  const InitScene scene = MakeInitScene(UavTrajectory{}, 3.0, 0.2, imu, visual);
  map::Map map;
  map::KeyframeId previous = map::kNoId;
  for (const InertialInitKeyframe& k : scene.keyframes) {
    auto kf = std::make_unique<map::Keyframe>();
    kf->t_ns = k.t_ns;
    kf->T_w_b = k.T_w_b;
    kf->inertial.emplace();
    kf->inertial->from_previous = k.from_previous;
    kf->inertial->previous = previous;
    const map::KeyframeId id = map.AddKeyframe(std::move(kf));
    if (previous != map::kNoId) map.mutable_keyframe(previous)->inertial->next = id;
    previous = id;
  }
  const std::vector<InertialInitKeyframe> collected = CollectInertialKeyframes(map);
  ASSERT_EQ(collected.size(), scene.keyframes.size());
  EXPECT_EQ(collected.front().from_previous, nullptr);
  const InertialInitResult r = InitializeInertial(collected);
  ASSERT_TRUE(r.success) << ToString(r.status);
  map.ApplyScaledRotation(r.R_wg.Inverse(), r.scale);
  std::size_t i = 0;
  for (const auto& [id, kf] : map.keyframes()) kf->inertial->v_w = r.velocities[i++];
  map.set_imu_initialized(true);

  // Compared with the truth up to a yaw and an offset, fixed at the first keyframe.
  const core::SE3& first = map.keyframe(map.first_keyframe())->T_w_b;
  const core::SO3 R_n_w = r.R_wg.Inverse() * visual.R_v_w;
  EXPECT_LT(std::abs(R_n_w.Log().head<2>().norm()), 0.5 * kDeg);  // a pure yaw
  i = 0;
  for (const auto& [id, kf] : map.keyframes()) {
    const Eigen::Vector3d expected =
        first.translation() + R_n_w * (scene.T_w_b[i].translation() - scene.T_w_b[0].translation());
    const double path = (scene.T_w_b[i].translation() - scene.T_w_b[0].translation()).norm();
    EXPECT_LT((kf->T_w_b.translation() - expected).norm(), 0.02 * path + 1e-9) << "keyframe " << i;
    // Level: the body's z axis in N against the truth's in W.
    const Eigen::Vector3d up_est = kf->T_w_b.so3().Inverse() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d up_true = scene.T_w_b[i].so3().Inverse() * Eigen::Vector3d::UnitZ();
    EXPECT_LT(std::acos(std::clamp(up_est.dot(up_true), -1.0, 1.0)), 0.5 * kDeg);
    ++i;
  }
}

}  // namespace
}  // namespace panoair::optimize
