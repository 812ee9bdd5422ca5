#include "optimize/inertial_cost.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cassert>
#include <utility>

#include "imu/inertial_residual.h"
#include "optimize/pose_manifold.h"

namespace panoair::optimize {
namespace {

using RowMajor93 = Eigen::Matrix<double, 9, 3, Eigen::RowMajor>;
using RowMajor97 = Eigen::Matrix<double, 9, 7, Eigen::RowMajor>;
using RowMajor63 = Eigen::Matrix<double, 6, 3, Eigen::RowMajor>;

imu::NavState StateOf(const double* pose, const double* v) {
  const core::SE3 T = BlockToPose(pose);
  imu::NavState state;
  state.R_w_b = T.so3();
  state.p_w = T.translation();
  state.v_w = Eigen::Map<const Eigen::Vector3d>(v);
  return state;
}

// The pose block's Jacobian: tangent [dp, dphi] in the first six columns, 0 in the last.
void SetPoseJacobian(const Eigen::Matrix<double, 9, 9>& W, const Eigen::Matrix<double, 9, 3>& d_p,
                     const Eigen::Matrix<double, 9, 3>& d_phi, double* out) {
  Eigen::Map<RowMajor97> J(out);
  J.leftCols<3>() = W * d_p;
  J.middleCols<3>(3) = W * d_phi;
  J.col(6).setZero();
}

// The whitened residual and the state Jacobians (blocks 0-5) of InertialCost at gravity g_w.
void EvaluateInertial(const imu::Preintegrated& preintegrated, const Eigen::Matrix<double, 9, 9>& W,
                      const Eigen::Vector3d& g_w, double const* const* parameters,
                      double* residuals, double** jacobians) {
  const imu::NavState state_i = StateOf(parameters[0], parameters[1]);
  const imu::NavState state_j = StateOf(parameters[4], parameters[5]);
  imu::ImuBias bias_i;
  bias_i.gyro = Eigen::Map<const Eigen::Vector3d>(parameters[2]);
  bias_i.accel = Eigen::Map<const Eigen::Vector3d>(parameters[3]);
  imu::InertialJacobians J;
  const bool want_jacobians = jacobians != nullptr;
  const imu::Vector9d r0 = imu::InertialResidual(preintegrated, state_i, state_j, bias_i, g_w,
                                                 want_jacobians ? &J : nullptr);
  Eigen::Map<imu::Vector9d>{residuals} = W * r0;
  if (!want_jacobians) return;
  if (jacobians[0] != nullptr) SetPoseJacobian(W, J.d_p_i, J.d_phi_i, jacobians[0]);
  if (jacobians[1] != nullptr) Eigen::Map<RowMajor93>{jacobians[1]} = W * J.d_v_i;
  if (jacobians[2] != nullptr) Eigen::Map<RowMajor93>{jacobians[2]} = W * J.d_bg_i;
  if (jacobians[3] != nullptr) Eigen::Map<RowMajor93>{jacobians[3]} = W * J.d_ba_i;
  if (jacobians[4] != nullptr) SetPoseJacobian(W, J.d_p_j, J.d_phi_j, jacobians[4]);
  if (jacobians[5] != nullptr) Eigen::Map<RowMajor93>{jacobians[5]} = W * J.d_v_j;
}

}  // namespace

Eigen::MatrixXd SqrtInformation(const Eigen::MatrixXd& covariance) {
  assert(covariance.rows() == covariance.cols());
  const Eigen::MatrixXd symmetric = 0.5 * (covariance + covariance.transpose());
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(symmetric);
  Eigen::VectorXd eigenvalues = solver.eigenvalues();
  // A direction the covariance calls (almost) certain would get unbounded weight; ORB-SLAM3
  // zeroes the information's tiny eigenvalues, here the covariance's are raised to a floor
  // relative to the best-known direction, which bounds the condition number instead.
  const double largest = eigenvalues.size() > 0 ? eigenvalues.maxCoeff() : 0.0;
  const double floor = std::max(kMinEigenvalue, kMinEigenvalueRatio * largest);
  eigenvalues = eigenvalues.cwiseMax(floor);
  return eigenvalues.cwiseSqrt().cwiseInverse().asDiagonal() * solver.eigenvectors().transpose();
}

InertialCost::InertialCost(std::shared_ptr<const imu::Preintegrated> preintegrated,
                           const Eigen::Vector3d& g_w)
    : preintegrated_(std::move(preintegrated)), g_w_(g_w) {
  assert(preintegrated_ != nullptr);
  sqrt_information_ = SqrtInformation(preintegrated_->covariance());
}

bool InertialCost::Evaluate(double const* const* parameters, double* residuals,
                            double** jacobians) const {
  EvaluateInertial(*preintegrated_, sqrt_information_, g_w_, parameters, residuals, jacobians);
  return true;
}

InertialGravityCost::InertialGravityCost(std::shared_ptr<const imu::Preintegrated> preintegrated,
                                         double gravity_magnitude)
    : preintegrated_(std::move(preintegrated)), gravity_magnitude_(gravity_magnitude) {
  assert(preintegrated_ != nullptr);
  sqrt_information_ = SqrtInformation(preintegrated_->covariance());
}

bool InertialGravityCost::Evaluate(double const* const* parameters, double* residuals,
                                   double** jacobians) const {
  const Eigen::Map<const Eigen::Vector3d> u(parameters[6]);
  const Eigen::Vector3d g_w = gravity_magnitude_ * u.normalized();
  EvaluateInertial(*preintegrated_, sqrt_information_, g_w, parameters, residuals, jacobians);
  if (jacobians == nullptr || jacobians[6] == nullptr) return true;
  const Eigen::Matrix3d R_bi_w = BlockToPose(parameters[0]).so3().Inverse().matrix();
  const double dT = preintegrated_->delta_time();
  // d g_w / d u = G (I - n n^T) / |u|, n = u / |u|: the exact derivative of the normalisation
  // (its radial part is orthogonal to the sphere's tangent, where Ceres moves u).
  const Eigen::Vector3d n = u.normalized();
  const Eigen::Matrix3d dg_du =
      gravity_magnitude_ / u.norm() * (Eigen::Matrix3d::Identity() - n * n.transpose());
  Eigen::Matrix<double, 9, 3> d_u = Eigen::Matrix<double, 9, 3>::Zero();
  d_u.middleRows<3>(3) = -dT * R_bi_w * dg_du;
  d_u.bottomRows<3>() = -0.5 * dT * dT * R_bi_w * dg_du;
  Eigen::Map<RowMajor93>{jacobians[6]} = sqrt_information_ * d_u;
  return true;
}

BiasWalkCost::BiasWalkCost(const imu::Matrix6d& bias_walk_covariance)
    : sqrt_information_(SqrtInformation(bias_walk_covariance)) {}

bool BiasWalkCost::Evaluate(double const* const* parameters, double* residuals,
                            double** jacobians) const {
  Eigen::Matrix<double, 6, 1> db;
  db.head<3>() = Eigen::Map<const Eigen::Vector3d>(parameters[2]) -
                 Eigen::Map<const Eigen::Vector3d>(parameters[0]);
  db.tail<3>() = Eigen::Map<const Eigen::Vector3d>(parameters[3]) -
                 Eigen::Map<const Eigen::Vector3d>(parameters[1]);
  Eigen::Map<Eigen::Matrix<double, 6, 1>>{residuals} = sqrt_information_ * db;
  if (jacobians == nullptr) return true;
  // d r / d bg_j = W[:, 0:3], d r / d ba_j = W[:, 3:6]; the i blocks the negatives.
  if (jacobians[0] != nullptr)
    Eigen::Map<RowMajor63>{jacobians[0]} = -sqrt_information_.leftCols<3>();
  if (jacobians[1] != nullptr) {
    Eigen::Map<RowMajor63>{jacobians[1]} = -sqrt_information_.rightCols<3>();
  }
  if (jacobians[2] != nullptr)
    Eigen::Map<RowMajor63>{jacobians[2]} = sqrt_information_.leftCols<3>();
  if (jacobians[3] != nullptr)
    Eigen::Map<RowMajor63>{jacobians[3]} = sqrt_information_.rightCols<3>();
  return true;
}

BiasPriorCost::BiasPriorCost(const imu::ImuBias& prior, double sigma_gyro, double sigma_accel)
    : prior_(prior), inv_sigma_gyro_(1.0 / sigma_gyro), inv_sigma_accel_(1.0 / sigma_accel) {
  assert(sigma_gyro > 0.0 && sigma_accel > 0.0);
}

bool BiasPriorCost::Evaluate(double const* const* parameters, double* residuals,
                             double** jacobians) const {
  Eigen::Map<Eigen::Matrix<double, 6, 1>> r(residuals);
  r.head<3>() = inv_sigma_gyro_ * (Eigen::Map<const Eigen::Vector3d>(parameters[0]) - prior_.gyro);
  r.tail<3>() =
      inv_sigma_accel_ * (Eigen::Map<const Eigen::Vector3d>(parameters[1]) - prior_.accel);
  if (jacobians == nullptr) return true;
  if (jacobians[0] != nullptr) {
    Eigen::Map<RowMajor63> J(jacobians[0]);
    J.setZero();
    J.topRows<3>().diagonal().setConstant(inv_sigma_gyro_);
  }
  if (jacobians[1] != nullptr) {
    Eigen::Map<RowMajor63> J(jacobians[1]);
    J.setZero();
    J.bottomRows<3>().diagonal().setConstant(inv_sigma_accel_);
  }
  return true;
}

Vector3PriorCost::Vector3PriorCost(const Eigen::Vector3d& prior, double sigma)
    : prior_(prior), inv_sigma_(1.0 / sigma) {
  assert(sigma > 0.0);
}

bool Vector3PriorCost::Evaluate(double const* const* parameters, double* residuals,
                                double** jacobians) const {
  Eigen::Map<Eigen::Vector3d>{residuals} =
      inv_sigma_ * (Eigen::Map<const Eigen::Vector3d>(parameters[0]) - prior_);
  if (jacobians != nullptr && jacobians[0] != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>{jacobians[0]} =
        inv_sigma_ * Eigen::Matrix3d::Identity();
  }
  return true;
}

}  // namespace panoair::optimize
