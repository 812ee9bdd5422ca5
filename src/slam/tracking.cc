#include "slam/tracking.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <mutex>
#include <set>
#include <shared_mutex>
#include <stdexcept>

#include "feature/matcher.h"
#include "optimize/global_ba.h"
#include "optimize/rolling_shutter.h"
#include "slam/mapping_stage.h"

namespace panoair::slam {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

// The landmark matched to keypoint i of set 0, or nullptr.
const map::Landmark* MatchedLandmark(const map::Map& map, const Frame& frame, std::size_t i) {
  const map::LandmarkId id = frame.landmarks[0][i];
  if (id == map::kNoId) return nullptr;
  const map::Landmark* lm = map.landmark(id);
  return (lm == nullptr || lm->bad) ? nullptr : lm;
}

}  // namespace

void TrackingOptions::Check() const {
  if (!(motion_search_radius_px > 0) || !(local_map_search_radius_px > 0)) {
    throw std::invalid_argument("tracking: search radii must be > 0");
  }
  if (min_inliers < 6) throw std::invalid_argument("tracking.min_inliers must be >= 6");
  if (!(keyframe_ratio > 0 && keyframe_ratio <= 1)) {
    throw std::invalid_argument("tracking.keyframe_ratio must be in (0, 1]");
  }
  if (max_keyframe_gap < 1) throw std::invalid_argument("tracking.max_keyframe_gap must be >= 1");
  if (startup_frames < 0 || startup_keyframe_gap < 1) {
    throw std::invalid_argument("tracking.startup_frames >= 0, startup_keyframe_gap >= 1");
  }
  if (min_keyframe_gap < 0 || min_keyframe_gap > max_keyframe_gap) {
    throw std::invalid_argument("tracking.min_keyframe_gap must be in [0, max_keyframe_gap]");
  }
  if (max_queued_keyframes < 1) {
    throw std::invalid_argument("tracking.max_queued_keyframes must be >= 1");
  }
  if (max_local_keyframes < 1) {
    throw std::invalid_argument("tracking.max_local_keyframes must be >= 1");
  }
  initializer.Check();
}

const char* ToString(TrackingState state) {
  switch (state) {
    case TrackingState::kNotInitialized:
      return "not initialised";
    case TrackingState::kOk:
      return "ok";
    case TrackingState::kLost:
      return "lost";
  }
  return "?";
}

Tracking::Tracking(map::Map* map, MappingStage* mapping, const camera::Equirectangular& camera,
                   const core::SE3& T_b_c, const TrackingOptions& options)
    : map_(map),
      mapping_(mapping),
      camera_(camera),
      T_b_c_(T_b_c),
      options_(options),
      initializer_(camera, options.initializer) {
  options_.Check();
}

void Tracking::Reset() {
  state_ = TrackingState::kNotInitialized;
  init_reference_.reset();
  last_frame_.reset();
  velocity_.reset();
  reference_keyframe_ = map::kNoId;
  predicted_.reset();
  reference_state_.reset();
  if (inertial_ != nullptr) inertial_->Reset();
}

void Tracking::EnableInertial(InertialTracker* inertial, const InertialOptions& options,
                              const Eigen::Vector3d& g_w, double line_delay_s) {
  inertial_ = inertial;
  inertial_options_ = options;
  inertial_options_.pose.visual_noise_px = options.visual_noise_px;
  g_w_ = g_w;
  line_delay_s_ = options.rolling_shutter_correction ? line_delay_s : 0.0;
}

void Tracking::OnMapTransformed(const MapTransform& transform) {
  const auto move = [&transform](const core::SE3& T_w_b) {
    const core::SE3 similar(transform.R_new_old * T_w_b.so3(),
                            transform.scale * (transform.R_new_old * T_w_b.translation()));
    return similar * transform.T_old_new_body;
  };
  if (last_frame_) last_frame_->T_w_b = move(last_frame_->T_w_b);
  if (velocity_) {
    // T_prev_last between two old bodies: its translation scales, the body offset conjugates.
    const core::SE3 scaled(velocity_->so3(), transform.scale * velocity_->translation());
    velocity_ = transform.T_old_new_body.Inverse() * scaled * transform.T_old_new_body;
  }
}

TrackingResult Tracking::Track(Frame* frame) {
  if (inertial_ != nullptr) inertial_->AdvanceTo(frame->t_ns);
  if (state_ == TrackingState::kNotInitialized) return TryInitialize(frame);
  TrackingResult result;
  if (state_ == TrackingState::kLost) {
    result.state = state_;
    return result;
  }

  // Visual-inertial: the frame's state predicted from the newest keyframe's (ORB-SLAM3
  // PredictStateIMU), which replaces the constant-velocity guess.
  predicted_.reset();
  reference_state_.reset();
  {
    std::shared_lock lock(map_->mutex());
    result.newest_keyframe = map_->last_keyframe();
    if (const map::Keyframe* newest = map_->keyframe(result.newest_keyframe)) {
      result.T_w_newest_keyframe = newest->T_w_b;
    }
    if (inertial_ != nullptr) {
      predicted_ = inertial_->Predict(*map_, g_w_, inertial_options_.frame_reference);
      if (predicted_) reference_state_ = inertial_->KeyframeState(*map_);
    }
  }
  const std::optional<optimize::InertialState> prediction = predicted_;

  stage_counts_ = StageCounts();
  bool ok = false;
  bool motion_ok = false;
  if (velocity_ || predicted_) ok = motion_ok = TrackWithMotionModel(frame);
  if (!ok) ok = TrackReferenceKeyframe(frame);
  int inliers = 0;
  if (ok) inliers = TrackLocalMap(frame);
  if (!ok || inliers < options_.min_inliers) {
    const StageCounts& c = stage_counts_;
    const char* reference = motion_ok ? "not needed" : ok ? "ok" : "failed";
    spdlog::debug(
        "track: image {} ({:.3f} s) failed: motion model {} ({} queries, {} matches, {} inliers), "
        "reference keyframe {} ({} matches, {} inliers), local-map inliers {}",
        frame->image_index, 1e-9 * static_cast<double>(frame->t_ns), motion_ok ? "ok" : "failed",
        c.motion_queries, c.motion_matches, c.motion_inliers, reference, c.reference_matches,
        c.reference_inliers, inliers);
    // With the IMU the frame keeps its prediction for a while (ORB-SLAM3 RECENTLY_LOST):
    // blur, darkness or a fast turn rarely last long.
    if (prediction && 1e-9 * static_cast<double>(frame->t_ns - last_good_t_ns_) <=
                          inertial_options_.dead_reckoning_s) {
      frame->T_w_b = prediction->T_w_b;
      inertial_->SetFrameEstimate(prediction->v_w, prediction->bias);
      frame->ResetAssociations();
      frame->has_pose = true;
      velocity_ = last_frame_->T_w_b.Inverse() * frame->T_w_b;
      result.state = TrackingState::kOk;
      result.dead_reckoning = true;
      result.inliers = inliers;
      result.T_w_b = frame->T_w_b;
      frame->reference_keyframe = reference_keyframe_;
      last_frame_ = *frame;
      inertial_->OnFrameDone(frame->t_ns, false);  // an IMU guess is no reference
      return result;
    }
    // A lost map is archived and a new one starts: worth a line at the default log level.
    spdlog::warn(
        "track: lost at image {} (stamp {:.3f} s): motion model {} ({} matches, {} inliers), "
        "reference keyframe {} ({} matches, {} inliers), local-map inliers {} (< {}); a new map "
        "starts",
        frame->image_index, 1e-9 * static_cast<double>(frame->t_ns), motion_ok ? "ok" : "failed",
        c.motion_matches, c.motion_inliers, reference, c.reference_matches, c.reference_inliers,
        inliers, options_.min_inliers);
    state_ = TrackingState::kLost;
    result.state = state_;
    result.inliers = inliers;
    return result;
  }

  last_good_t_ns_ = frame->t_ns;
  frame->has_pose = true;
  velocity_ = last_frame_->T_w_b.Inverse() * frame->T_w_b;
  result.state = TrackingState::kOk;
  result.inliers = inliers;
  result.T_w_b = frame->T_w_b;
  if (NeedNewKeyframe(*frame, inliers)) {
    CreateKeyframe(*frame);
    result.new_keyframe = true;
  }
  frame->reference_keyframe = reference_keyframe_;
  last_frame_ = *frame;
  if (inertial_ != nullptr) inertial_->OnFrameDone(frame->t_ns, true);
  return result;
}

TrackingResult Tracking::TryInitialize(Frame* frame) {
  TrackingResult result;
  const int n = frame->features.sets.empty() ? 0 : frame->features.sets[0].size();
  if (!init_reference_ ||
      frame->image_index - init_reference_->image_index >
          static_cast<std::size_t>(options_.initializer.max_reference_age_frames)) {
    if (n >= 2 * options_.initializer.min_matches) init_reference_ = *frame;
    return result;
  }
  TwoViewMap two_view;
  if (!initializer_.TryInitialize(*init_reference_, *frame, &two_view)) return result;

  map::KeyframeId kf0, kf1;
  {
    std::unique_lock lock(map_->mutex());
    Frame& ref = *init_reference_;
    ref.T_w_b = core::SE3();
    const core::SE3 T_w_c0 = ref.T_w_b * T_b_c_;
    const core::SE3 T_w_c1 = T_w_c0 * two_view.T_c1_c0.Inverse();
    frame->T_w_b = T_w_c1 * T_b_c_.Inverse();
    kf0 = InsertKeyframe(ref);
    kf1 = InsertKeyframe(*frame);
    for (std::size_t k = 0; k < two_view.matches.size(); ++k) {
      const auto [i0, i1] = two_view.matches[k];
      const map::LandmarkId lm = map_->AddLandmark(T_w_c0 * two_view.points_c0[k], kf0, {0, i0});
      map_->AddObservation(lm, kf1, {0, i1});
      map_->UpdateLandmarkAppearance(lm);
    }
    map_->UpdateConnections(kf0);
    map_->UpdateConnections(kf1);
  }
  optimize::GlobalBAOptions ba;
  ba.residual = options_.pose.residual;
  optimize::GlobalBundleAdjustment(*map_, camera_, T_b_c_, ba);

  {
    // Scale: median landmark distance from the first camera = 1 (ORB-SLAM normalises the
    // median depth); the scale is arbitrary in the monocular case and fixed by the IMU later.
    std::unique_lock lock(map_->mutex());
    const core::SE3 T_w_c0 = map_->keyframe(kf0)->T_w_b * T_b_c_;
    std::vector<double> distances;
    for (map::LandmarkId id : map_->LandmarksOf(kf0)) {
      distances.push_back((map_->landmark(id)->p_w - T_w_c0.translation()).norm());
    }
    const int tracked = static_cast<int>(map_->LandmarksOf(kf1).size());
    if (distances.size() < 2 || tracked < options_.initializer.min_triangulated / 2) {
      map_->Clear();
      init_reference_.reset();
      return result;
    }
    std::nth_element(distances.begin(), distances.begin() + distances.size() / 2, distances.end());
    const double s = 1.0 / distances[distances.size() / 2];
    const Eigen::Vector3d c0 = T_w_c0.translation();
    for (const auto& [id, lm] : map_->landmarks()) {
      map_->mutable_landmark(id)->p_w = c0 + s * (lm->p_w - c0);
    }
    map::Keyframe* k1 = map_->mutable_keyframe(kf1);
    const core::SE3 T_w_c1 = k1->T_w_b * T_b_c_;
    k1->T_w_b = core::SE3(T_w_c1.so3(), c0 + s * (T_w_c1.translation() - c0)) * T_b_c_.Inverse();
    for (const auto& [id, lm] : map_->landmarks()) map_->UpdateLandmarkAppearance(id);
    frame->T_w_b = k1->T_w_b;
    frame->ResetAssociations();
    for (std::size_t i = 0; i < k1->landmarks[0].size(); ++i) {
      frame->landmarks[0][i] = k1->landmarks[0][i];
    }
  }
  mapping_->Submit(kf1, frame->t_ns);

  // Constant-velocity start: the reference-to-current motion spread over the frames between.
  const double frames = static_cast<double>(frame->image_index - init_reference_->image_index);
  core::SE3 T_b0_b1;
  {
    std::shared_lock lock(map_->mutex());  // the mapping thread is already at work on kf1
    T_b0_b1 = map_->keyframe(kf0)->T_w_b.Inverse() * frame->T_w_b;
  }
  velocity_ = core::SE3::Exp(T_b0_b1.Log() / std::max(1.0, frames));
  reference_keyframe_ = kf1;
  last_keyframe_image_ = init_image_ = frame->image_index;
  last_keyframe_t_ns_ = last_good_t_ns_ = frame->t_ns;
  frame->has_pose = true;
  frame->reference_keyframe = kf1;
  last_frame_ = *frame;
  init_reference_.reset();
  state_ = TrackingState::kOk;

  result.state = state_;
  result.initialized_now = true;
  result.new_keyframe = true;
  result.T_w_b = frame->T_w_b;
  result.inliers = frame->NumMatchedInliers();
  return result;
}

bool Tracking::TrackWithMotionModel(Frame* frame) {
  frame->T_w_b = predicted_ ? predicted_->T_w_b : last_frame_->T_w_b * *velocity_;
  const core::SE3 T_c_w = (frame->T_w_b * T_b_c_).Inverse();
  const feature::FeatureSet& last_set = last_frame_->features.sets[0];

  std::vector<feature::ProjectionQuery> queries;
  std::vector<map::LandmarkId> query_landmark;
  cv::Mat descriptors;
  {
    std::shared_lock lock(map_->mutex());
    for (std::size_t i = 0; i < last_frame_->landmarks[0].size(); ++i) {
      const map::Landmark* lm = MatchedLandmark(*map_, *last_frame_, i);
      if (lm == nullptr || last_frame_->outlier[0][i] || lm->descriptor.empty()) continue;
      const Eigen::Vector3d p_c = T_c_w * lm->p_w;
      feature::ProjectionQuery q;
      if (!camera_.Project(p_c, &q.uv)) continue;
      q.bearing_c = p_c.normalized();
      q.level = last_set.keypoints[i].level;
      q.angle_deg = last_set.keypoints[i].angle_deg;
      queries.push_back(q);
      query_landmark.push_back(lm->id);
      descriptors.push_back(lm->descriptor);
    }
  }
  stage_counts_.motion_queries = static_cast<int>(queries.size());
  if (queries.empty()) return false;
  feature::ProjectionSearchOptions search;
  search.radius_px = options_.motion_search_radius_px;
  search.ratio = 0.9f;
  for (int attempt = 0; attempt < 2; ++attempt) {
    frame->ResetAssociations();
    const std::vector<feature::Match> matches = feature::SearchByProjection(
        queries, descriptors, frame->features.sets[0], *frame->grids[0], search);
    for (const feature::Match& m : matches) frame->landmarks[0][m.train] = query_landmark[m.query];
    if (static_cast<int>(matches.size()) >= options_.min_motion_matches) break;
    search.radius_px *= 2.0;  // ORB-SLAM widens the window once
  }
  stage_counts_.motion_matches = frame->NumMatchedInliers();
  if (frame->NumMatchedInliers() < options_.min_motion_matches) return false;
  stage_counts_.motion_inliers = OptimizeFramePose(frame);
  return stage_counts_.motion_inliers >= 10;
}

bool Tracking::TrackReferenceKeyframe(Frame* frame) {
  frame->ResetAssociations();
  frame->T_w_b = predicted_ ? predicted_->T_w_b : last_frame_->T_w_b;
  std::shared_lock lock(map_->mutex());
  const map::Keyframe* ref = map_->keyframe(reference_keyframe_);
  if (ref == nullptr) return false;
  feature::MatchOptions match;
  match.ratio = 0.7f;  // ORB-SLAM's SearchByBoW ratio for the reference keyframe
  const std::vector<feature::Match> matches =
      feature::MatchBruteForce(frame->features.sets[0], ref->features.sets[0], match);
  int n = 0;
  for (const feature::Match& m : matches) {
    const map::LandmarkId id = ref->landmarks[0][m.train];
    const map::Landmark* lm = id == map::kNoId ? nullptr : map_->landmark(id);
    if (lm == nullptr || lm->bad) continue;
    frame->landmarks[0][m.query] = id;
    ++n;
  }
  lock.unlock();
  stage_counts_.reference_matches = n;
  if (n < 15) return false;
  stage_counts_.reference_inliers = OptimizeFramePose(frame);
  return stage_counts_.reference_inliers >= 10;
}

std::vector<optimize::PoseObservation> Tracking::FrameObservations(
    Frame* frame, std::vector<std::size_t>* index) {
  std::vector<optimize::PoseObservation> observations;
  std::shared_lock lock(map_->mutex());
  const feature::FeatureSet& set = frame->features.sets[0];
  for (std::size_t i = 0; i < frame->landmarks[0].size(); ++i) {
    const map::Landmark* lm = MatchedLandmark(*map_, *frame, i);
    if (lm == nullptr) {
      frame->landmarks[0][i] = map::kNoId;
      continue;
    }
    optimize::PoseObservation o;
    o.p_w = lm->p_w;
    o.obs.uv = set.keypoints[i].uv;
    o.obs.bearing_c = set.keypoints[i].bearing_c;
    o.obs.sigma = set.keypoints[i].sigma;
    observations.push_back(o);
    index->push_back(i);
  }
  return observations;
}

void Tracking::SetFrameMotion(const Frame& frame,
                              std::vector<optimize::PoseObservation>* observations) {
  if (inertial_ == nullptr || !(line_delay_s_ > 0)) return;
  const std::optional<Eigen::Vector3d> gyro = inertial_->MeanGyro(frame.t_ns);
  if (!gyro) return;
  // Before the IMU is initialised the velocity is unknown (and the map unscaled): the
  // rotation, which dominates the rolling-shutter shift, is still corrected.
  const Eigen::Vector3d v_w = predicted_ ? predicted_->v_w : Eigen::Vector3d::Zero();
  const imu::ImuBias& bias = predicted_ ? predicted_->bias : inertial_->frame_bias();
  const optimize::FrameMotion motion = optimize::FrameMotionOf(frame.T_w_b, *gyro - bias.gyro, v_w);
  for (optimize::PoseObservation& o : *observations) {
    optimize::SetRollingShutter(motion, camera_.height(), line_delay_s_, &o.obs);
  }
}

int Tracking::OptimizeFramePose(Frame* frame) {
  std::vector<std::size_t> index;
  std::vector<optimize::PoseObservation> observations = FrameObservations(frame, &index);
  if (observations.size() < 6) return 0;
  SetFrameMotion(*frame, &observations);
  std::vector<bool> inlier;
  int num_inliers = 0;
  if (predicted_ && reference_state_) {
    // ORB-SLAM3 PoseInertialOptimizationLastKeyFrame: the newest keyframe's state fixed, the
    // IMU since then and the frame's observations.
    optimize::InertialState initial = *predicted_;
    initial.T_w_b = frame->T_w_b;
    const optimize::PoseInertialResult result = inertial_->Refine(
        camera_, T_b_c_, g_w_, *reference_state_, initial, observations, inertial_options_.pose);
    if (result.converged) {
      frame->T_w_b = result.state.T_w_b;
      predicted_ = result.state;  // the next refinement (local map) starts here
    }
    inlier = result.inlier;
    num_inliers = result.num_inliers;
  } else {
    const optimize::PoseOnlyResult result =
        optimize::OptimizePose(camera_, T_b_c_, frame->T_w_b, observations, options_.pose);
    frame->T_w_b = result.T_w_b;
    inlier = result.inlier;
    num_inliers = result.num_inliers;
  }
  for (std::size_t k = 0; k < index.size(); ++k) {
    // Outliers lose their association: the local-map search may find them a better one.
    if (!inlier[k]) frame->landmarks[0][index[k]] = map::kNoId;
    frame->outlier[0][index[k]] = false;
  }
  return num_inliers;
}

int Tracking::TrackLocalMap(Frame* frame) {
  const core::SE3 T_w_c = frame->T_w_b * T_b_c_;
  const core::SE3 T_c_w = T_w_c.Inverse();
  const double cos_max_view = std::cos(options_.max_view_angle_deg * kDegToRad);
  std::vector<feature::ProjectionQuery> queries;
  std::vector<map::LandmarkId> query_landmark;
  cv::Mat descriptors;
  {
    std::shared_lock lock(map_->mutex());
    // Local keyframes: those that see the frame's landmarks, then their best neighbours.
    std::map<map::KeyframeId, int> votes;
    std::vector<map::LandmarkId> matched;
    for (std::size_t i = 0; i < frame->landmarks[0].size(); ++i) {
      const map::Landmark* lm = MatchedLandmark(*map_, *frame, i);
      if (lm == nullptr) continue;
      matched.push_back(lm->id);
      for (const auto& [kf, ref] : lm->observations) ++votes[kf];
    }
    if (votes.empty()) return 0;
    std::vector<map::KeyframeId> local(votes.size());
    std::transform(votes.begin(), votes.end(), local.begin(), [](auto& v) { return v.first; });
    std::stable_sort(local.begin(), local.end(), [&votes](map::KeyframeId a, map::KeyframeId b) {
      return votes[a] > votes[b];
    });
    reference_keyframe_ = local.front();
    std::set<map::KeyframeId> local_set(local.begin(), local.end());
    for (std::size_t k = 0;
         k < local.size() && static_cast<int>(local_set.size()) < options_.max_local_keyframes;
         ++k) {
      const map::Keyframe* kf = map_->keyframe(local[k]);
      if (kf == nullptr) continue;
      for (map::KeyframeId n : kf->BestCovisible(10)) {
        if (local_set.insert(n).second) local.push_back(n);
        if (static_cast<int>(local_set.size()) >= options_.max_local_keyframes) break;
      }
    }
    // The local keyframes' landmarks not matched yet, ascending by id. Sorted vectors, not
    // sets: a local map holds ~20 keyframes of ~1000 landmarks each, mostly shared.
    const std::vector<map::LandmarkId> seen =
        map_->LandmarksOf(std::vector<map::KeyframeId>(local_set.begin(), local_set.end()));
    std::sort(matched.begin(), matched.end());
    std::vector<map::LandmarkId> candidates;
    candidates.reserve(seen.size());
    std::set_difference(seen.begin(), seen.end(), matched.begin(), matched.end(),
                        std::back_inserter(candidates));
    queries.reserve(candidates.size());
    query_landmark.reserve(candidates.size());
    for (map::LandmarkId id : candidates) {
      const map::Landmark* lm = map_->landmark(id);
      if (lm == nullptr || lm->bad || lm->descriptor.empty()) continue;
      const Eigen::Vector3d p_c = T_c_w * lm->p_w;
      const double distance = p_c.norm();
      if (distance < 0.8 * lm->min_distance || distance > 1.2 * lm->max_distance) continue;
      const Eigen::Vector3d view_w = (lm->p_w - T_w_c.translation()) / distance;
      if (view_w.dot(lm->mean_view_w) < cos_max_view) continue;
      feature::ProjectionQuery q;
      if (!camera_.Project(p_c, &q.uv)) continue;
      q.bearing_c = p_c / distance;
      q.level =
          lm->PredictLevel(distance, map_->options().scale_factor, map_->options().num_levels);
      queries.push_back(q);
      query_landmark.push_back(id);
      descriptors.push_back(lm->descriptor);
    }
  }
  if (!queries.empty()) {
    feature::ProjectionSearchOptions search;
    search.radius_px = options_.local_map_search_radius_px;
    search.ratio = options_.local_map_ratio;
    const std::vector<feature::Match> matches = feature::SearchByProjection(
        queries, descriptors, frame->features.sets[0], *frame->grids[0], search);
    for (const feature::Match& m : matches) {
      if (frame->landmarks[0][m.train] == map::kNoId) {
        frame->landmarks[0][m.train] = query_landmark[m.query];
      }
    }
    std::unique_lock lock(map_->mutex());
    for (map::LandmarkId id : query_landmark) {
      if (map::Landmark* lm = map_->mutable_landmark(id)) ++lm->visible_count;
    }
  }
  const int inliers = OptimizeFramePose(frame);
  std::unique_lock lock(map_->mutex());
  for (map::LandmarkId id : frame->landmarks[0]) {
    if (id == map::kNoId) continue;
    if (map::Landmark* lm = map_->mutable_landmark(id)) ++lm->found_count;
  }
  return inliers;
}

bool Tracking::NeedNewKeyframe(const Frame& frame, int inliers) {
  if (inliers <= options_.min_keyframe_inliers) return false;
  const std::size_t gap = frame.image_index - last_keyframe_image_;
  const bool idle = mapping_->Idle();
  bool c1a = gap >= static_cast<std::size_t>(options_.max_keyframe_gap);
  if (frame.image_index - init_image_ <= static_cast<std::size_t>(options_.startup_frames) &&
      gap >= static_cast<std::size_t>(options_.startup_keyframe_gap)) {
    c1a = true;
  }
  if (inertial_ != nullptr) {
    // Visual-inertial: short preintegrations (ORB-SLAM3 inserts after 0.5 s whatever the
    // visual test says), and dense keyframes until the IMU is initialised, which needs
    // InertialInitOptions::min_keyframes of them within its first seconds.
    bool imu_ready;
    {
      std::shared_lock lock(map_->mutex());
      imu_ready = map_->imu_initialized();
    }
    const double dt_s = 1e-9 * static_cast<double>(frame.t_ns - last_keyframe_t_ns_);
    c1a = c1a || dt_s >= (imu_ready ? inertial_options_.max_keyframe_gap_s
                                    : inertial_options_.keyframe_interval_before_init_s);
  }
  const bool c1b = gap >= static_cast<std::size_t>(options_.min_keyframe_gap) && idle;
  bool wanted = c1a;  // a panorama may track its reference for long: the gap alone suffices
  if (!wanted && c1b) {
    std::shared_lock lock(map_->mutex());
    const int min_obs = map_->num_keyframes() <= 2 ? 2 : 3;
    const int reference_tracked =
        static_cast<int>(map_->LandmarksOf(reference_keyframe_, min_obs).size());
    // ORB-SLAM's c2: the frame sees noticeably less than its reference, yet enough to anchor.
    wanted = inliers < options_.keyframe_ratio * reference_tracked;
  }
  if (!wanted) return false;
  if (idle) return true;
  mapping_->InterruptBA();
  return mapping_->queued() < static_cast<std::size_t>(options_.max_queued_keyframes);
}

map::KeyframeId Tracking::InsertKeyframe(const Frame& frame) {
  auto kf = std::make_unique<map::Keyframe>();
  kf->t_ns = frame.t_ns;
  kf->image_index = frame.image_index;
  kf->T_w_b = frame.T_w_b;
  kf->features = frame.features;
  kf->grids = frame.grids;
  if (inertial_ == nullptr) return map_->AddKeyframe(std::move(kf));
  // The inertial chain: this keyframe follows the newest one, with the IMU since it.
  inertial_->AdvanceTo(frame.t_ns);
  kf->inertial = inertial_->MakeKeyframeInertial();
  if (const std::optional<Eigen::Vector3d> gyro = inertial_->MeanGyro(frame.t_ns)) {
    kf->inertial->gyro_b = *gyro;
  }
  const map::KeyframeId previous = kf->inertial->previous;
  const map::KeyframeId id = map_->AddKeyframe(std::move(kf));
  if (map::Keyframe* prev = map_->mutable_keyframe(previous); prev != nullptr && prev->inertial) {
    prev->inertial->next = id;
  }
  inertial_->OnKeyframe(id, frame.t_ns, frame.T_w_b);
  return id;
}

map::KeyframeId Tracking::CreateKeyframe(const Frame& frame) {
  map::KeyframeId id;
  {
    std::unique_lock lock(map_->mutex());
    id = InsertKeyframe(frame);
    for (std::size_t i = 0; i < frame.landmarks[0].size(); ++i) {
      const map::LandmarkId lm = frame.landmarks[0][i];
      if (lm == map::kNoId || map_->landmark(lm) == nullptr) continue;
      if (map_->landmark(lm)->observations.count(id)) continue;
      map_->AddObservation(lm, id, {0, static_cast<int>(i)});
    }
  }
  mapping_->Submit(id, frame.t_ns);
  reference_keyframe_ = id;
  last_keyframe_image_ = frame.image_index;
  last_keyframe_t_ns_ = frame.t_ns;
  return id;
}

}  // namespace panoair::slam
