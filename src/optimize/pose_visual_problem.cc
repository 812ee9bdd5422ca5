#include "optimize/pose_visual_problem.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "optimize/pose_manifold.h"
#include "optimize/pose_only.h"

namespace panoair::optimize {

void HuberOnSquaredNorm(double s, double delta, double* rho, double* weight) {
  const double d2 = delta * delta;
  if (s <= d2) {
    *rho = s;
    *weight = 1.0;
  } else {
    const double n = std::sqrt(s);
    *rho = 2.0 * delta * n - d2;
    *weight = delta / n;
  }
}

PoseVisualProblem::PoseVisualProblem(const camera::Equirectangular& camera, const core::SE3& T_b_c,
                                     const std::vector<PoseObservation>& observations,
                                     camera::ResidualKind kind)
    : residual_(camera, T_b_c, kind), observations_(observations) {
  // An observation's mount (an Exp under a rolling shutter) and tangent basis do not change
  // with the pose: formed once here rather than at each of the solver's evaluations.
  mounts_.reserve(observations.size());
  for (const PoseObservation& o : observations) mounts_.push_back(residual_.MountOf(o.obs));
}

PoseLinearization PoseVisualProblem::Linearize(const double* pose, const std::vector<bool>& active,
                                               bool huber, double delta) const {
  PoseLinearization lin;
  PoseOnlyResidual residual = residual_;
  residual.SetPose(BlockToPose(pose));
  Eigen::Matrix<double, 2, 6> J;
  Eigen::Vector2d r;
  for (std::size_t i = 0; i < observations_.size(); ++i) {
    if (!active[i]) continue;
    if (!Evaluate(residual, i, &r, &J)) {
      lin.cost = std::numeric_limits<double>::infinity();
      return lin;
    }
    const double s = r.squaredNorm();
    double rho = s, w = 1.0;
    if (huber) HuberOnSquaredNorm(s, delta, &rho, &w);
    // Upper triangle only, on raw arrays: Eigen's lazy 6x2 * 2x6 product is not inlined at
    // -O2, half the time of this loop.
    const double* Jd = J.data();  // (i, a) at i + 2 a
    double* H = lin.H.data();     // (a, b) at a + 6 b
    for (int a = 0; a < 6; ++a) {
      const double wa0 = w * Jd[2 * a], wa1 = w * Jd[2 * a + 1];
      for (int b = a; b < 6; ++b) H[a + 6 * b] += wa0 * Jd[2 * b] + wa1 * Jd[2 * b + 1];
      lin.g[a] += wa0 * r[0] + wa1 * r[1];
    }
    lin.cost += rho;
  }
  lin.H.triangularView<Eigen::StrictlyLower>() = lin.H.transpose();
  return lin;
}

void PoseVisualProblem::Chi2(const double* pose, std::vector<double>* chi2) const {
  chi2->resize(observations_.size());
  PoseOnlyResidual residual = residual_;
  residual.SetPose(BlockToPose(pose));
  Eigen::Vector2d r;
  for (std::size_t i = 0; i < observations_.size(); ++i) {
    (*chi2)[i] = Evaluate(residual, i, &r, nullptr) ? r.squaredNorm()
                                                    : std::numeric_limits<double>::infinity();
  }
}

bool PoseVisualProblem::Evaluate(const PoseOnlyResidual& residual, std::size_t i,
                                 Eigen::Vector2d* r, Eigen::Matrix<double, 2, 6>* J) const {
  const PoseObservation& o = observations_[i];
  return residual.Evaluate(o.obs, mounts_[i], o.p_w, r, J);
}

}  // namespace panoair::optimize
