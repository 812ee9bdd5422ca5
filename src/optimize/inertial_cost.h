#pragma once

#include <ceres/sized_cost_function.h>

#include <Eigen/Core>
#include <memory>

#include "imu/bias.h"
#include "imu/preintegration.h"

namespace panoair::optimize {

/// The whitening matrix W = L^T of a covariance C, with L L^T = C^-1, so that |W r|^2 =
/// r^T C^-1 r. Robust to a near-singular or slightly indefinite C (as ORB-SLAM3's EdgeInertial
/// treats its information matrix, Campos et al. 2021): C is symmetrised and eigen-decomposed,
/// C = V D V^T, each eigenvalue is clamped from below to kMinEigenvalueRatio times the largest
/// (and to kMinEigenvalue), and W = D^-1/2 V^T. A well-conditioned C is inverted exactly.
Eigen::MatrixXd SqrtInformation(const Eigen::MatrixXd& covariance);
inline constexpr double kMinEigenvalueRatio = 1e-12;
inline constexpr double kMinEigenvalue = 1e-30;

/// The preintegrated-IMU residual between keyframes (or frames) i and j (Forster et al., T-RO
/// 2017, Eq. 45; Campos et al., ORB-SLAM3, T-RO 2021, EdgeInertial): the 9-vector
/// imu::InertialResidual [r_R, r_v, r_p] whitened by the preintegration's covariance,
/// r = W r0 with W = SqrtInformation(preintegrated.covariance()), so |r|^2 = r0^T C^-1 r0.
///
/// Parameter blocks: pose_i (7, PoseManifold [p_w, q_w_b xyzw]), v_i (3, m/s, world), bg_i (3,
/// rad/s), ba_i (3, m/s^2), pose_j (7), v_j (3). Only the biases of i enter (the deltas are
/// bias-corrected at b_i to first order, Forster Eq. 44); the bias of j is tied to b_i by a
/// BiasWalkCost. Analytic Jacobians (imu::InertialResidual) in PoseManifold's tangent
/// [dp, dphi] in the first 6 of the 7 ambient columns (the last is 0).
///
/// Gravity g_w in the world frame (z up), (0, 0, -NoiseParams::gravity_magnitude) usually.
/// The first-order bias correction holds while b_i stays near the preintegration's
/// linearisation bias; reintegrating when it does not is the caller's job.
class InertialCost final : public ceres::SizedCostFunction<9, 7, 3, 3, 3, 7, 3> {
 public:
  InertialCost(std::shared_ptr<const imu::Preintegrated> preintegrated, const Eigen::Vector3d& g_w);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  const Eigen::Matrix<double, 9, 9>& sqrt_information() const { return sqrt_information_; }

 private:
  std::shared_ptr<const imu::Preintegrated> preintegrated_;
  Eigen::Vector3d g_w_;
  Eigen::Matrix<double, 9, 9> sqrt_information_;
};

/// InertialCost with the gravity direction as a seventh parameter block: g_w = G u, u a unit
/// 3-vector in the world frame (ceres::SphereManifold<3>), G = `gravity_magnitude`. For the
/// full VI BA after an IMU initialisation, which re-estimates the tilt of the world jointly
/// with the visual map (as VI-DSO optimises gravity and scale jointly with its photometric
/// residuals, von Stumberg et al., ICRA 2018): the inertial-only estimate's tilt error (about
/// 1 deg from centimetres of visual noise over the first 2 s) would otherwise stay frozen in
/// the map while the BA turns it into wrong accelerometer biases and scale.
///
/// Blocks: pose_i, v_i, bg_i, ba_i, pose_j, v_j as InertialCost, then u (3; normalised before
/// use). The Jacobian in u is the ambient one: d r_v / d u = -R_i^T dT dg/du,
/// d r_p / d u = -1/2 R_i^T dT^2 dg/du, dg/du = G (I - n n^T) / |u|, n = u / |u|.
class InertialGravityCost final : public ceres::SizedCostFunction<9, 7, 3, 3, 3, 7, 3, 3> {
 public:
  InertialGravityCost(std::shared_ptr<const imu::Preintegrated> preintegrated,
                      double gravity_magnitude);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  std::shared_ptr<const imu::Preintegrated> preintegrated_;
  double gravity_magnitude_;
  Eigen::Matrix<double, 9, 9> sqrt_information_;
};

/// Bias random walk between i and j (Forster et al. 2017, Eq. 48; ORB-SLAM3 EdgeGyroRW and
/// EdgeAccRW in one): r = W [bg_j - bg_i; ba_j - ba_i], W = SqrtInformation of the 6x6 [bg, ba]
/// covariance (Preintegrated::bias_walk_covariance() of the interval). Blocks: bg_i, ba_i,
/// bg_j, ba_j (3 each).
class BiasWalkCost final : public ceres::SizedCostFunction<6, 3, 3, 3, 3> {
 public:
  explicit BiasWalkCost(const imu::Matrix6d& bias_walk_covariance);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  Eigen::Matrix<double, 6, 6> sqrt_information_;
};

/// Prior on a bias (ORB-SLAM3 EdgePriorGyro / EdgePriorAcc in one): r = [(bg - prior.gyro) /
/// sigma_gyro; (ba - prior.accel) / sigma_accel]. Blocks: bg (3, rad/s), ba (3, m/s^2).
/// Sigmas are > 0, in the blocks' units.
class BiasPriorCost final : public ceres::SizedCostFunction<6, 3, 3> {
 public:
  BiasPriorCost(const imu::ImuBias& prior, double sigma_gyro, double sigma_accel);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  imu::ImuBias prior_;
  double inv_sigma_gyro_, inv_sigma_accel_;
};

/// Prior on a single 3-vector block (one bias alone, a velocity): r = (x - prior) / sigma.
class Vector3PriorCost final : public ceres::SizedCostFunction<3, 3> {
 public:
  Vector3PriorCost(const Eigen::Vector3d& prior, double sigma);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  Eigen::Vector3d prior_;
  double inv_sigma_;
};

}  // namespace panoair::optimize
