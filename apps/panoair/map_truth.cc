#include "apps/panoair/map_truth.h"

#include <algorithm>
#include <vector>

#include "core/umeyama.h"
#include "geometry/triangulation.h"
#include "sim/ray_cast.h"

namespace panoair::app {
namespace {

// The keyframe that first saw a landmark (earliest image), or kNoId.
map::KeyframeId FirstObserver(const map::Map& map, const map::Landmark& landmark) {
  map::KeyframeId first = map::kNoId;
  core::TimestampNs t_first = 0;
  for (const auto& [id, ref] : landmark.observations) {
    const map::Keyframe* kf = map.keyframe(id);
    if (!kf || kf->bad) continue;
    if (first == map::kNoId || kf->t_ns < t_first) {
      first = id;
      t_first = kf->t_ns;
    }
  }
  return first;
}

// A world point of the truth's frame in the map's frame: S^-1 p.
Eigen::Vector3d ToMap(const core::Sim3& S, const Eigen::Vector3d& p_true) {
  return S.rotation().transpose() * (p_true - S.translation()) / S.scale();
}

}  // namespace

core::Sim3 AlignMapToTruth(const map::Map& map, const core::SE3& T_b_c,
                           const TrueCameraPose& truth) {
  std::vector<Eigen::Vector3d> est, gt;
  for (const auto& [id, kf] : map.keyframes()) {
    if (kf->bad) continue;
    est.push_back((kf->T_w_b * T_b_c).translation());
    gt.push_back(truth(kf->t_ns).translation());
  }
  Eigen::Matrix3Xd x(3, est.size()), y(3, gt.size());
  for (std::size_t i = 0; i < est.size(); ++i) {
    x.col(static_cast<Eigen::Index>(i)) = est[i];
    y.col(static_cast<Eigen::Index>(i)) = gt[i];
  }
  return core::UmeyamaAlignment(x, y, true);
}

void SetKeyframesToTruth(map::Map* map, const core::SE3& T_b_c, const TrueCameraPose& truth,
                         const core::Sim3& S) {
  const Eigen::Matrix3d R_map_true = S.rotation().transpose();
  for (const auto& [id, kf] : map->keyframes()) {
    if (kf->bad) continue;
    const core::SE3 T_true_c = truth(kf->t_ns);
    const core::SE3 T_w_c(core::SO3::FromMatrix(R_map_true * T_true_c.rotation()),
                          ToMap(S, T_true_c.translation()));
    map->mutable_keyframe(id)->T_w_b = T_w_c * T_b_c.Inverse();
  }
}

int RetriangulateLandmarks(map::Map* map, const core::SE3& T_b_c) {
  int moved = 0;
  for (const auto& [id, landmark] : map->landmarks()) {
    std::vector<core::SE3> T_c_w;
    std::vector<Eigen::Vector3d> bearings;
    for (const auto& [kf_id, ref] : landmark->observations) {
      const map::Keyframe* kf = map->keyframe(kf_id);
      if (!kf || kf->bad) continue;
      T_c_w.push_back((kf->T_w_b * T_b_c).Inverse());
      bearings.push_back(kf->KeypointAt(ref).bearing_c);
    }
    if (T_c_w.size() < 2) continue;
    const geometry::MultiViewPoint point = geometry::TriangulateMultiView(T_c_w, bearings, 0.0);
    if (point.negative_depth || !point.p_w.allFinite()) continue;
    map->mutable_landmark(id)->p_w = point.p_w;
    ++moved;
  }
  return moved;
}

std::map<map::LandmarkId, Eigen::Vector3d> CastLandmarksIntoWorld(const map::Map& map,
                                                                  const sim::Simulator& simulator,
                                                                  const TrueCameraPose& truth) {
  std::map<map::LandmarkId, Eigen::Vector3d> points;
  for (const auto& [id, landmark] : map.landmarks()) {
    const map::KeyframeId first = FirstObserver(map, *landmark);
    if (first == map::kNoId) continue;
    const map::Keyframe* kf = map.keyframe(first);
    const core::SE3 T_w_c = truth(kf->t_ns);
    const Eigen::Vector3d d_w =
        (T_w_c.rotation() * kf->KeypointAt(landmark->observations.at(first)).bearing_c)
            .normalized();
    sim::Hit hit;
    const sim::Ray ray{T_w_c.translation().cast<float>(), d_w.cast<float>()};
    if (!simulator.world().CastRay(ray, 5000.0f, &hit)) continue;
    points[id] = T_w_c.translation() + static_cast<double>(hit.t) * d_w;
  }
  return points;
}

int ReplaceWithSyntheticObservations(map::Map* map, const camera::Equirectangular& camera,
                                     const std::map<map::LandmarkId, Eigen::Vector3d>& points,
                                     const TrueCameraPose& truth, const core::Sim3& S,
                                     SyntheticPart part, double noise_px, std::mt19937* rng) {
  std::normal_distribution<double> unit(0.0, 1.0);
  std::vector<map::LandmarkId> without_point;
  for (const auto& [id, landmark] : map->landmarks()) {
    if (!points.count(id)) without_point.push_back(id);
  }
  for (map::LandmarkId id : without_point) map->EraseLandmark(id);
  int replaced = 0;
  for (const auto& [id, p_true] : points) {
    map::Landmark* landmark = map->mutable_landmark(id);
    if (!landmark) continue;
    landmark->p_w = ToMap(S, p_true);
    for (const auto& [kf_id, ref] : landmark->observations) {
      map::Keyframe* kf = map->mutable_keyframe(kf_id);
      if (!kf || kf->bad) continue;
      Eigen::Vector2d uv;
      if (!camera.Project(truth(kf->t_ns).Inverse() * p_true, &uv)) continue;
      feature::Keypoint& kp = kf->features.sets[ref.set].keypoints[ref.index];
      // Both draws always, so that the parts see the same noise.
      const Eigen::Vector2d noise(unit(*rng), unit(*rng));
      uv += noise_px * kp.scale * noise;
      if (part != SyntheticPart::kV) kp.uv.x() = camera.WrapU(uv.x());
      if (part != SyntheticPart::kU) {
        kp.uv.y() =
            std::clamp(uv.y(), 0.0, std::nextafter(static_cast<double>(camera.height()), 0.0));
      }
      kp.bearing_c = camera.Unproject(kp.uv);
      ++replaced;
    }
  }
  return replaced;
}

}  // namespace panoair::app
