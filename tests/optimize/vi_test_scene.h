#pragma once

// Visual-inertial test scenes: a smooth closed-form body trajectory, the noise-free IMU it
// produces (with constant biases), preintegrations between keyframes, and ba_test_scene's maps
// with the keyframes' inertial state (velocity, bias, preintegration chain) filled in.

#include <Eigen/Core>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "ba_test_scene.h"
#include "core/so3.h"
#include "core/time.h"
#include "imu/bias.h"
#include "imu/measurement.h"
#include "imu/noise_model.h"
#include "imu/preintegrate_samples.h"
#include "imu/preintegration.h"
#include "imu/strapdown.h"
#include "optimize/pose_inertial.h"

namespace panoair::optimize::testing {

inline const Eigen::Vector3d kGravityW(0.0, 0.0, -9.81);

/// Forward along x at `speed` m/s, weaving in y and bobbing in z, while the body yaws steadily
/// and rolls and pitches: R_w_b = Exp(phi(t)), so omega_b = Jr(phi) dphi/dt (Forster et al.
/// 2017, the right Jacobian's definition).
struct ViTrajectory {
  double speed = 2.0;

  Eigen::Vector3d Phi(double t) const {
    return Eigen::Vector3d(0.3 * std::sin(0.9 * t), 0.2 * std::sin(1.3 * t + 0.5), 0.4 * t);
  }
  Eigen::Vector3d PhiDot(double t) const {
    return Eigen::Vector3d(0.27 * std::cos(0.9 * t), 0.26 * std::cos(1.3 * t + 0.5), 0.4);
  }
  core::SO3 R_w_b(double t) const { return core::SO3::Exp(Phi(t)); }
  Eigen::Vector3d omega_b(double t) const { return core::SO3::RightJacobian(Phi(t)) * PhiDot(t); }
  Eigen::Vector3d p_w(double t) const {
    return Eigen::Vector3d(speed * t, 0.5 * std::sin(1.1 * t), 0.3 * std::cos(0.7 * t));
  }
  Eigen::Vector3d v_w(double t) const {
    return Eigen::Vector3d(speed, 0.55 * std::cos(1.1 * t), -0.21 * std::sin(0.7 * t));
  }
  Eigen::Vector3d a_w(double t) const {
    return Eigen::Vector3d(0.0, -0.605 * std::sin(1.1 * t), -0.147 * std::cos(0.7 * t));
  }
  core::SE3 T_w_b(double t) const { return core::SE3(R_w_b(t), p_w(t)); }

  imu::NavState State(double t) const {
    imu::NavState s;
    s.t_ns = core::SecondsToNs(t);
    s.R_w_b = R_w_b(t);
    s.p_w = p_w(t);
    s.v_w = v_w(t);
    return s;
  }

  /// Noise-free readings every period_ns from begin_s until one at or past end_s, biases added
  /// (sequence-format.md: a reading is the truth plus the bias).
  std::vector<imu::ImuSample> Sample(double begin_s, double end_s, core::TimestampNs period_ns,
                                     const imu::ImuBias& bias) const {
    std::vector<imu::ImuSample> samples;
    const core::TimestampNs begin_ns = core::SecondsToNs(begin_s);
    const core::TimestampNs end_ns = core::SecondsToNs(end_s);
    for (core::TimestampNs t_ns = begin_ns;; t_ns += period_ns) {
      const double t = core::NsToSeconds(t_ns);
      imu::ImuSample s;
      s.t_ns = t_ns;
      s.gyro_b = omega_b(t) + bias.gyro;
      s.accel_b = R_w_b(t).Inverse() * (a_w(t) - kGravityW) + bias.accel;
      samples.push_back(s);
      if (t_ns >= end_ns) break;
    }
    return samples;
  }
};

/// The preintegration of [t_i, t_j] from 1 kHz noise-free samples with `true_bias`,
/// linearised at `linearization_bias`; covariance from the default (Insta360 X3) noise model.
inline std::shared_ptr<const imu::Preintegrated> Preintegrate(
    const ViTrajectory& trajectory, double t_i, double t_j, const imu::ImuBias& true_bias,
    const imu::ImuBias& linearization_bias, const imu::NoiseParams& noise = {}) {
  const std::vector<imu::ImuSample> samples = trajectory.Sample(t_i, t_j, 1000000, true_bias);
  return std::make_shared<const imu::Preintegrated>(imu::PreintegrateBetween(
      samples, core::SecondsToNs(t_i), core::SecondsToNs(t_j), linearization_bias, noise));
}

inline imu::ImuBias TrueBias() {
  imu::ImuBias b;
  b.gyro = Eigen::Vector3d(0.004, -0.003, 0.002);
  b.accel = Eigen::Vector3d(0.05, -0.04, 0.03);
  return b;
}

/// The trajectory's true state at time t, with the biases of TrueBias.
inline InertialState TrueInertialState(const ViTrajectory& trajectory, double t) {
  InertialState s;
  s.T_w_b = trajectory.T_w_b(t);
  s.v_w = trajectory.v_w(t);
  s.bias = TrueBias();
  return s;
}

struct ViScene {
  Scene scene;
  ViTrajectory trajectory;
  std::vector<map::KeyframeId> ids;  ///< in time order
  std::vector<double> t;             ///< keyframe times, s
  std::map<map::KeyframeId, Eigen::Vector3d> v_w_true;
  imu::ImuBias bias_true;
};

/// `n` keyframes dt_s apart along ViTrajectory, landmarks filling the box around the path
/// (none within 1 m of it), and the inertial chain: each keyframe's velocity and bias at the
/// truth, from_previous preintegrated from noise-free IMU with the true biases, linearised at
/// zero bias (so the first-order bias correction is exercised).
inline ViScene MakeViScene(const camera::Equirectangular& camera, const core::SE3& T_b_c, int n,
                           double dt_s, int num_points, const SceneOptions& options) {
  ViScene vi;
  vi.bias_true = TrueBias();
  std::mt19937_64 rng(options.seed * 104729 + 3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<core::SE3> poses;
  for (int k = 0; k < n; ++k) {
    vi.t.push_back(0.5 + k * dt_s);
    poses.push_back(vi.trajectory.T_w_b(vi.t.back()));
  }
  const double length = vi.trajectory.p_w(vi.t.back()).x();
  std::vector<Eigen::Vector3d> points;
  while (static_cast<int>(points.size()) < num_points) {
    const Eigen::Vector3d p(-4.0 + (length + 8.0) * unit(rng), -5.0 + 10.0 * unit(rng),
                            -5.0 + 10.0 * unit(rng));
    const bool near_path = std::any_of(poses.begin(), poses.end(), [&](const core::SE3& T) {
      return (T.translation() - p).norm() < 1.0;
    });
    if (!near_path) points.push_back(p);
  }
  vi.scene = MakeScene(camera, T_b_c, poses, points, options);
  for (const auto& [id, kf] : vi.scene.map->keyframes()) vi.ids.push_back(id);
  for (int k = 0; k < n; ++k) {
    map::Keyframe* kf = vi.scene.map->mutable_keyframe(vi.ids[k]);
    kf->t_ns = core::SecondsToNs(vi.t[k]);
    map::KeyframeInertial inertial;
    inertial.v_w = vi.trajectory.v_w(vi.t[k]);
    inertial.bias = vi.bias_true;
    if (k > 0) {
      inertial.previous = vi.ids[k - 1];
      inertial.from_previous = Preintegrate(vi.trajectory, vi.t[k - 1], vi.t[k], vi.bias_true, {});
    }
    if (k + 1 < n) inertial.next = vi.ids[k + 1];
    kf->inertial = inertial;
    vi.v_w_true[vi.ids[k]] = inertial.v_w;
  }
  return vi;
}

}  // namespace panoair::optimize::testing
