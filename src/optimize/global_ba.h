#pragma once

#include <cmath>

#include "camera/equirectangular.h"
#include "camera/erp_residual.h"
#include "core/se3.h"
#include "map/map.h"
#include "optimize/ba_problem.h"

namespace panoair::optimize {

/// Global bundle adjustment: the two-view initialisation's BA and, later, the one after loop
/// closure (ORB-SLAM's Optimizer::GlobalBundleAdjustemnt, Mur-Artal et al. 2015, which runs
/// 20 iterations for the initial map).
struct GlobalBAOptions {
  camera::ResidualKind residual = camera::ResidualKind::kTangent;
  int max_iterations = 20;
  double huber_delta = std::sqrt(5.991);  ///< sigma-weighted pixels
  double chi2_threshold = 5.991;          ///< 2 dof 95 %
  int num_threads = 1;                    ///< 1: bit-for-bit reproducible
  bool remove_outliers = true;
  /// Rolling shutter: the camera's line delay (s); > 0 predicts each observation with the pose
  /// at its row's time from its keyframe's motion (SetRollingShutterMotion), as local BA does.
  double line_delay_s = 0.0;
  /// > 0: the scale gauge is held (ScaleAnchorCost, sigma = hold_scale_sigma x the anchor's
  /// distance): for a map whose scale is known, e.g. metric, that must stay as it is.
  double hold_scale_sigma = 0.0;
};

/// All non-bad keyframes and landmarks, the map's first keyframe fixed (the gauge; the scale
/// gauge is free unless hold_scale_sigma > 0). Same residuals, Schur solve, outlier
/// removal and locking as LocalBundleAdjustment; the caller must not hold map.mutex().
BAStats GlobalBundleAdjustment(map::Map& map, const camera::Equirectangular& camera,
                               const core::SE3& T_b_c, const GlobalBAOptions& options);

}  // namespace panoair::optimize
