#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "camera/equirectangular.h"

namespace panoair::camera {

/// The two ways panoair measures a reprojection error on the ERP image, both in pixels so
/// that one Huber threshold and the information sigma^2 I (paper Eq. 3, 5) apply to either.
enum class ResidualKind {
  /// r = u_obs - Pi(p_c) (paper Eq. 6), the u difference wrapped across the seam. Its
  /// Jacobian grows like 1 / cos(latitude) towards the poles and is undefined on them.
  kPixel,
  /// The error of the predicted direction on the tangent plane of the observed bearing b:
  /// r = f * (E^T p_c) / (b . p_c), E = [e_east, e_south] orthonormal to b, f = H / pi
  /// pixels per radian (a gnomonic projection). It equals kPixel to first order at the
  /// equator, has no seam and stays bounded at the poles.
  kTangent,
};

/// 2x2 residual with its Jacobian d r / d p_c.
struct ErpResidual {
  Eigen::Vector2d r = Eigen::Vector2d::Zero();
  Eigen::Matrix<double, 2, 3> J_p_c = Eigen::Matrix<double, 2, 3>::Zero();
  bool valid = false;  ///< false on the polar axis (kPixel) or behind the tangent plane
};

/// Observation: pixel uv_obs with its unit bearing b_obs (= camera.Unproject(uv_obs)).
ErpResidual PixelResidual(const Equirectangular& camera, const Eigen::Vector2d& uv_obs,
                          const Eigen::Vector3d& p_c, bool with_jacobian);
ErpResidual TangentResidual(const Equirectangular& camera, const Eigen::Vector3d& b_obs,
                            const Eigen::Vector3d& p_c, bool with_jacobian);
/// The same with E = TangentBasis(b_obs) formed beforehand, for a solver that evaluates one
/// observation at many poses; bit for bit the same result.
ErpResidual TangentResidual(const Equirectangular& camera, const Eigen::Vector3d& b_obs,
                            const Eigen::Matrix<double, 3, 2>& E, const Eigen::Vector3d& p_c,
                            bool with_jacobian);

/// Orthonormal tangent basis at unit bearing b: columns east (increasing u) and south
/// (increasing v) where those are defined; a fixed pair on the polar axis.
Eigen::Matrix<double, 3, 2> TangentBasis(const Eigen::Vector3d& b);

}  // namespace panoair::camera
