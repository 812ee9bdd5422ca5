#include "slam/local_mapping.h"

#include <chrono>
#include <mutex>
#include <set>
#include <shared_mutex>
#include <stdexcept>
#include <string>

#include "optimize/vi_local_ba.h"
#include "slam/keyframe_culling.h"
#include "slam/landmark_fusion.h"
#include "slam/triangulation_new_landmarks.h"

namespace panoair::slam {
namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

}  // namespace

LocalMapping::LocalMapping(map::Map* map, const camera::Equirectangular& camera,
                           const core::SE3& T_b_c, const LocalMappingOptions& options)
    : map_(map), camera_(camera), T_b_c_(T_b_c), options_(options) {
  if (map_ == nullptr) throw std::invalid_argument("LocalMapping: map is null");
  options_.Check();
  // The landmarks' distance ranges come from the map's pyramid; the level predictions here
  // must use the same one.
  if (map_->options().scale_factor != options_.scale_factor ||
      map_->options().num_levels != options_.num_levels) {
    throw std::invalid_argument(
        "LocalMappingOptions: scale_factor and num_levels must equal the map's (" +
        std::to_string(map_->options().scale_factor) + ", " +
        std::to_string(map_->options().num_levels) + ")");
  }
}

void LocalMapping::ProcessKeyframe(map::KeyframeId keyframe, std::atomic<bool>* abort) {
  const Clock::time_point start = Clock::now();
  stats_ = LocalMappingStats{};
  stats_.keyframe = keyframe;

  ProcessNewKeyframe(keyframe);
  Clock::time_point t = Clock::now();
  {
    std::unique_lock lock(map_->mutex());
    stats_.culled_landmarks = recent_.Cull(*map_, keyframe, options_);
  }
  stats_.culling_ms += MsSince(t);

  t = Clock::now();
  CreateNewLandmarks(keyframe);
  stats_.triangulation_ms = MsSince(t);

  t = Clock::now();
  SearchInNeighbours(keyframe);
  stats_.fusion_ms = MsSince(t);

  t = Clock::now();
  if (options_.local_ba) {
    std::size_t num_keyframes = 0;
    {
      std::shared_lock lock(map_->mutex());
      num_keyframes = map_->num_keyframes();
    }
    if (num_keyframes > 2) {
      // Only a keyframe that arrives during the solve stops it: one that arrived during
      // triangulation and fusion waits for this BA (skipping it, as ORB-SLAM does when its
      // queue is not empty, cost accuracy here: with a keyframe every ~17 frames a skipped BA
      // leaves the neighbourhood unrefined until the next one).
      if (abort != nullptr) abort->store(false);
      bool imu_ready = false;
      if (inertial_) {
        std::shared_lock lock(map_->mutex());
        imu_ready = map_->imu_initialized();
      }
      // Both take the map's lock themselves. `stoppable` is the flag the BA watches: the VI BA
      // may run to the end (ba_stops_on_new_keyframe), and then a keyframe that arrived during
      // it stopped nothing.
      const std::atomic<bool>* stoppable = abort;
      if (imu_ready) {
        optimize::ViLocalBAOptions ba = inertial_->ba;
        ba.visual_noise_px = inertial_->visual_noise_px;
        ba.residual = options_.ba.residual;
        ba.abort = inertial_->ba_stops_on_new_keyframe ? abort : nullptr;
        stoppable = ba.abort;
        ba.line_delay_s = line_delay_s_;
        stats_.ba = optimize::ViLocalBundleAdjustment(*map_, keyframe, camera_, T_b_c_, g_w_, ba);
        ReintegrateMovedBiases(keyframe);
      } else {
        optimize::LocalBAOptions ba = options_.ba;
        ba.abort = abort;
        ba.line_delay_s = line_delay_s_;
        stats_.ba = optimize::LocalBundleAdjustment(*map_, keyframe, camera_, T_b_c_, ba);
      }
      stats_.ba_ran = true;
      stats_.ba_aborted = stoppable != nullptr && stoppable->load();
    }
  }
  stats_.ba_ms = MsSince(t);

  t = Clock::now();
  CullKeyframes(keyframe);
  stats_.culling_ms += MsSince(t);
  stats_.total_ms = MsSince(start);
}

void LocalMapping::ProcessNewKeyframe(map::KeyframeId keyframe) {
  std::unique_lock lock(map_->mutex());
  if (map_->keyframe(keyframe) == nullptr) {
    throw std::invalid_argument("LocalMapping::ProcessKeyframe: the map has no keyframe " +
                                std::to_string(keyframe));
  }
  // The tracker linked the observations; the descriptors, viewing directions and distance
  // ranges they change are refreshed here, off the tracking thread (ORB-SLAM does the same).
  for (map::LandmarkId id : map_->LandmarksOf(keyframe)) {
    map_->UpdateLandmarkAppearance(id);
    if (map_->landmark(id)->first_keyframe == keyframe) recent_.Add(id);
  }
  map_->UpdateConnections(keyframe);
}

void LocalMapping::CreateNewLandmarks(map::KeyframeId keyframe) {
  std::vector<map::KeyframeId> neighbours;
  {
    std::shared_lock lock(map_->mutex());
    neighbours = map_->keyframe(keyframe)->BestCovisible(options_.covisible_for_triangulation);
  }
  // One neighbour at a time, as ORB-SLAM: keypoints triangulated with one neighbour are
  // associated before the next is matched, so no keypoint is triangulated twice.
  for (map::KeyframeId neighbour : neighbours) {
    std::vector<NewLandmark> found;
    {
      std::shared_lock lock(map_->mutex());
      found = FindNewLandmarks(*map_, keyframe, neighbour, camera_, T_b_c_, options_);
    }
    if (found.empty()) continue;
    std::unique_lock lock(map_->mutex());
    const map::Keyframe* k0 = map_->keyframe(keyframe);
    const map::Keyframe* k1 = map_->keyframe(neighbour);
    if (k0 == nullptr || k1 == nullptr) continue;
    for (const NewLandmark& n : found) {
      // The tracker may have linked either keypoint since the search.
      if (k0->LandmarkAt(n.ref0) != map::kNoId || k1->LandmarkAt(n.ref1) != map::kNoId) continue;
      const map::LandmarkId id = map_->AddLandmark(n.p_w, keyframe, n.ref0);
      map_->AddObservation(id, neighbour, n.ref1);
      map_->UpdateLandmarkAppearance(id);
      recent_.Add(id);
      ++stats_.new_landmarks;
    }
  }
}

void LocalMapping::SearchInNeighbours(map::KeyframeId keyframe) {
  std::vector<map::KeyframeId> targets;
  std::vector<map::LandmarkId> own;
  {
    std::shared_lock lock(map_->mutex());
    targets = FusionTargets(*map_, keyframe, options_);
    own = map_->LandmarksOf(keyframe);
  }
  auto fuse_into = [this](const std::vector<map::LandmarkId>& landmarks, map::KeyframeId target) {
    std::vector<FusionMatch> matches;
    {
      std::shared_lock lock(map_->mutex());
      matches = FindFusionMatches(*map_, landmarks, target, camera_, T_b_c_, options_);
    }
    if (matches.empty()) return;
    std::unique_lock lock(map_->mutex());
    const FusionResult result = ApplyFusionMatches(*map_, target, matches);
    stats_.fused += result.fused;
    stats_.fusion_observations += result.observations;
  };
  // The keyframe's landmarks into each neighbour (ids merged away meanwhile are skipped).
  for (map::KeyframeId target : targets) fuse_into(own, target);

  // The neighbours' landmarks into the keyframe.
  std::vector<map::LandmarkId> candidates;
  {
    std::shared_lock lock(map_->mutex());
    std::set<map::LandmarkId> unique;
    for (map::KeyframeId target : targets) {
      for (map::LandmarkId id : map_->LandmarksOf(target)) {
        const map::Landmark* lm = map_->landmark(id);
        if (lm->observations.count(keyframe) == 0) unique.insert(id);
      }
    }
    candidates.assign(unique.begin(), unique.end());
  }
  fuse_into(candidates, keyframe);

  std::unique_lock lock(map_->mutex());
  for (map::LandmarkId id : map_->LandmarksOf(keyframe)) map_->UpdateLandmarkAppearance(id);
  map_->UpdateConnections(keyframe);
}

void LocalMapping::CullKeyframes(map::KeyframeId keyframe) {
  std::vector<map::KeyframeId> redundant;
  {
    std::shared_lock lock(map_->mutex());
    redundant = FindRedundantKeyframes(*map_, keyframe, options_);
  }
  if (redundant.empty()) return;
  std::unique_lock lock(map_->mutex());
  if (!inertial_) {
    const KeyframeCullingResult result = EraseKeyframes(*map_, redundant);
    stats_.culled_keyframes = result.keyframes;
    stats_.orphaned_landmarks = result.landmarks;
    return;
  }
  // One at a time: each cull lengthens its neighbours' interval, which the next test sees.
  for (map::KeyframeId id : redundant) {
    if (!MayCullInertial(id, keyframe)) continue;
    const KeyframeCullingResult result = EraseKeyframes(*map_, {id});
    stats_.culled_keyframes += result.keyframes;
    stats_.orphaned_landmarks += result.landmarks;
  }
}

bool LocalMapping::MayCullInertial(map::KeyframeId id, map::KeyframeId current) const {
  const map::Keyframe* kf = map_->keyframe(id);
  if (kf == nullptr || !kf->inertial) return true;
  // The initialiser needs the dense keyframes that tracking inserts before it
  // (InertialOptions::keyframe_interval_before_init_s): culled to gaps of up to
  // max_keyframe_gap_s, the 2 s of map that ORB-SLAM3 waits for held 5 keyframes instead of
  // 10, and the first attempt came after 4.2 s of map (seq02). ORB-SLAM3 likewise culls no
  // keyframe while its map holds 21 or fewer.
  if (!map_->imu_initialized() &&
      static_cast<int>(map_->num_keyframes()) <= inertial_->min_keyframes_before_culling) {
    return false;
  }
  // Tracking preintegrates from the newest keyframe; the ones after `current` are still in
  // the queue (ORB-SLAM3 likewise keeps the newest keyframes).
  if (id >= current || kf->inertial->next == map::kNoId) return false;
  const map::Keyframe* previous = map_->keyframe(kf->inertial->previous);
  const map::Keyframe* next = map_->keyframe(kf->inertial->next);
  if (previous == nullptr || next == nullptr) return false;
  return 1e-9 * static_cast<double>(next->t_ns - previous->t_ns) <= inertial_->max_keyframe_gap_s;
}

void LocalMapping::EnableInertial(const InertialOptions& options, const Eigen::Vector3d& g_w,
                                  double line_delay_s) {
  inertial_ = options;
  g_w_ = g_w;
  line_delay_s_ = options.rolling_shutter_correction ? line_delay_s : 0.0;
}

void LocalMapping::ReintegrateMovedBiases(map::KeyframeId keyframe) {
  // The inertial residual corrects a preintegration to first order in the bias change from
  // its linearisation point (Forster et al. 2017, Sec. VI-C); far from it the preintegration
  // is integrated again at the previous keyframe's estimate (ORB-SLAM3 does this in tracking).
  std::unique_lock lock(map_->mutex());
  map::KeyframeId id = keyframe;
  for (int k = 0; k <= inertial_->ba.window && id != map::kNoId; ++k) {
    map::Keyframe* kf = map_->mutable_keyframe(id);
    if (kf == nullptr || !kf->inertial) break;
    const map::Keyframe* previous = map_->keyframe(kf->inertial->previous);
    if (previous == nullptr || !previous->inertial || !kf->inertial->from_previous) break;
    const imu::ImuBias& b = previous->inertial->bias;
    const imu::ImuBias& lin = kf->inertial->from_previous->linearization_bias();
    const double change = std::max((b.gyro - lin.gyro).cwiseAbs().maxCoeff(),
                                   (b.accel - lin.accel).cwiseAbs().maxCoeff());
    if (change > inertial_->reintegrate_bias_change) {
      auto reintegrated = std::make_shared<imu::Preintegrated>(*kf->inertial->from_previous);
      reintegrated->Reintegrate(b);
      kf->inertial->from_previous = std::move(reintegrated);
    }
    id = kf->inertial->previous;
  }
}

}  // namespace panoair::slam
