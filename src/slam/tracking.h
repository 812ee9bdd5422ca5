#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "camera/equirectangular.h"
#include "core/se3.h"
#include "feature/matcher_projection.h"
#include "map/map.h"
#include "optimize/pose_only.h"
#include "slam/frame.h"
#include "slam/inertial_options.h"
#include "slam/inertial_tracker.h"
#include "slam/initializer.h"
#include "slam/vi_initializer.h"

namespace panoair::slam {

class MappingStage;

/// Options of Tracking; defaults after ORB-SLAM's monocular tracker (Mur-Artal et al. 2015).
struct TrackingOptions {
  /// Radius of the motion-model search for the last frame's landmarks (ORB-SLAM mono: 15),
  /// doubled when too few matches come back.
  double motion_search_radius_px = 15.0;
  int min_motion_matches = 20;
  /// Radius factor of the local-map search (ORB-SLAM: 4 at th = 1), grown by the level.
  double local_map_search_radius_px = 4.0;
  float local_map_ratio = 0.8f;
  int max_local_keyframes = 80;
  /// Landmarks seen at more than this angle from their mean viewing direction are not
  /// searched (ORB-SLAM: 60 deg).
  double max_view_angle_deg = 60.0;
  /// Tracking is lost below this many inliers after the local-map search (ORB-SLAM: 30).
  int min_inliers = 30;
  /// Keyframe decision (ORB-SLAM's NeedNewKeyFrame, c1 and c2): a keyframe is wanted when the
  /// frame tracks fewer than keyframe_ratio of the reference keyframe's well-observed
  /// landmarks with more than min_keyframe_inliers (c2), and either max_keyframe_gap frames
  /// have passed or min_keyframe_gap have and local mapping is idle (c1). A panorama keeps
  /// seeing most of its reference's landmarks, so ORB-SLAM's 0.9 with no gap makes a keyframe
  /// of every other frame; 0.75 and a 5-frame gap make one of about 17 and a lower ATE
  /// (docs/BENCHMARKS.md measures the choice).
  double keyframe_ratio = 0.75;
  int min_keyframe_inliers = 15;
  int min_keyframe_gap = 5;
  int max_keyframe_gap = 30;
  /// While local mapping is busy a wanted keyframe is inserted only when fewer than this many
  /// wait in its queue (ORB-SLAM: 3); the busy mapping's BA is interrupted either way.
  int max_queued_keyframes = 3;
  /// Threaded: before each frame, tracking waits while max_queued_keyframes keyframes are
  /// pending in local mapping, so it has room for the keyframes it wants. Off (ORB-SLAM), a
  /// tracker that outruns local mapping goes on without them. Off by default: on seq09 at
  /// --stride 3 with a render beside it, on kept one map where off made two, but SE3 ATE was
  /// 3.6 m (idle: 0.5-0.7 m); idle, it was no better than off (docs/BENCHMARKS.md, session 15).
  bool waits_for_mapping = false;
  /// For this many frames after the two-view initialisation a keyframe every
  /// startup_keyframe_gap frames (c1 alone): the young map's landmarks are uncertain, and a
  /// frame's pose is stored relative to its keyframe, so frames that are keyframes get the
  /// local BA's corrections (the largest errors of a run were otherwise its first second's).
  int startup_frames = 30;
  int startup_keyframe_gap = 2;
  optimize::PoseOnlyOptions pose;
  InitializerOptions initializer;
  void Check() const;
};

enum class TrackingState { kNotInitialized, kOk, kLost };
const char* ToString(TrackingState state);

/// What Tracking did with one frame.
struct TrackingResult {
  TrackingState state = TrackingState::kNotInitialized;
  bool new_keyframe = false;
  bool initialized_now = false;
  int inliers = 0;
  std::optional<core::SE3> T_w_b;  ///< set when the frame was tracked
  /// Visual-inertial mode: the frame kept its IMU prediction because too few inliers
  /// supported it (dead reckoning, at most InertialOptions::dead_reckoning_s).
  bool dead_reckoning = false;
  /// The newest keyframe and its pose when the frame's tracking began (the prediction's
  /// reference): the map the frame was tracked in. On its thread, local mapping may move the
  /// keyframe before the caller reads the map again.
  map::KeyframeId newest_keyframe = map::kNoId;
  std::optional<core::SE3> T_w_newest_keyframe;
};

/// Monocular panoramic tracking in the caller's thread (ORB-SLAM's Tracking, on the sphere):
/// two-view initialisation, motion-model prediction and projection search against the last
/// frame, then against the local map, pose-only optimisation with the Huber-robust,
/// sigma-weighted ERP residual, and the keyframe decision. New keyframes go to the
/// MappingStage (its queue, or inline in sequential mode).
class Tracking {
 public:
  /// T_b_c is the mount used by the optimisation (the monocular system drops its lever arm,
  /// which is not observable without metric scale).
  Tracking(map::Map* map, MappingStage* mapping, const camera::Equirectangular& camera,
           const core::SE3& T_b_c, const TrackingOptions& options);

  /// Tracks one frame (features extracted, associations reset).
  TrackingResult Track(Frame* frame);

  /// Visual-inertial mode (Campos et al., ORB-SLAM3, 2021): `inertial` (owned by the caller)
  /// keeps the keyframes' preintegration chain from now on, and once the map's IMU is
  /// initialised each frame is predicted by the IMU from the previous frame's state or the
  /// newest keyframe's (InertialTracker::Predict) and refined by the visual-inertial pose
  /// optimisation. line_delay_s > 0 predicts the observations with the
  /// rolling-shutter model. Call before the first frame.
  void EnableInertial(InertialTracker* inertial, const InertialOptions& options,
                      const Eigen::Vector3d& g_w, double line_delay_s);
  /// The mount the optimisation uses (the VI initialisation switches to the full T_b_c).
  void SetMount(const core::SE3& T_b_c) { T_b_c_ = T_b_c; }
  /// The map moved (ViInitializer::Apply): the last frame and the motion model follow.
  void OnMapTransformed(const MapTransform& transform);

  TrackingState state() const { return state_; }
  /// Forget the map's frames: the next frame starts a new initialisation.
  void Reset();

 private:
  TrackingResult TryInitialize(Frame* frame);
  bool TrackWithMotionModel(Frame* frame);
  bool TrackReferenceKeyframe(Frame* frame);
  int TrackLocalMap(Frame* frame);
  int OptimizeFramePose(Frame* frame);
  bool NeedNewKeyframe(const Frame& frame, int inliers);
  map::KeyframeId CreateKeyframe(const Frame& frame);
  map::KeyframeId InsertKeyframe(const Frame& frame);
  /// The observations of the frame's matched landmarks for pose optimisation (with the
  /// rolling-shutter motion of the frame when enabled); `index` receives their keypoints.
  std::vector<optimize::PoseObservation> FrameObservations(Frame* frame,
                                                           std::vector<std::size_t>* index);
  /// The frame's angular rate (gyro minus bias) and velocity for the rolling-shutter model.
  void SetFrameMotion(const Frame& frame, std::vector<optimize::PoseObservation>* observations);

  map::Map* map_;
  MappingStage* mapping_;
  camera::Equirectangular camera_;
  core::SE3 T_b_c_;
  TrackingOptions options_;
  Initializer initializer_;

  TrackingState state_ = TrackingState::kNotInitialized;
  std::optional<Frame> init_reference_;
  std::optional<Frame> last_frame_;
  /// Body motion from the previous to the last frame, T_prev_last (constant-velocity model).
  std::optional<core::SE3> velocity_;
  map::KeyframeId reference_keyframe_ = map::kNoId;
  std::size_t last_keyframe_image_ = 0;
  std::size_t init_image_ = 0;  ///< image index at which the map was initialised

  // Visual-inertial mode (null / unused otherwise).
  InertialTracker* inertial_ = nullptr;
  InertialOptions inertial_options_;
  Eigen::Vector3d g_w_ = Eigen::Vector3d(0, 0, -9.81);
  double line_delay_s_ = 0.0;
  /// The current frame's IMU prediction and its state estimate as the pose optimisations
  /// refine it (set once the map's IMU is initialised).
  std::optional<optimize::InertialState> predicted_;
  std::optional<optimize::InertialState> reference_state_;
  /// What the stages of the current frame found, for the debug log of a failed frame.
  struct StageCounts {
    int motion_queries = 0, motion_matches = 0, motion_inliers = 0;
    int reference_matches = 0, reference_inliers = 0;
  };
  StageCounts stage_counts_;
  core::TimestampNs last_good_t_ns_ = 0;  ///< last frame tracked with enough inliers
  core::TimestampNs last_keyframe_t_ns_ = 0;
};

}  // namespace panoair::slam
