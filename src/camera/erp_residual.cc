#include "camera/erp_residual.h"

#include <cmath>

namespace panoair::camera {

ErpResidual PixelResidual(const Equirectangular& camera, const Eigen::Vector2d& uv_obs,
                          const Eigen::Vector3d& p_c, bool with_jacobian) {
  ErpResidual out;
  Eigen::Vector2d uv;
  Matrix23d J;
  if (!camera.Project(p_c, &uv, with_jacobian ? &J : nullptr)) return out;
  out.r = camera.PixelDifference(uv_obs, uv);
  if (with_jacobian) out.J_p_c = -J;
  out.valid = true;
  return out;
}

Eigen::Matrix<double, 3, 2> TangentBasis(const Eigen::Vector3d& b) {
  // East is d b / d theta normalised: (cos theta, 0, -sin theta); south completes the frame.
  Eigen::Vector3d east(b.z(), 0.0, -b.x());
  const double n = east.norm();
  if (n < 1e-9) {
    east = Eigen::Vector3d::UnitX();
  } else {
    east /= n;
  }
  Eigen::Matrix<double, 3, 2> E;
  E.col(0) = east;
  E.col(1) = b.cross(east).normalized();
  return E;
}

ErpResidual TangentResidual(const Equirectangular& camera, const Eigen::Vector3d& b_obs,
                            const Eigen::Vector3d& p_c, bool with_jacobian) {
  return TangentResidual(camera, b_obs, TangentBasis(b_obs), p_c, with_jacobian);
}

ErpResidual TangentResidual(const Equirectangular& camera, const Eigen::Vector3d& b_obs,
                            const Eigen::Matrix<double, 3, 2>& E, const Eigen::Vector3d& p_c,
                            bool with_jacobian) {
  ErpResidual out;
  const double depth = b_obs.dot(p_c);
  // Behind the tangent plane the gnomonic projection folds over; such a match is an outlier.
  if (!(depth > 1e-9 * p_c.norm())) return out;
  const double f = camera.PixelsPerRadian();
  const Eigen::Vector2d n = E.transpose() * p_c;
  // Residual observed - predicted: the observation sits at the tangent origin.
  out.r = -f * n / depth;
  if (with_jacobian) {
    // d(n / depth) / d p_c = (E^T depth - n b^T) / depth^2
    out.J_p_c = -f * (E.transpose() * depth - n * b_obs.transpose()) / (depth * depth);
  }
  out.valid = true;
  return out;
}

}  // namespace panoair::camera
