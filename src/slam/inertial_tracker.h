#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <vector>

#include "camera/equirectangular.h"
#include "core/se3.h"
#include "core/time.h"
#include "imu/noise_model.h"
#include "imu/preintegration.h"
#include "map/map.h"
#include "optimize/pose_inertial.h"
#include "slam/imu_buffer.h"

namespace panoair::slam {

/// What a frame's VI pose optimisation refers to once the IMU is initialised
/// (InertialOptions::frame_reference).
enum class FrameReference {
  /// The newest keyframe, held fixed (ORB-SLAM3's PoseInertialOptimizationLastKeyFrame).
  kKeyframe,
  /// The previous frame under its prior while local mapping has not yet changed the newest
  /// keyframe (a keyframe is then only a copy of a tracked frame); the keyframe, held fixed,
  /// from the frame after its local BA until the next keyframe.
  kLastFrameUntilMapped,
  /// The previous frame under its prior while the newest keyframe stays as tracking last saw
  /// it; after each change (its BA, a map transform) one frame against it (ORB-SLAM3).
  kLastFrame,
};

/// The IMU side of tracking (Campos et al., ORB-SLAM3, T-RO 2021, Sec. VI-A): the IMU
/// preintegrated from the newest keyframe and from the previous frame to the current frame,
/// the prediction of the frame's state from the previous frame's or the keyframe's, the
/// visual-inertial refinement of that state (with the previous frame under its prior, or
/// against the keyframe held fixed), and the inertial part of each new keyframe (its
/// preintegration from the previous keyframe, velocity, bias).
///
/// Before the map's IMU is initialised only the keyframe chain is kept (velocities zero, bias
/// at its prior): the inertial-only initialisation needs the preintegrations between the
/// keyframes. Not thread-safe; Tracking's thread owns it.
class InertialTracker {
 public:
  InertialTracker(const imu::NoiseParams& noise, const ImuBuffer* buffer);

  /// Extends the preintegration from the newest keyframe to t_ns (a new frame's time). False
  /// when the IMU does not cover the interval (the frame is then tracked visually only).
  bool AdvanceTo(core::TimestampNs t_ns);

  /// The inertial state of a keyframe made from the current frame (at the time of the last
  /// AdvanceTo): linked to the previous keyframe with the preintegration since it. Then call
  /// OnKeyframe with the id the map gave it.
  map::KeyframeInertial MakeKeyframeInertial() const;
  /// The keyframe `id` (at t_ns, pose T_w_b, made by MakeKeyframeInertial) is the newest:
  /// preintegration restarts from it, at the bias of the frame's estimate. Its state is the
  /// frame's, so the frame-to-frame optimisation goes on (ORB-SLAM3: until the map changes).
  void OnKeyframe(map::KeyframeId id, core::TimestampNs t_ns, const core::SE3& T_w_b);

  /// The current frame's state predicted by the IMU (Preintegrated::Predict), and the choice
  /// of the reference the frame is optimised against (ORB-SLAM3 PredictStateIMU): the previous
  /// frame's state when `mode` allows it (FrameReference) and that frame left a prior;
  /// otherwise the newest keyframe's state in the map (pose, velocity and bias as the local BA
  /// left them). nullopt before the IMU is initialised, or without coverage. The caller holds
  /// map.mutex() (shared).
  std::optional<optimize::InertialState> Predict(const map::Map& map, const Eigen::Vector3d& g_w,
                                                 FrameReference mode);

  /// Refines the current frame's state with the matched observations against the reference
  /// Predict chose: the newest keyframe's state held fixed (`reference`, read under the lock;
  /// optimize::OptimizePoseInertial) or the previous frame's under its prior
  /// (optimize::OptimizePoseInertialFromFrame). The caller holds no lock. Stores a converged
  /// result as the frame's estimate and as the prior the next frame may start from.
  optimize::PoseInertialResult Refine(const camera::Equirectangular& camera, const core::SE3& T_b_c,
                                      const Eigen::Vector3d& g_w,
                                      const optimize::InertialState& reference,
                                      const optimize::InertialState& initial,
                                      const std::vector<optimize::PoseObservation>& observations,
                                      const optimize::PoseInertialOptions& options);

  /// The newest keyframe's state from the map; nullopt when it has no inertial part.
  std::optional<optimize::InertialState> KeyframeState(const map::Map& map) const;

  /// Sets the frame's estimate (velocity and bias) from outside, e.g. a purely visual pose
  /// after the IMU init (velocity from the prediction).
  void SetFrameEstimate(const Eigen::Vector3d& v_w, const imu::ImuBias& bias);
  const Eigen::Vector3d& frame_velocity() const { return frame_v_w_; }
  const imu::ImuBias& frame_bias() const { return frame_bias_; }
  /// Sets the bias the next preintegrations are linearised at (after the IMU init or a map
  /// transform); the previous frame's prior, in the old world, is dropped.
  void SetBias(const imu::ImuBias& bias);
  /// The current frame is done (at t_ns): the next frame's IMU is integrated from it, and,
  /// when `tracked` (the frame kept an optimised pose), it may be the next frame's reference.
  void OnFrameDone(core::TimestampNs t_ns, bool tracked);

  /// Mean raw gyro reading over the image's exposure around t_ns (rad/s, bias not removed).
  std::optional<Eigen::Vector3d> MeanGyro(core::TimestampNs t_ns) const;

  /// Whether the last Predict chose the previous frame as the reference (else the keyframe).
  bool uses_last_frame() const { return use_last_frame_; }
  map::KeyframeId keyframe() const { return keyframe_; }
  bool has_preintegration() const { return from_keyframe_ != nullptr; }
  /// Forget the chain (a new map starts).
  void Reset();

 private:
  imu::NoiseParams noise_;
  const ImuBuffer* buffer_;
  map::KeyframeId keyframe_ = map::kNoId;
  core::TimestampNs keyframe_t_ns_ = 0;
  core::TimestampNs frame_t_ns_ = 0;
  /// Newest keyframe -> current frame; null before the first keyframe or when the IMU did not
  /// cover the interval.
  std::shared_ptr<imu::Preintegrated> from_keyframe_;
  Eigen::Vector3d frame_v_w_ = Eigen::Vector3d::Zero();
  imu::ImuBias frame_bias_;
  /// Previous frame -> current frame, integrated up to from_frame_t_ns_; null when not covered.
  std::shared_ptr<imu::Preintegrated> from_frame_;
  core::TimestampNs from_frame_t_ns_ = 0;
  /// The previous frame's optimised state and information; the current frame's, once Refine
  /// converged.
  std::optional<optimize::InertialPrior> previous_frame_;
  std::optional<optimize::InertialPrior> current_frame_;
  /// The newest keyframe's state as tracking last read or made it: a difference means local
  /// mapping (or a map transform) changed it.
  std::optional<optimize::InertialState> seen_keyframe_state_;
  /// Local mapping changed the newest keyframe since tracking made it.
  bool keyframe_mapped_ = false;
  bool use_last_frame_ = false;
};

}  // namespace panoair::slam
