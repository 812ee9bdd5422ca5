#include "optimize/pose_only_residual.h"

#include "optimize/rolling_shutter.h"

namespace panoair::optimize {

PoseOnlyResidual::PoseOnlyResidual(const camera::Equirectangular& camera, const core::SE3& T_b_c,
                                   camera::ResidualKind kind)
    : camera_(&camera), kind_(kind) {
  const core::SE3 T_c_b = T_b_c.Inverse();
  R_c_b_ = T_c_b.rotation();
  t_c_b_ = T_c_b.translation();
  SetPose(core::SE3());
}

void PoseOnlyResidual::SetPose(const core::SE3& T_w_b) {
  R_b_w_ = T_w_b.rotation().transpose();
  p_w_b_ = T_w_b.translation();
}

PoseOnlyResidual::Mount PoseOnlyResidual::MountOf(const ErpObservation& obs) const {
  const Eigen::Matrix<double, 3, 2> E = kind_ == camera::ResidualKind::kTangent
                                            ? camera::TangentBasis(obs.bearing_c)
                                            : Eigen::Matrix<double, 3, 2>::Zero();
  if (!HasRollingShutter(obs)) return {R_c_b_, t_c_b_, E};
  // T_c_b T_r_b: p_c = R_c_b (R_b_r^T (p_b - t_b_r)) + t_c_b.
  const core::SE3 T_b_r = RowOffset(obs);
  const Eigen::Matrix3d R_c_r = R_c_b_ * T_b_r.rotation().transpose();
  return {R_c_r, t_c_b_ - R_c_r * T_b_r.translation(), E};
}

bool PoseOnlyResidual::Evaluate(const ErpObservation& obs, const Eigen::Vector3d& p_w,
                                Eigen::Vector2d* r, Eigen::Matrix<double, 2, 6>* J) const {
  if (!HasRollingShutter(obs)) return EvaluateThrough(R_c_b_, t_c_b_, nullptr, obs, p_w, r, J);
  const Mount mount = MountOf(obs);
  return EvaluateThrough(mount.R_c_b, mount.t_c_b, &mount.tangent_basis, obs, p_w, r, J);
}

bool PoseOnlyResidual::Evaluate(const ErpObservation& obs, const Mount& mount,
                                const Eigen::Vector3d& p_w, Eigen::Vector2d* r,
                                Eigen::Matrix<double, 2, 6>* J) const {
  return EvaluateThrough(mount.R_c_b, mount.t_c_b, &mount.tangent_basis, obs, p_w, r, J);
}

bool PoseOnlyResidual::EvaluateThrough(const Eigen::Matrix3d& R_c_b, const Eigen::Vector3d& t_c_b,
                                       const Eigen::Matrix<double, 3, 2>* tangent_basis,
                                       const ErpObservation& obs, const Eigen::Vector3d& p_w,
                                       Eigen::Vector2d* r, Eigen::Matrix<double, 2, 6>* J) const {
  // R_c_b, t_c_b: the mount, or under a rolling shutter the row's (MountOf); either way a
  // constant, so the Jacobian below is the same expression.
  // Written out on raw column-major arrays: with assertions on in release builds Eigen
  // range-checks every operator() access, and at -O2 it leaves small fixed-size products as
  // calls; both cost more than the arithmetic in a loop over hundreds of points.
  const double* R_bw = R_b_w_.data();
  const double* R_cb = R_c_b.data();
  const double d[3] = {p_w.x() - p_w_b_.x(), p_w.y() - p_w_b_.y(), p_w.z() - p_w_b_.z()};
  double p_b[3];
  for (int i = 0; i < 3; ++i) p_b[i] = R_bw[i] * d[0] + R_bw[i + 3] * d[1] + R_bw[i + 6] * d[2];
  Eigen::Vector3d p_c;
  for (int i = 0; i < 3; ++i) {
    p_c[i] = R_cb[i] * p_b[0] + R_cb[i + 3] * p_b[1] + R_cb[i + 6] * p_b[2] + t_c_b[i];
  }
  const bool with_jacobian = J != nullptr;
  const camera::ErpResidual res =
      kind_ == camera::ResidualKind::kPixel
          ? camera::PixelResidual(*camera_, obs.uv, p_c, with_jacobian)
          : (tangent_basis != nullptr
                 ? camera::TangentResidual(*camera_, obs.bearing_c, *tangent_basis, p_c,
                                           with_jacobian)
                 : camera::TangentResidual(*camera_, obs.bearing_c, p_c, with_jacobian));
  if (!res.valid) return false;
  *r = obs.sigma * res.r;
  if (!with_jacobian) return true;
  // As ReprojectionCost: d p_b / d dp = -I, d p_b / d dphi = [p_b]x (right perturbation), so
  // the rotation columns of row i are (row i of d r / d p_b) x p_b.
  const double* Jc = res.J_p_c.data();  // 2x3 column-major: (i, j) at i + 2 j
  double* out = J->data();              // 2x6 column-major: (i, k) at i + 2 k
  for (int i = 0; i < 2; ++i) {
    double row[3];
    for (int k = 0; k < 3; ++k) {
      row[k] = obs.sigma *
               (Jc[i] * R_cb[3 * k] + Jc[i + 2] * R_cb[3 * k + 1] + Jc[i + 4] * R_cb[3 * k + 2]);
    }
    out[i] = -row[0];
    out[i + 2] = -row[1];
    out[i + 4] = -row[2];
    out[i + 6] = row[1] * p_b[2] - row[2] * p_b[1];
    out[i + 8] = row[2] * p_b[0] - row[0] * p_b[2];
    out[i + 10] = row[0] * p_b[1] - row[1] * p_b[0];
  }
  return true;
}

}  // namespace panoair::optimize
