#include "optimize/local_ba.h"

#include <algorithm>

namespace panoair::optimize {

LocalWindow SelectLocalWindow(const map::Map& map, map::KeyframeId current,
                              int max_local_keyframes) {
  LocalWindow window;
  const map::Keyframe* kf = map.keyframe(current);
  if (kf == nullptr || kf->bad || max_local_keyframes < 1) return window;
  window.keyframes.push_back(current);
  for (map::KeyframeId id : kf->covisible_sorted) {
    if (static_cast<int>(window.keyframes.size()) >= max_local_keyframes) break;
    const map::Keyframe* neighbour = map.keyframe(id);
    if (neighbour != nullptr && !neighbour->bad) window.keyframes.push_back(id);
  }
  window.landmarks = map.LandmarksOf(window.keyframes);  // ascending, each once
  return window;
}

BAStats LocalBundleAdjustment(map::Map& map, map::KeyframeId current,
                              const camera::Equirectangular& camera, const core::SE3& T_b_c,
                              const LocalBAOptions& options) {
  BAProblemOptions problem_options;
  problem_options.residual = options.residual;
  problem_options.max_iterations = options.max_iterations;
  problem_options.huber_delta = options.huber_delta;
  problem_options.chi2_threshold = options.chi2_threshold;
  problem_options.num_threads = options.num_threads;
  problem_options.remove_outliers = options.remove_outliers;
  problem_options.abort = options.abort;
  return RunBundleAdjustment(map, camera, T_b_c, problem_options, [&](const map::Map& m) {
    const LocalWindow window = SelectLocalWindow(m, current, options.max_local_keyframes);
    BAProblem problem = GatherBAProblem(m, window.keyframes, window.landmarks);
    SetRollingShutterMotion(m, camera.height(), options.line_delay_s, &problem);
    return problem;
  });
}

}  // namespace panoair::optimize
