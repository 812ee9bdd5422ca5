#include "eval/alignment.h"

#include <stdexcept>
#include <string>

#include "core/umeyama.h"

namespace panoair::eval {

std::string ToString(AlignmentMode mode) {
  switch (mode) {
    case AlignmentMode::kNone:
      return "none";
    case AlignmentMode::kSE3:
      return "se3";
    case AlignmentMode::kSim3:
      return "sim3";
  }
  throw std::logic_error("ToString: unknown AlignmentMode");
}

AlignmentMode ParseAlignmentMode(std::string_view text) {
  if (text == "none") return AlignmentMode::kNone;
  if (text == "se3") return AlignmentMode::kSE3;
  if (text == "sim3") return AlignmentMode::kSim3;
  throw std::invalid_argument("unknown alignment '" + std::string(text) +
                              "' (expected none, se3 or sim3)");
}

core::Sim3 EstimateAlignment(const std::vector<Eigen::Vector3d>& est_positions,
                             const std::vector<Eigen::Vector3d>& gt_positions, AlignmentMode mode) {
  if (mode == AlignmentMode::kNone) return core::Sim3();
  if (est_positions.size() != gt_positions.size()) {
    throw std::invalid_argument("EstimateAlignment: position lists differ in size");
  }
  const Eigen::Index n = static_cast<Eigen::Index>(est_positions.size());
  Eigen::Matrix3Xd x(3, n);
  Eigen::Matrix3Xd y(3, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    x.col(i) = est_positions[static_cast<std::size_t>(i)];
    y.col(i) = gt_positions[static_cast<std::size_t>(i)];
  }
  return core::UmeyamaAlignment(x, y, mode == AlignmentMode::kSim3);
}

core::SE3 ApplyAlignment(const core::Sim3& S_gt_est, const core::SE3& T_est_b) {
  return core::SE3(S_gt_est.so3() * T_est_b.so3(), S_gt_est * T_est_b.translation());
}

std::vector<core::SE3> WithTrueRotations(const std::vector<core::SE3>& T_est_b,
                                         const std::vector<core::SE3>& T_gt_b) {
  if (T_est_b.size() != T_gt_b.size() || T_est_b.size() < 3) {
    throw std::invalid_argument("WithTrueRotations: need >= 3 associated pose pairs, got " +
                                std::to_string(T_est_b.size()) + " and " +
                                std::to_string(T_gt_b.size()));
  }
  std::vector<Eigen::Vector3d> est_positions, gt_positions;
  for (std::size_t i = 0; i < T_est_b.size(); ++i) {
    est_positions.push_back(T_est_b[i].translation());
    gt_positions.push_back(T_gt_b[i].translation());
  }
  const Eigen::Matrix3d R_S =
      EstimateAlignment(est_positions, gt_positions, AlignmentMode::kSim3).rotation();
  std::vector<core::SE3> out;
  out.reserve(T_est_b.size());
  for (std::size_t i = 0; i < T_est_b.size(); ++i) {
    out.emplace_back(core::SO3::FromMatrix(R_S.transpose() * T_gt_b[i].rotation()),
                     T_est_b[i].translation());
  }
  return out;
}

}  // namespace panoair::eval
