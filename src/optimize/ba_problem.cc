#include "optimize/ba_problem.h"

#include <algorithm>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <shared_mutex>

#include "optimize/pose_manifold.h"
#include "optimize/pose_only_residual.h"
#include "optimize/rolling_shutter.h"

namespace panoair::optimize {

ErpObservation ObservationOf(const feature::Keypoint& keypoint) {
  ErpObservation obs;
  obs.uv = keypoint.uv;
  obs.bearing_c = keypoint.bearing_c;
  obs.sigma = keypoint.sigma;
  return obs;
}

std::optional<double> ObservationChi2(const camera::Equirectangular& camera, const core::SE3& T_w_b,
                                      const core::SE3& T_b_c, const ErpObservation& obs,
                                      camera::ResidualKind kind, const Eigen::Vector3d& p_w) {
  Eigen::Vector2d r;
  if (!EvaluateReprojection(camera, T_w_b, T_b_c, obs, kind, p_w, &r)) return std::nullopt;
  return obs.sigma * obs.sigma * r.squaredNorm();
}

std::vector<double> EdgeChi2(const camera::Equirectangular& camera, const core::SE3& T_b_c,
                             camera::ResidualKind kind, const BAProblem& problem) {
  std::vector<PoseOnlyResidual> at_pose(problem.poses.size(),
                                        PoseOnlyResidual(camera, T_b_c, kind));
  for (std::size_t i = 0; i < problem.poses.size(); ++i) {
    at_pose[i].SetPose(BlockToPose(problem.poses[i].block.data()));
  }
  std::vector<double> chi2(problem.edges.size());
  Eigen::Vector2d r;
  for (std::size_t i = 0; i < problem.edges.size(); ++i) {
    const BAProblem::Edge& edge = problem.edges[i];
    const Eigen::Map<const Eigen::Vector3d> p_w(problem.points[edge.point].p_w.data());
    chi2[i] = at_pose[edge.pose].Evaluate(edge.obs, p_w, &r, nullptr)
                  ? r.squaredNorm()
                  : std::numeric_limits<double>::infinity();
  }
  return chi2;
}

BAProblem GatherBAProblem(const map::Map& map, const std::vector<map::KeyframeId>& free_keyframes,
                          const std::vector<map::LandmarkId>& landmarks) {
  // Pose index by keyframe id; std::map keeps the blocks in id order whatever the input order.
  std::map<map::KeyframeId, bool> fixed_by_id;
  for (map::KeyframeId id : free_keyframes) {
    const map::Keyframe* kf = map.keyframe(id);
    if (kf == nullptr || kf->bad) continue;
    fixed_by_id[id] = id == map.first_keyframe();
  }
  std::vector<map::LandmarkId> points(landmarks);
  std::sort(points.begin(), points.end());
  points.erase(std::unique(points.begin(), points.end()), points.end());
  for (map::LandmarkId id : points) {
    const map::Landmark* lm = map.landmark(id);
    if (lm == nullptr || lm->bad) continue;
    for (const auto& [kf_id, ref] : lm->observations) {
      const map::Keyframe* kf = map.keyframe(kf_id);
      if (kf == nullptr || kf->bad) continue;
      fixed_by_id.emplace(kf_id, true);  // keeps a free keyframe free
    }
  }
  if (!fixed_by_id.empty() && std::none_of(fixed_by_id.begin(), fixed_by_id.end(),
                                           [](const auto& e) { return e.second; })) {
    fixed_by_id.begin()->second = true;
  }
  return BuildBAProblem(map, fixed_by_id, points);
}

BAProblem BuildBAProblem(const map::Map& map, const std::map<map::KeyframeId, bool>& fixed_by_id,
                         const std::vector<map::LandmarkId>& landmarks) {
  BAProblem problem;
  std::map<map::KeyframeId, int> pose_index;
  for (const auto& [id, fixed] : fixed_by_id) {
    BAProblem::Pose pose;
    pose.id = id;
    pose.fixed = fixed;
    PoseToBlock(map.keyframe(id)->T_w_b, pose.block.data());
    pose_index[id] = static_cast<int>(problem.poses.size());
    problem.poses.push_back(pose);
  }
  for (map::LandmarkId id : landmarks) {
    const map::Landmark* lm = map.landmark(id);
    if (lm == nullptr || lm->bad) continue;
    const int point = static_cast<int>(problem.points.size());
    int edges = 0;
    for (const auto& [kf_id, ref] : lm->observations) {
      auto it = pose_index.find(kf_id);
      if (it == pose_index.end()) continue;
      BAProblem::Edge edge;
      edge.pose = it->second;
      edge.point = point;
      edge.ref = ref;
      edge.obs = ObservationOf(map.keyframe(kf_id)->KeypointAt(ref));
      problem.edges.push_back(edge);
      ++edges;
    }
    if (edges == 0) continue;
    BAProblem::Point p;
    p.id = id;
    Eigen::Map<Eigen::Vector3d>(p.p_w.data()) = lm->p_w;
    problem.points.push_back(p);
  }
  return problem;
}

void ApplyBAProblem(const camera::Equirectangular& camera, const core::SE3& T_b_c,
                    const BAProblemOptions& options, const BAProblem& problem, map::Map* map,
                    BAStats* stats) {
  if (!problem.solved) return;
  if (options.remove_outliers) {
    // ORB-SLAM's LocalBundleAdjustment test after the solve: chi2 above the 2-dof 95 % bound
    // (or, for us, an undefined residual: the point is behind the observed direction).
    const std::vector<double> chi2 = EdgeChi2(camera, T_b_c, options.residual, problem);
    for (std::size_t i = 0; i < problem.edges.size(); ++i) {
      if (chi2[i] <= options.chi2_threshold) continue;
      const BAProblem::Edge& edge = problem.edges[i];
      const BAProblem::Pose& pose = problem.poses[edge.pose];
      const BAProblem::Point& point = problem.points[edge.point];
      const map::Landmark* lm = map->landmark(point.id);
      if (lm == nullptr) continue;
      // The keypoint may have been re-associated since the gather: then it is not ours to cut.
      auto obs = lm->observations.find(pose.id);
      if (obs == lm->observations.end() || !(obs->second == edge.ref)) continue;
      ++stats->outliers_removed;
      if (map->EraseObservation(point.id, pose.id) < 2) {
        map->EraseLandmark(point.id);
        ++stats->landmarks_erased;
      }
    }
  }
  for (const BAProblem::Pose& pose : problem.poses) {
    if (pose.fixed) continue;
    map::Keyframe* kf = map->mutable_keyframe(pose.id);
    if (kf == nullptr || kf->bad) continue;
    kf->T_w_b = BlockToPose(pose.block.data());
  }
  for (const BAProblem::Point& point : problem.points) {
    map::Landmark* lm = map->mutable_landmark(point.id);
    if (lm == nullptr || lm->bad) continue;
    lm->p_w = Eigen::Map<const Eigen::Vector3d>(point.p_w.data());
  }
  // After every pose and point moved: the viewing direction and distance range depend on both
  // (ORB-SLAM's UpdateNormalAndDepth after local BA).
  for (const BAProblem::Point& point : problem.points) {
    const map::Landmark* lm = map->landmark(point.id);
    if (lm != nullptr && !lm->bad) map->UpdateLandmarkAppearance(point.id);
  }
}

BAStats RunBundleAdjustment(
    map::Map& map, const camera::Equirectangular& camera, const core::SE3& T_b_c,
    const BAProblemOptions& options, const std::function<BAProblem(const map::Map&)>& gather,
    const std::function<void(BAProblem* problem, ceres::Problem* ceres_problem)>& extra) {
  BAStats stats;
  BAProblem problem;
  {
    std::shared_lock lock(map.mutex());
    problem = gather(map);
  }
  ExtraResiduals extra_residuals;
  if (extra) {
    extra_residuals = [&](ceres::Problem* ceres_problem, ceres::ParameterBlockOrdering*) {
      extra(&problem, ceres_problem);
    };
  }
  SolveBAProblem(camera, T_b_c, options, &problem, &stats, extra_residuals);
  if (!problem.solved) return stats;
  {
    std::unique_lock lock(map.mutex());
    ApplyBAProblem(camera, T_b_c, options, problem, &map, &stats);
  }
  return stats;
}

void SetRollingShutterMotion(const map::Map& map, int height, double line_delay_s,
                             BAProblem* problem) {
  if (!(line_delay_s > 0)) return;
  std::vector<std::optional<FrameMotion>> motion(problem->poses.size());
  for (std::size_t i = 0; i < problem->poses.size(); ++i) {
    const map::Keyframe* kf = map.keyframe(problem->poses[i].id);
    if (kf == nullptr || !kf->inertial) continue;
    motion[i] =
        FrameMotionOf(kf->T_w_b, kf->inertial->gyro_b - kf->inertial->bias.gyro, kf->inertial->v_w);
  }
  for (BAProblem::Edge& edge : problem->edges) {
    if (motion[edge.pose]) SetRollingShutter(*motion[edge.pose], height, line_delay_s, &edge.obs);
  }
}

}  // namespace panoair::optimize
