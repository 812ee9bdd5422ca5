#pragma once

#include <map>
#include <memory>
#include <shared_mutex>
#include <vector>

#include "core/so3.h"
#include "map/ids.h"
#include "map/keyframe.h"
#include "map/landmark.h"

namespace panoair::map {

struct MapOptions {
  /// Two keyframes are covisible neighbours when they share at least this many landmarks
  /// (ORB-SLAM: 15); a keyframe with no such neighbour keeps its single best one.
  int covisibility_threshold = 15;
  double scale_factor = 1.2;  ///< of the ORB pyramid, for the landmarks' distance range
  int num_levels = 8;
};

/// The only owner of keyframes and landmarks (architecture.md). Ids are never reused.
///
/// Not internally synchronised: threads take mutex() (shared for reading, unique for
/// writing) around each use, so one caller can make several calls atomically. Containers are
/// ordered by id, so every iteration order, and with it every result, is reproducible.
/// Sorts ids ascending and removes duplicates, as std::sort then std::unique do, in linear
/// time when they span a range not much larger than their count.
void SortUniqueIds(std::vector<LandmarkId>* ids);

class Map {
 public:
  explicit Map(const MapOptions& options = {}) : options_(options) {}
  Map(const Map&) = delete;
  Map& operator=(const Map&) = delete;

  std::shared_mutex& mutex() const { return mutex_; }
  const MapOptions& options() const { return options_; }

  /// Takes ownership; assigns the id and sizes the landmark table to the features.
  KeyframeId AddKeyframe(std::unique_ptr<Keyframe> keyframe);
  /// A new landmark observed by `keyframe` at `ref`; its descriptor and ranges are set.
  LandmarkId AddLandmark(const Eigen::Vector3d& p_w, KeyframeId keyframe, FeatureRef ref);

  /// Links landmark and keypoint (replacing what the keypoint saw before).
  void AddObservation(LandmarkId landmark, KeyframeId keyframe, FeatureRef ref);
  /// Unlinks; returns the landmark's remaining number of observations.
  int EraseObservation(LandmarkId landmark, KeyframeId keyframe);
  /// Removes a landmark and every keypoint's link to it.
  void EraseLandmark(LandmarkId landmark);
  /// Landmark fusion: the observations of `from` move to `into` (where a keyframe sees both,
  /// it keeps `into`), then `from` is erased.
  void ReplaceLandmark(LandmarkId from, LandmarkId into);
  /// Removes a keyframe from the landmarks, the covisibility graph and the spanning tree; its
  /// children are re-attached to its parent. The first keyframe is never erased.
  ///
  /// Visual-inertial mode: the inertial chain stays intact (ORB-SLAM3 KeyFrame::SetBadFlag):
  /// the previous and next keyframes in time are linked to each other, and the next one's
  /// from_previous becomes the preintegration of both intervals (Preintegrated::MergePrevious
  /// on a copy, reintegrated at the next keyframe's linearisation bias). When the erased
  /// keyframe starts the chain, the next one starts it instead (no preintegration).
  void EraseKeyframe(KeyframeId keyframe);

  /// Erases every keyframe and landmark (a tracking reset); ids keep counting up. Resets
  /// imu_initialized().
  void Clear();

  /// Moves the whole map into a new world N related to the current one W by a rotation and a
  /// scale, p_N = scale R_new_old p_W (ORB-SLAM3 Map::ApplyScaledRotation with bScaledVel; the
  /// visual-inertial initialisation passes R_wg^T and its scale). Changed:
  ///   keyframe poses      R_N_b = R_new_old R_W_b,  p_N = scale R_new_old p_W;
  ///   landmarks           p_N = scale R_new_old p_W, the mean viewing direction rotated, the
  ///                       distance range scaled;
  ///   keyframe velocities v_N = scale R_new_old v_W (inertial->v_w, where present);
  ///   erased keyframes    their poses relative to their neighbours keep their rotations,
  ///                       their translations are scaled, so KeyframePose follows.
  /// Unchanged: biases and preintegrations (metric, body frame). Velocities that the caller
  /// already has metric in N (the initialiser's output) are set after this call. With a
  /// camera lever arm the camera centres move by (scale - 1) R t_b_c from the similarity of
  /// the body poses; the VI BA that follows absorbs it.
  void ApplyScaledRotation(const core::SO3& R_new_old, double scale);

  /// Moves every keyframe's body frame by the same rigid offset, T_w_b <- T_w_b T_old_new
  /// (landmarks stay): the visual-inertial initialisation moves the body origin from the
  /// monocular map's camera centre to the IMU's. Erased keyframes' relative poses follow.
  /// Velocities are left as they are (the offset's rotational term, omega x t, is the VI BA's).
  void TransformBodyFrames(const core::SE3& T_old_new);

  /// Whether the IMU is initialised: the map is gravity-aligned and metric.
  bool imu_initialized() const { return imu_initialized_; }
  void set_imu_initialized(bool initialized) { imu_initialized_ = initialized; }

  /// Recomputes the distinctive descriptor, the mean viewing direction and distance range.
  void UpdateLandmarkAppearance(LandmarkId landmark);
  /// Recomputes `keyframe`'s covisibility edges (both directions) from the landmarks it
  /// shares; sets its parent to its strongest earlier neighbour when it has none.
  void UpdateConnections(KeyframeId keyframe);

  const Keyframe* keyframe(KeyframeId id) const;
  Keyframe* mutable_keyframe(KeyframeId id);
  const Landmark* landmark(LandmarkId id) const;
  Landmark* mutable_landmark(LandmarkId id);

  std::size_t num_keyframes() const { return keyframes_.size(); }
  std::size_t num_landmarks() const { return landmarks_.size(); }
  const std::map<KeyframeId, std::unique_ptr<Keyframe>>& keyframes() const { return keyframes_; }
  const std::map<LandmarkId, std::unique_ptr<Landmark>>& landmarks() const { return landmarks_; }
  /// Landmarks of `keyframe` (each once) observed by at least min_observations keyframes.
  std::vector<LandmarkId> LandmarksOf(KeyframeId keyframe, int min_observations = 1) const;
  /// Landmarks of any of `keyframes`, ascending by id, each once, observed by at least
  /// min_observations keyframes.
  std::vector<LandmarkId> LandmarksOf(const std::vector<KeyframeId>& keyframes,
                                      int min_observations = 1) const;
  /// Body pose of a keyframe, also after it was erased, so that frames that referenced it
  /// follow every later correction of the map. An erased keyframe keeps its pose relative to
  /// its neighbours in time then (the older and the newer keyframe) and is interpolated between
  /// the two by its time. ORB-SLAM hangs it on its spanning-tree parent instead, often the
  /// keyframe sharing the most points, a second or more back: when the first VI BA bends the
  /// map, every frame of such a keyframe moves rigidly with that far keyframe (0.2-0.5 m off on
  /// the night_very_dark flight at --stride 3). Throws std::out_of_range for an id the map
  /// never had.
  core::SE3 KeyframePose(KeyframeId id) const;
  KeyframeId first_keyframe() const { return first_keyframe_; }
  KeyframeId last_keyframe() const { return last_keyframe_; }

 private:
  /// EraseKeyframe's inertial part: links the neighbours in time around `erased`.
  void RelinkInertialChain(const Keyframe& erased);

  MapOptions options_;
  mutable std::shared_mutex mutex_;
  std::map<KeyframeId, std::unique_ptr<Keyframe>> keyframes_;
  std::map<LandmarkId, std::unique_ptr<Landmark>> landmarks_;
  /// landmark_index_[id]: the landmark of landmarks_ with that id, null once erased. Ids are
  /// dense (next_landmark_id_), so this turns the tree search of the hottest lookup of
  /// tracking and mapping into an array access (6.5 % of a VI run's CPU, perf).
  std::vector<Landmark*> landmark_index_;
  /// Where an erased keyframe is: relative to the keyframes next to it in time when it was
  /// erased (either may be missing, not both). Those may be erased later, never earlier.
  struct ErasedKeyframe {
    KeyframeId older = kNoId;
    KeyframeId newer = kNoId;
    core::SE3 T_older_erased;
    core::SE3 T_newer_erased;
    /// (t_erased - t_older) / (t_newer - t_older): the weight of the newer keyframe.
    double newer_weight = 0.0;
  };
  /// The pose of an erased keyframe from its neighbours' poses (live or resolved).
  static core::SE3 ErasedPose(const ErasedKeyframe& erased, const core::SE3* T_w_older,
                              const core::SE3* T_w_newer);
  std::map<KeyframeId, ErasedKeyframe> erased_;
  KeyframeId next_keyframe_id_ = 0;
  LandmarkId next_landmark_id_ = 0;
  KeyframeId first_keyframe_ = kNoId;
  KeyframeId last_keyframe_ = kNoId;
  bool imu_initialized_ = false;
};

}  // namespace panoair::map
