#include "imu/strapdown.h"

#include <stdexcept>

namespace panoair::imu {

StrapdownIntegrator::StrapdownIntegrator(const NavState& initial, const Eigen::Vector3d& gravity_w,
                                         const Eigen::Vector3d& bias_gyro,
                                         const Eigen::Vector3d& bias_accel)
    : state_(initial), gravity_w_(gravity_w), bias_gyro_(bias_gyro), bias_accel_(bias_accel) {}

void StrapdownIntegrator::Add(const ImuSample& sample) {
  if (!has_last_) {
    // Without a previous sample, hold the first one from the initial state's time on.
    last_ = sample;
    last_.t_ns = state_.t_ns;
    has_last_ = true;
    if (sample.t_ns == state_.t_ns) return;
  }
  if (sample.t_ns <= last_.t_ns) {
    throw std::invalid_argument("StrapdownIntegrator: IMU timestamps must increase");
  }
  const double dt = core::NsToSeconds(sample.t_ns - last_.t_ns);
  const Eigen::Vector3d omega_b = 0.5 * (last_.gyro_b + sample.gyro_b) - bias_gyro_;
  const Eigen::Vector3d a0_w = state_.R_w_b * (last_.accel_b - bias_accel_) + gravity_w_;
  const core::SO3 R_next = state_.R_w_b * core::SO3::Exp(omega_b * dt);
  const Eigen::Vector3d a1_w = R_next * (sample.accel_b - bias_accel_) + gravity_w_;
  const Eigen::Vector3d a_mean_w = 0.5 * (a0_w + a1_w);
  state_.p_w += state_.v_w * dt + 0.5 * a_mean_w * dt * dt;
  state_.v_w += a_mean_w * dt;
  state_.R_w_b = R_next;
  state_.t_ns = sample.t_ns;
  last_ = sample;
}

}  // namespace panoair::imu
