#pragma once

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

#include "core/se3.h"
#include "core/sim3.h"

namespace panoair::eval {

/// How the estimate is aligned to the ground truth before errors are taken: not at all, by a
/// rigid transform (evo's -a) or by a similarity transform (evo's -as, for monocular scale).
enum class AlignmentMode { kNone, kSE3, kSim3 };

/// "none", "se3", "sim3".
std::string ToString(AlignmentMode mode);
/// Inverse of ToString; throws std::invalid_argument on anything else.
AlignmentMode ParseAlignmentMode(std::string_view text);

/// S_gt_est: the transform that maps the estimate's positions onto the ground truth's in the
/// least-squares sense (Umeyama 1991 on positions only, as evo's PosePath3D.align; positions
/// pairwise associated). The identity for kNone; scale 1 for kSE3.
core::Sim3 EstimateAlignment(const std::vector<Eigen::Vector3d>& est_positions,
                             const std::vector<Eigen::Vector3d>& gt_positions, AlignmentMode mode);

/// The estimate's pose after alignment, as evo applies it (scale the position, then transform
/// by the rigid part): R = R_S R_w_b, p = s R_S p_w + t_S. The body rotation is not scaled.
core::SE3 ApplyAlignment(const core::Sim3& S_gt_est, const core::SE3& T_est_b);

/// The estimate's positions under the ground truth's rotations, carried into the estimate's
/// world frame: R_w_b = R_S^T R_gt, with R_S the rotation of the Sim3 that fits the estimate's
/// positions to the true ones (EstimateAlignment, kSim3). An estimate whose rotations are the
/// only thing wrong comes back with its rotations exact; a Sim3 image of the truth comes back
/// unchanged. Poses pairwise associated; throws std::invalid_argument on a size mismatch or
/// fewer than 3 poses (panoair imufit --true-rotations: do the estimate's rotations make the
/// IMU accept its size?).
std::vector<core::SE3> WithTrueRotations(const std::vector<core::SE3>& T_est_b,
                                         const std::vector<core::SE3>& T_gt_b);

}  // namespace panoair::eval
