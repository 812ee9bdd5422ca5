#include "optimize/global_ba.h"

#include "optimize/scale_anchor.h"

namespace panoair::optimize {

BAStats GlobalBundleAdjustment(map::Map& map, const camera::Equirectangular& camera,
                               const core::SE3& T_b_c, const GlobalBAOptions& options) {
  BAProblemOptions problem_options;
  problem_options.residual = options.residual;
  problem_options.max_iterations = options.max_iterations;
  problem_options.huber_delta = options.huber_delta;
  problem_options.chi2_threshold = options.chi2_threshold;
  problem_options.num_threads = options.num_threads;
  problem_options.remove_outliers = options.remove_outliers;
  return RunBundleAdjustment(
      map, camera, T_b_c, problem_options,
      [&](const map::Map& m) {
        std::vector<map::KeyframeId> keyframes;
        for (const auto& [id, kf] : m.keyframes()) {
          if (!kf->bad) keyframes.push_back(id);
        }
        std::vector<map::LandmarkId> landmarks;
        for (const auto& [id, lm] : m.landmarks()) {
          if (!lm->bad) landmarks.push_back(id);
        }
        BAProblem problem = GatherBAProblem(m, keyframes, landmarks);
        SetRollingShutterMotion(m, camera.height(), options.line_delay_s, &problem);
        return problem;
      },
      [&](BAProblem* problem, ceres::Problem* ceres_problem) {
        if (options.hold_scale_sigma > 0) {
          AddScaleAnchor(problem, options.hold_scale_sigma, ceres_problem);
        }
      });
}

}  // namespace panoair::optimize
