#pragma once

#include <ceres/sized_cost_function.h>

#include <Eigen/Core>

#include "camera/equirectangular.h"
#include "camera/erp_residual.h"
#include "core/se3.h"

namespace panoair::optimize {

/// One ERP observation of a landmark: where it was seen and how much it is trusted.
struct ErpObservation {
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();          ///< level-0 pixel
  Eigen::Vector3d bearing_c = Eigen::Vector3d::UnitZ();  ///< Unproject(uv)
  double sigma = 1.0;  ///< paper Eq. 3; the residual carries information sigma^2 I
  /// Rolling shutter (rolling_shutter.h; set by SetRollingShutter): the observed row was
  /// exposed dt_row seconds after the image timestamp, (uv.y() - H/2) * line_delay_s, and the
  /// point is predicted with the body pose at that time, to first order from the frame's pose
  /// T_w_b = (R, p) and the motion below: R Exp(omega_b dt_row), p + R v_b dt_row.
  /// The motion is a fixed linearisation quantity, not an optimised variable: no Jacobian is
  /// taken with respect to it. dt_row = 0 (the default, and every global-shutter camera)
  /// leaves the residual and its Jacobians exactly those of the global-shutter model.
  double dt_row = 0.0;
  Eigen::Vector3d omega_b = Eigen::Vector3d::Zero();  ///< rad/s, body frame (gyro minus bias)
  Eigen::Vector3d v_b = Eigen::Vector3d::Zero();      ///< m/s, body frame (R^T v_w)
};

/// Reprojection residual of landmark p_w seen from the body pose T_w_b through the fixed
/// mount T_b_c: r = sigma * residual(obs, T_c_b T_b_w p_w) (paper Eq. 5-6), so that a plain
/// squared norm equals ||r||^2 under information sigma^2 I. Blocks: pose (7, PoseManifold),
/// landmark (3). Analytic Jacobians (paper Eq. 7): F = dr/dp_c dp_c/d(delta),
/// E = dr/dp_c dp_c/dp_w. Evaluate returns false where the residual is undefined (see
/// camera::ErpResidual::valid), so a solver rejects steps that would leave its domain.
/// With a rolling-shutter term (obs.dt_row, rolling_shutter.h) T_w_b is the pose at the image
/// timestamp and the point is predicted from T_w_b T_b_r, T_b_r = RowOffset(obs) being constant:
/// r = sigma * residual(obs, T_c_b T_b_r^-1 T_b_w p_w), the Jacobians those of the mount
/// T_c_b T_b_r^-1.
class ReprojectionCost final : public ceres::SizedCostFunction<2, 7, 3> {
 public:
  ReprojectionCost(const camera::Equirectangular* camera, const core::SE3& T_b_c,
                   const ErpObservation& obs, camera::ResidualKind kind);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  const camera::Equirectangular* camera_;
  core::SE3 T_c_b_;  // the mount, times T_b_r^-1 under a rolling-shutter term
  ErpObservation obs_;
  camera::ResidualKind kind_;
  // kTangent: TangentBasis(obs_.bearing_c), formed once for the solver's many evaluations.
  Eigen::Matrix<double, 3, 2> tangent_basis_ = Eigen::Matrix<double, 3, 2>::Zero();
};

/// The same residual with the landmark held fixed (pose-only optimisation in tracking).
class PoseOnlyReprojectionCost final : public ceres::SizedCostFunction<2, 7> {
 public:
  PoseOnlyReprojectionCost(const camera::Equirectangular* camera, const core::SE3& T_b_c,
                           const ErpObservation& obs, camera::ResidualKind kind,
                           const Eigen::Vector3d& p_w);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  ReprojectionCost full_;
  Eigen::Vector3d p_w_;
};

/// Evaluates the residual, unweighted by sigma, with the rolling-shutter term of `obs` if any;
/// used for outlier classification (chi-square tests) outside Ceres. Returns false when
/// invalid.
bool EvaluateReprojection(const camera::Equirectangular& camera, const core::SE3& T_w_b,
                          const core::SE3& T_b_c, const ErpObservation& obs,
                          camera::ResidualKind kind, const Eigen::Vector3d& p_w,
                          Eigen::Vector2d* residual);

}  // namespace panoair::optimize
