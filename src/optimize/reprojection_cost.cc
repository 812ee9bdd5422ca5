#include "optimize/reprojection_cost.h"

#include "optimize/pose_manifold.h"
#include "optimize/rolling_shutter.h"

namespace panoair::optimize {
namespace {

camera::ErpResidual Residual(const camera::Equirectangular& camera, const ErpObservation& obs,
                             camera::ResidualKind kind, const Eigen::Vector3d& p_c,
                             bool with_jacobian) {
  return kind == camera::ResidualKind::kPixel
             ? camera::PixelResidual(camera, obs.uv, p_c, with_jacobian)
             : camera::TangentResidual(camera, obs.bearing_c, p_c, with_jacobian);
}

}  // namespace

ReprojectionCost::ReprojectionCost(const camera::Equirectangular* camera, const core::SE3& T_b_c,
                                   const ErpObservation& obs, camera::ResidualKind kind)
    : camera_(camera), T_c_b_(T_b_c.Inverse()), obs_(obs), kind_(kind) {
  // The row's body pose is T_w_b T_b_r with T_b_r fixed, so the point reaches the camera
  // through T_c_b T_b_r^-1 and Evaluate's Jacobians hold as they are. Composed only under a
  // rolling shutter, so that a global-shutter observation keeps its arithmetic bit for bit.
  if (HasRollingShutter(obs_)) T_c_b_ = T_c_b_ * RowOffset(obs_).Inverse();
  if (kind_ == camera::ResidualKind::kTangent)
    tangent_basis_ = camera::TangentBasis(obs_.bearing_c);
}

bool ReprojectionCost::Evaluate(double const* const* parameters, double* residuals,
                                double** jacobians) const {
  const core::SE3 T_w_b = BlockToPose(parameters[0]);
  const Eigen::Vector3d p_w(parameters[1][0], parameters[1][1], parameters[1][2]);
  const Eigen::Matrix3d R_b_w = T_w_b.rotation().transpose();
  const Eigen::Vector3d p_b = R_b_w * (p_w - T_w_b.translation());
  const Eigen::Vector3d p_c = T_c_b_ * p_b;
  const bool want_jacobian = jacobians != nullptr;
  const camera::ErpResidual res =
      kind_ == camera::ResidualKind::kPixel
          ? camera::PixelResidual(*camera_, obs_.uv, p_c, want_jacobian)
          : camera::TangentResidual(*camera_, obs_.bearing_c, tangent_basis_, p_c, want_jacobian);
  Eigen::Map<Eigen::Vector2d> r(residuals);
  // A landmark on the polar axis (kPixel) or behind the observed bearing's tangent plane
  // (kTangent) has no residual. Reporting it as zero would be a free fall into a false
  // minimum: Levenberg-Marquardt drags gross outliers (and with them poses) across the
  // boundary to zero their cost. Returning false makes Ceres reject such a step instead;
  // callers leave out observations that are already invalid at the start.
  if (!res.valid) return false;
  r = obs_.sigma * res.r;
  if (!jacobians) return true;
  const Eigen::Matrix<double, 2, 3> J_c =
      obs_.sigma * res.J_p_c * T_c_b_.rotation();  // d r / d p_b
  if (jacobians[0]) {
    // Right perturbation (PoseManifold): d p_b / d dp = -I, d p_b / d dphi = [p_b]x.
    Eigen::Map<Eigen::Matrix<double, 2, 7, Eigen::RowMajor>> J(jacobians[0]);
    J.leftCols<3>() = -J_c;
    J.middleCols<3>(3) = J_c * core::Hat(p_b);
    J.col(6).setZero();
  }
  if (jacobians[1]) {
    Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> J(jacobians[1]);
    J = J_c * R_b_w;
  }
  return true;
}

PoseOnlyReprojectionCost::PoseOnlyReprojectionCost(const camera::Equirectangular* camera,
                                                   const core::SE3& T_b_c,
                                                   const ErpObservation& obs,
                                                   camera::ResidualKind kind,
                                                   const Eigen::Vector3d& p_w)
    : full_(camera, T_b_c, obs, kind), p_w_(p_w) {}

bool PoseOnlyReprojectionCost::Evaluate(double const* const* parameters, double* residuals,
                                        double** jacobians) const {
  const double* params[2] = {parameters[0], p_w_.data()};
  double* jac[2] = {jacobians ? jacobians[0] : nullptr, nullptr};
  return full_.Evaluate(params, residuals, jacobians ? jac : nullptr);
}

bool EvaluateReprojection(const camera::Equirectangular& camera, const core::SE3& T_w_b,
                          const core::SE3& T_b_c, const ErpObservation& obs,
                          camera::ResidualKind kind, const Eigen::Vector3d& p_w,
                          Eigen::Vector2d* residual) {
  const Eigen::Vector3d p_c = HasRollingShutter(obs) ? (RowPose(T_w_b, obs) * T_b_c).Inverse() * p_w
                                                     : (T_w_b * T_b_c).Inverse() * p_w;
  const camera::ErpResidual res = Residual(camera, obs, kind, p_c, false);
  if (!res.valid) return false;
  *residual = res.r;
  return true;
}

}  // namespace panoair::optimize
