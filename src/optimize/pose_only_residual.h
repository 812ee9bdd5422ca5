#pragma once

#include <Eigen/Core>

#include "camera/equirectangular.h"
#include "camera/erp_residual.h"
#include "core/se3.h"
#include "optimize/reprojection_cost.h"

namespace panoair::optimize {

/// The residual of ReprojectionCost for fixed world points, evaluated at one body pose T_w_b
/// many times: the rotations are formed once per pose instead of once per point, which is
/// what makes a hand-written pose-only solver cheap. Same residual (sigma-weighted) and the
/// same analytic Jacobian as ReprojectionCost's first 6 pose columns (the PoseManifold
/// tangent [dp, dphi]: p <- p + R dp, R <- R Exp(dphi)), the rolling-shutter term of the
/// observation included (rolling_shutter.h).
class PoseOnlyResidual {
 public:
  PoseOnlyResidual(const camera::Equirectangular& camera, const core::SE3& T_b_c,
                   camera::ResidualKind kind);

  /// Sets the pose at which Evaluate works.
  void SetPose(const core::SE3& T_w_b);

  /// r (2) and, when J is given, d r / d delta (2x6). False where the residual is undefined
  /// (behind the observed bearing's tangent plane, on the polar axis).
  bool Evaluate(const ErpObservation& obs, const Eigen::Vector3d& p_w, Eigen::Vector2d* r,
                Eigen::Matrix<double, 2, 6>* J) const;

  /// The transform from the frame's body to the camera an observation is predicted through:
  /// the mount T_c_b, or T_c_b T_b_r^-1 with a rolling-shutter term (T_b_r = RowOffset(obs),
  /// constant), and the tangent basis of its bearing (kTangent). They do not depend on the
  /// pose, so a solver that evaluates the same observation at many poses forms them once (an
  /// Exp, two normalisations) and passes them to the overload below.
  struct Mount {
    Eigen::Matrix3d R_c_b;
    Eigen::Vector3d t_c_b;
    Eigen::Matrix<double, 3, 2> tangent_basis;
  };
  Mount MountOf(const ErpObservation& obs) const;

  /// Evaluate with the observation's mount formed beforehand by MountOf(obs); same result.
  bool Evaluate(const ErpObservation& obs, const Mount& mount, const Eigen::Vector3d& p_w,
                Eigen::Vector2d* r, Eigen::Matrix<double, 2, 6>* J) const;

 private:
  /// tangent_basis: TangentBasis(obs.bearing_c) formed beforehand, or null.
  bool EvaluateThrough(const Eigen::Matrix3d& R_c_b, const Eigen::Vector3d& t_c_b,
                       const Eigen::Matrix<double, 3, 2>* tangent_basis, const ErpObservation& obs,
                       const Eigen::Vector3d& p_w, Eigen::Vector2d* r,
                       Eigen::Matrix<double, 2, 6>* J) const;

  const camera::Equirectangular* camera_;
  camera::ResidualKind kind_;
  Eigen::Matrix3d R_c_b_;
  Eigen::Vector3d t_c_b_;
  Eigen::Matrix3d R_b_w_;
  Eigen::Vector3d p_w_b_;  // body origin in W
};

}  // namespace panoair::optimize
