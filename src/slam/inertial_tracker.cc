#include "slam/inertial_tracker.h"

namespace panoair::slam {

InertialTracker::InertialTracker(const imu::NoiseParams& noise, const ImuBuffer* buffer)
    : noise_(noise), buffer_(buffer) {}

void InertialTracker::Reset() {
  keyframe_ = map::kNoId;
  keyframe_t_ns_ = frame_t_ns_ = 0;
  from_keyframe_.reset();
  frame_v_w_.setZero();
  frame_bias_ = imu::ImuBias();
  from_frame_.reset();
  from_frame_t_ns_ = 0;
  previous_frame_.reset();
  current_frame_.reset();
  seen_keyframe_state_.reset();
  keyframe_mapped_ = false;
  use_last_frame_ = false;
}

namespace {

bool SameState(const optimize::InertialState& a, const optimize::InertialState& b) {
  return a.T_w_b.translation() == b.T_w_b.translation() &&
         a.T_w_b.so3().quaternion().coeffs() == b.T_w_b.so3().quaternion().coeffs() &&
         a.v_w == b.v_w && a.bias.gyro == b.bias.gyro && a.bias.accel == b.bias.accel;
}

}  // namespace

bool InertialTracker::AdvanceTo(core::TimestampNs t_ns) {
  if (from_frame_ != nullptr && t_ns > from_frame_t_ns_) {
    if (buffer_->IntegrateInto(from_frame_t_ns_, t_ns, from_frame_.get())) {
      from_frame_t_ns_ = t_ns;
    } else {
      from_frame_.reset();
    }
  }
  if (keyframe_ == map::kNoId) {
    frame_t_ns_ = t_ns;
    return false;
  }
  if (from_keyframe_ == nullptr) return false;  // the chain broke for this keyframe
  const core::TimestampNs from = frame_t_ns_;
  if (t_ns <= from) return true;
  if (!buffer_->IntegrateInto(from, t_ns, from_keyframe_.get())) {
    from_keyframe_.reset();
    return false;
  }
  frame_t_ns_ = t_ns;
  return true;
}

map::KeyframeInertial InertialTracker::MakeKeyframeInertial() const {
  map::KeyframeInertial inertial;
  inertial.v_w = frame_v_w_;
  inertial.bias = frame_bias_;
  inertial.previous = from_keyframe_ ? keyframe_ : map::kNoId;
  if (from_keyframe_) {
    inertial.from_previous = std::make_shared<const imu::Preintegrated>(*from_keyframe_);
  }
  return inertial;
}

void InertialTracker::OnKeyframe(map::KeyframeId id, core::TimestampNs t_ns,
                                 const core::SE3& T_w_b) {
  keyframe_ = id;
  keyframe_t_ns_ = frame_t_ns_ = t_ns;
  from_keyframe_ = std::make_shared<imu::Preintegrated>(frame_bias_, noise_);
  optimize::InertialState made;  // what MakeKeyframeInertial gave the keyframe
  made.T_w_b = T_w_b;
  made.v_w = frame_v_w_;
  made.bias = frame_bias_;
  seen_keyframe_state_ = made;
  keyframe_mapped_ = false;
}

std::optional<optimize::InertialState> InertialTracker::KeyframeState(const map::Map& map) const {
  const map::Keyframe* kf = map.keyframe(keyframe_);
  if (kf == nullptr || !kf->inertial) return std::nullopt;
  optimize::InertialState state;
  state.T_w_b = kf->T_w_b;
  state.v_w = kf->inertial->v_w;
  state.bias = kf->inertial->bias;
  return state;
}

std::optional<optimize::InertialState> InertialTracker::Predict(const map::Map& map,
                                                                const Eigen::Vector3d& g_w,
                                                                FrameReference mode) {
  use_last_frame_ = false;
  if (!map.imu_initialized() || from_keyframe_ == nullptr) return std::nullopt;
  const std::optional<optimize::InertialState> keyframe = KeyframeState(map);
  if (!keyframe) return std::nullopt;
  // ORB-SLAM3 re-anchors on the keyframe whenever its map changed; here the change that matters
  // is the newest keyframe's, by its local BA or a map transform.
  const bool keyframe_changed =
      !seen_keyframe_state_ || !SameState(*seen_keyframe_state_, *keyframe);
  seen_keyframe_state_ = *keyframe;
  keyframe_mapped_ = keyframe_mapped_ || keyframe_changed;
  const bool from_last_frame = (mode == FrameReference::kLastFrame && !keyframe_changed) ||
                               (mode == FrameReference::kLastFrameUntilMapped && !keyframe_mapped_);
  use_last_frame_ = from_last_frame && previous_frame_.has_value() && from_frame_ != nullptr;
  const optimize::InertialState& reference = use_last_frame_ ? previous_frame_->state : *keyframe;
  const imu::Preintegrated& since_reference = use_last_frame_ ? *from_frame_ : *from_keyframe_;
  imu::NavState nav;
  nav.R_w_b = reference.T_w_b.so3();
  nav.p_w = reference.T_w_b.translation();
  nav.v_w = reference.v_w;
  const imu::NavState predicted = since_reference.Predict(nav, g_w, reference.bias);
  optimize::InertialState state;
  state.T_w_b = core::SE3(predicted.R_w_b, predicted.p_w);
  state.v_w = predicted.v_w;
  state.bias = reference.bias;
  return state;
}

optimize::PoseInertialResult InertialTracker::Refine(
    const camera::Equirectangular& camera, const core::SE3& T_b_c, const Eigen::Vector3d& g_w,
    const optimize::InertialState& reference, const optimize::InertialState& initial,
    const std::vector<optimize::PoseObservation>& observations,
    const optimize::PoseInertialOptions& options) {
  const optimize::PoseInertialResult result =
      use_last_frame_
          ? optimize::OptimizePoseInertialFromFrame(camera, T_b_c, g_w, *previous_frame_,
                                                    from_frame_, initial, observations, options)
          : optimize::OptimizePoseInertial(camera, T_b_c, g_w, reference, from_keyframe_, initial,
                                           observations, options);
  if (result.converged) {
    SetFrameEstimate(result.state.v_w, result.state.bias);
    current_frame_ = optimize::InertialPrior{result.state, result.information};
  }
  return result;
}

void InertialTracker::OnFrameDone(core::TimestampNs t_ns, bool tracked) {
  previous_frame_ = tracked ? current_frame_ : std::nullopt;
  current_frame_.reset();
  from_frame_ = std::make_shared<imu::Preintegrated>(frame_bias_, noise_);
  from_frame_t_ns_ = t_ns;
}

std::optional<Eigen::Vector3d> InertialTracker::MeanGyro(core::TimestampNs t_ns) const {
  // +-12.5 ms: the rolling-shutter readout of the spec's camera (25 ms over the rows).
  return buffer_->MeanGyro(t_ns, 12'500'000);
}

void InertialTracker::SetFrameEstimate(const Eigen::Vector3d& v_w, const imu::ImuBias& bias) {
  frame_v_w_ = v_w;
  frame_bias_ = bias;
}

void InertialTracker::SetBias(const imu::ImuBias& bias) {
  frame_bias_ = bias;
  if (from_keyframe_) from_keyframe_->Reintegrate(bias);
  if (from_frame_) from_frame_->Reintegrate(bias);
  // The map moved (SetBias follows a map transform): the frames' states are in the old world.
  previous_frame_.reset();
  current_frame_.reset();
}

}  // namespace panoair::slam
