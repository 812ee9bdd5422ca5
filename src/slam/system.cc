#include "slam/system.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <thread>

#include "slam/imu_pose_prediction.h"

namespace panoair::slam {
namespace {

double MsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

}  // namespace

void SystemOptions::Check() const {
  orb.Check();
  tracking.Check();
  mapping.Check();
  inertial.Check();
}

System::System(const io::CameraConfig& camera, const SystemOptions& options)
    : System(camera, io::ImuConfig{}, options) {
  if (options.inertial.enabled) {
    throw std::invalid_argument("System: the visual-inertial mode needs the IMU configuration");
  }
}

System::System(const io::CameraConfig& camera, const io::ImuConfig& imu,
               const SystemOptions& options)
    : camera_(camera.width, camera.height),
      // The monocular map (and the visual-inertial one until its IMU is initialised) has no
      // metric scale, so the lever arm of the mount is not observable: the optimisation uses
      // the mount's rotation only and the body position is the camera's. The IMU
      // initialisation moves the body origin to the IMU and switches to the full mount.
      T_b_c_(camera.T_b_c.so3(), Eigen::Vector3d::Zero()),
      T_b_c_full_(camera.T_b_c),
      options_(options),
      inertial_(options.inertial.enabled),
      imu_noise_(imu.noise),
      g_w_(0, 0, -imu.noise.gravity_magnitude),
      extractor_(camera_, options.orb),
      map_(std::make_unique<map::Map>(options.map)) {
  options_.Check();
  local_mapping_ = std::make_unique<LocalMapping>(map_.get(), camera_, T_b_c_, options_.mapping);
  MappingStageOptions stage;
  stage.sequential = options_.sequential;
  // Tracking inserts while fewer than max_queued_keyframes wait, so the queue never blocks it.
  stage.queue_capacity = options_.tracking.max_queued_keyframes;
  stage.after_keyframe = [this] { OnKeyframeMapped(); };
  mapping_stage_ = std::make_unique<MappingStage>(local_mapping_.get(), stage);
  tracking_ = std::make_unique<Tracking>(map_.get(), mapping_stage_.get(), camera_, T_b_c_,
                                         options_.tracking);
  if (inertial_) {
    const double line_delay_s = camera.shutter == "rolling" ? camera.line_delay_s : 0.0;
    inertial_tracker_ = std::make_unique<InertialTracker>(imu_noise_, &imu_buffer_);
    ViInitializerOptions init = options_.inertial.init;
    init.solver.gravity_magnitude = imu.noise.gravity_magnitude;
    init.visual_noise_px = options_.inertial.visual_noise_px;
    vi_initializer_ = std::make_unique<ViInitializer>(
        init, T_b_c_, T_b_c_full_,
        options_.inertial.rolling_shutter_correction ? line_delay_s : 0.0);
    tracking_->EnableInertial(inertial_tracker_.get(), options_.inertial, g_w_, line_delay_s);
    local_mapping_->EnableInertial(options_.inertial, g_w_, line_delay_s);
  }
}

void System::AddImu(const imu::ImuSample& sample) {
  if (!inertial_) return;
  imu_buffer_.Add(sample);
}

void System::UpdateInertial() {
  if (!inertial_ || !mapping_stage_->inline_mode() || tracking_->state() != TrackingState::kOk) {
    return;
  }
  // An attempt per new keyframe at most (ORB-SLAM3 tries in LocalMapping, per keyframe).
  if (stats_.keyframes_inserted == keyframes_at_last_attempt_) return;
  keyframes_at_last_attempt_ = stats_.keyframes_inserted;
  if (!vi_initializer_->Due(*map_)) return;
  RunInertialUpdate(/*concurrent=*/false);
}

bool System::WaitsForMappingBeforeInit() const {
  if (!inertial_ || !options_.inertial.tracking_waits_before_init) return false;
  std::shared_lock lock(map_->mutex());
  return !map_->imu_initialized();
}

void System::OnKeyframeMapped() {
  if (!inertial_) return;
  {
    std::lock_guard frames(frame_mutex_);
    if (tracking_->state() != TrackingState::kOk) return;
  }
  if (!vi_initializer_->Due(*map_)) return;
  RunInertialUpdate(/*concurrent=*/true);
}

namespace {
// Length of the map's inertial chain (sum of the distances between consecutive keyframes):
// the ratio before / after an optimisation says how much it rescaled the map (debug lines).
double ChainLength(const map::Map& map) {
  std::shared_lock lock(map.mutex());
  const std::vector<map::KeyframeId> chain = optimize::InertialChain(map);
  double length = 0;
  for (std::size_t k = 1; k < chain.size(); ++k) {
    length += (map.keyframe(chain[k])->T_w_b.translation() -
               map.keyframe(chain[k - 1])->T_w_b.translation())
                  .norm();
  }
  return length;
}
}  // namespace

void System::RunInertialUpdate(bool concurrent) {
  // Local mapping is not running: this is its thread, or it is inline. Tracking may run
  // meanwhile (concurrent): it sees the map's keyframes move as after a local BA, but every
  // change of the map's frame happens between two of its frames (frame_mutex_).
  const auto start = std::chrono::steady_clock::now();
  // A refinement solves on the visual optimum of the whole map (PrepareRefinement), then its
  // VI BA bends the map back. Once the map is visual-inertial, tracking waits for all of it,
  // as in the sequential mode and in ORB-SLAM3 (its map update mutex). Tracking through the
  // solve, the transform and the VI BA, which change the scale, the velocities and the biases
  // it predicts with, gave refinement scales 1.73, 0.81, 0.68 and a lost track (threaded 60 s
  // runs). Tracking through the visual BA alone, its new keyframes tracked against a map that
  // moves under them, failed under CPU load (seq09, one core busy elsewhere, the visual BA
  // 1-2 s): a VI BA turned gravity by 8.3 deg, the next refinement's scale was 0.77; 2 of 5
  // runs ended in two maps, one more 27.6 m off over 60 s. The provisional estimates before
  // the VI phase let it run but for their transform.
  std::unique_lock<std::mutex> frames;
  if (concurrent && vi_initializer_->initialized()) frames = std::unique_lock(frame_mutex_);
  const bool debug = spdlog::should_log(spdlog::level::debug);
  const double length_before = debug ? ChainLength(*map_) : 0;
  const bool unbent =
      vi_initializer_->PrepareRefinement(*map_, camera_, options_.mapping.ba.residual);
  if (debug && unbent) {
    spdlog::debug("run: the visual BA before the refinement scaled the chain by {:.4f}",
                  ChainLength(*map_) / length_before);
  }
  // Tracking waits (frames held) or runs on this thread (sequential): the threaded mode gives
  // the VI BA every core. One thread keeps the sequential mode reproducible.
  const int ba_threads =
      concurrent ? static_cast<int>(std::max(1u, std::thread::hardware_concurrency())) : 1;
  const double visual_ba_ms = MsSince(start);
  const int attempts = vi_initializer_->attempts();
  const auto solve_start = std::chrono::steady_clock::now();
  const std::optional<MapTransform> transform = vi_initializer_->Solve(*map_);
  const double solve_ms = MsSince(solve_start);
  if (concurrent && !frames.owns_lock()) frames = std::unique_lock(frame_mutex_);
  if (unbent) stats_.imu_visual_ba_ms.push_back(visual_ba_ms);
  stats_.imu_solve_ms.push_back(solve_ms);
  stats_.imu_init_attempts = vi_initializer_->attempts();
  if (const auto& last = vi_initializer_->last_result(); unbent && last) {
    spdlog::debug("run: refinement: scale {:.4f} (sigma {:.2f} %), {}", last->scale,
                  100 * last->scale_sigma, transform ? "applied" : "not applied");
  } else if (last && !vi_initializer_->initialized() && stats_.imu_init_attempts > attempts) {
    spdlog::debug(
        "run: IMU init attempt {} at {:.2f} s: {}, scale {:.4f} (sigma {:.2f} %), gravity sigma "
        "{:.2f} deg, excitation {:.3f} m/s^2, linear guess {:.4f}, {} iterations",
        stats_.imu_init_attempts, NewestRecordTimeS(), optimize::ToString(last->status),
        last->scale, 100 * last->scale_sigma, last->gravity_sigma_rad * 180.0 / M_PI,
        last->acceleration_excitation, last->linear_scale, last->iterations);
  }
  if (transform) {
    {
      std::unique_lock lock(map_->mutex());
      vi_initializer_->Apply(*transform, map_.get());
    }
    FollowMapTransform(*transform);
    RecordTransform(*transform);
  }
  // After a failed refinement the visual BA's map needs the VI BA's velocities and biases back.
  if (vi_initializer_->initialized() && (transform || unbent)) {
    const auto vi_ba_start = std::chrono::steady_clock::now();
    FullBAStages stages;
    stages.bias_prior =
        options_.inertial.init.vi_start_ba_bias_prior && transform && transform->confirms;
    FullViBundleAdjustment(options_.inertial.init.full_ba_window,
                           options_.inertial.init.full_ba_iterations, ba_threads,
                           stages);  // with frames held (or sequential)
    stats_.imu_vi_ba_ms.push_back(MsSince(vi_ba_start));
    records_to_repredict_ = true;
  }
  stats_.imu_update_ms.push_back(MsSince(start));
}

double System::NewestRecordTimeS() const {
  return 1e-9 * static_cast<double>(records_.empty() ? 0 : records_.back().t_ns - first_image_ns_);
}

void System::RecordTransform(const MapTransform& transform) {
  const double image_time_s = NewestRecordTimeS();
  const imu::ImuBias& b = transform.result.bias;
  if (transform.first) {
    stats_.imu_init_scale = transform.scale;
    stats_.imu_init_time_s = image_time_s;
    spdlog::info(
        "run: map metric after {:.2f} s of map ({:.2f} s after the two-view start), scale {:.4f} "
        "(sigma {:.1f} %), {} keyframes, bias gyro ({:.5f}, {:.5f}, {:.5f}) accel ({:.4f}, "
        "{:.4f}, {:.4f})",
        transform.map_time_s, image_time_s - stats_.map_start_time_s, transform.scale,
        100 * transform.result.scale_sigma, transform.result.velocities.size(), b.gyro.x(),
        b.gyro.y(), b.gyro.z(), b.accel.x(), b.accel.y(), b.accel.z());
  } else if (!transform.confirms) {
    if (vi_initializer_->initialized()) {
      ++stats_.imu_refinements;
      stats_.imu_refine_scales.push_back(transform.scale);
    } else {
      stats_.imu_provisional_scales.push_back(transform.scale);
    }
  }
  if (transform.confirms) {
    stats_.imu_initialized = true;
    stats_.imu_confirm_time_s = image_time_s;
    stats_.imu_confirm_scale_sigma = transform.result.scale_sigma;
    spdlog::info(
        "run: visual-inertial after {:.2f} s of map ({:.2f} s after the two-view start, scale "
        "sigma {:.2f} %), bias gyro ({:.5f}, {:.5f}, {:.5f}) accel ({:.4f}, {:.4f}, {:.4f})",
        transform.map_time_s, image_time_s - stats_.map_start_time_s,
        100 * transform.result.scale_sigma, b.gyro.x(), b.gyro.y(), b.gyro.z(), b.accel.x(),
        b.accel.y(), b.accel.z());
  }
}

optimize::BAStats System::FullViBundleAdjustment(int window, int iterations, int num_threads,
                                                 const FullBAStages& stages) {
  const bool debug = spdlog::should_log(spdlog::level::debug);
  const double length_before = debug ? ChainLength(*map_) : 0;
  core::SO3 R_gravity;
  const optimize::BAStats ba =
      vi_initializer_->FullBundleAdjustment(*map_, camera_, g_w_, options_.mapping.ba.residual,
                                            window, iterations, &R_gravity, num_threads, stages);
  // The BA's gravity correction turned the world: frame state follows as for a refinement.
  MapTransform tilt;
  tilt.R_new_old = R_gravity;
  if (debug) {
    spdlog::debug("run: the VI BA turned gravity by {:.3f} deg and scaled the chain by {:.4f}",
                  R_gravity.Log().norm() * 180.0 / M_PI, ChainLength(*map_) / length_before);
  }
  FollowMapTransform(tilt);
  return ba;
}

void System::FollowMapTransform(const MapTransform& transform) {
  if (transform.first) {
    T_b_c_ = T_b_c_full_;
    tracking_->SetMount(T_b_c_);
    local_mapping_->SetMount(T_b_c_);
  }
  tracking_->OnMapTransformed(transform);
  // Frame records are relative to keyframes: the translation scales and the body offset
  // conjugates (T_ref_b between two old bodies).
  const core::SE3& S = transform.T_old_new_body;
  const core::SE3 S_inv = S.Inverse();
  for (FrameRecord& r : records_) {
    r.T_ref_b = S_inv * core::SE3(r.T_ref_b.so3(), transform.scale * r.T_ref_b.translation()) * S;
    r.T_next_b =
        S_inv * core::SE3(r.T_next_b.so3(), transform.scale * r.T_next_b.translation()) * S;
  }
  std::shared_lock lock(map_->mutex());
  const map::Keyframe* newest = map_->keyframe(inertial_tracker_->keyframe());
  if (newest != nullptr && newest->inertial) {
    inertial_tracker_->SetBias(newest->inertial->bias);
    inertial_tracker_->SetFrameEstimate(newest->inertial->v_w, newest->inertial->bias);
  }
}

System::~System() {
  // The mapping thread uses the map and LocalMapping: it stops before they go.
  mapping_stage_.reset();
}

void System::Finish() {
  mapping_stage_->Finish();
  if (finished_) return;
  finished_ = true;
  const int iterations = options_.inertial.init.final_ba_iterations;
  if (!inertial_ || iterations <= 0 || !vi_initializer_->initialized()) return;
  // Every keyframe, as after a loop closure but without one: the local BAs hold the map's
  // scale and shape by their fixed keyframes; this lets the whole inertial chain move them.
  const auto start = std::chrono::steady_clock::now();
  const int window = static_cast<int>(num_keyframes());
  const int threads = mapping_stage_->sequential()
                          ? 1
                          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::lock_guard frames(frame_mutex_);
  FullBAStages stages;
  stages.first_stage_iterations = options_.inertial.init.final_ba_first_stage_iterations;
  stages.second_stage_keeps_trust_region = options_.inertial.init.final_ba_keeps_trust_region;
  if (options_.inertial.init.final_ba_visual_noise_px > 0.0) {
    stages.visual_noise_px = options_.inertial.init.final_ba_visual_noise_px;
  }
  const double min_fps = options_.inertial.init.final_ba_min_fps;
  if (min_fps > 0.0 && !mapping_stage_->sequential()) {
    stages.deadline =
        first_image_clock_ + std::chrono::duration_cast<std::chrono::nanoseconds>(
                                 std::chrono::duration<double>(stats_.frames / min_fps));
    if (start >= *stages.deadline) {
      stats_.final_vi_ba_time_limited = true;
      spdlog::info("run: no time left for the final VI BA at {:.1f} frames/s (final_ba_min_fps)",
                   min_fps);
      return;
    }
  }
  stats_.final_vi_ba_keyframes =
      FullViBundleAdjustment(window, iterations, threads, stages).keyframes;
  stats_.final_vi_ba_ms = MsSince(start);
  stats_.final_vi_ba_time_limited =
      stages.deadline.has_value() && std::chrono::steady_clock::now() >= *stages.deadline;
  spdlog::info("run: final VI BA over {} keyframes in {:.0f} ms{}", window, stats_.final_vi_ba_ms,
               stats_.final_vi_ba_time_limited ? ", stopped by final_ba_min_fps" : "");
}

SystemStats System::stats() const {
  SystemStats stats;
  {
    std::lock_guard frames(frame_mutex_);
    stats = stats_;
  }
  const std::vector<LocalMappingStats> history = mapping_stage_->history();
  stats.mapping_ms.clear();
  stats.triangulation_ms.clear();
  stats.fusion_ms.clear();
  stats.local_ba_ms.clear();
  stats.culling_ms.clear();
  for (const LocalMappingStats& h : history) {
    stats.mapping_ms.push_back(h.total_ms);
    stats.triangulation_ms.push_back(h.triangulation_ms);
    stats.fusion_ms.push_back(h.fusion_ms);
    stats.local_ba_ms.push_back(h.ba_ms);
    stats.culling_ms.push_back(h.culling_ms);
    stats.keyframes_culled += h.culled_keyframes;
    stats.ba_aborted += h.ba_aborted;
  }
  stats.keyframes_mapped = static_cast<int>(history.size());
  if (inertial_) {
    std::shared_lock lock(map_->mutex());
    const map::Keyframe* newest = map_->keyframe(map_->last_keyframe());
    if (newest != nullptr && newest->inertial) stats.bias = newest->inertial->bias;
  }
  return stats;
}

TrackingResult System::ProcessImage(std::size_t image_index, core::TimestampNs t_ns,
                                    const cv::Mat& gray) {
  return ProcessExtracted(image_index, t_ns, Extract(gray));
}

ExtractedImage System::Extract(const cv::Mat& gray) const {
  const auto t0 = std::chrono::steady_clock::now();
  ExtractedImage out;
  out.features.sets.push_back(extractor_.Extract(gray));
  out.grids.push_back(
      std::make_shared<feature::FeatureGrid>(camera_, out.features.sets[0].keypoints));
  out.extraction_ms = MsSince(t0);
  return out;
}

TrackingResult System::ProcessExtracted(std::size_t image_index, core::TimestampNs t_ns,
                                        ExtractedImage extracted) {
  ++stats_.frames;
  if (stats_.frames == 1) {
    first_image_ns_ = t_ns;
    first_image_clock_ = std::chrono::steady_clock::now();
  }
  UpdateInertial();
  // Tracking looks back at most to its newest keyframe or its initialisation reference.
  if (inertial_) imu_buffer_.EraseBefore(t_ns - 10'000'000'000LL);
  Frame frame;
  frame.image_index = image_index;
  frame.t_ns = t_ns;
  frame.features = std::move(extracted.features);
  frame.grids = std::move(extracted.grids);
  frame.ResetAssociations();
  stats_.extraction_ms.push_back(extracted.extraction_ms);

  // Outside frame_mutex_: the mapping thread's IMU update may need it to finish.
  if (WaitsForMappingBeforeInit()) {
    mapping_stage_->WaitForBacklogAtMost(0);
  } else if (options_.tracking.waits_for_mapping) {
    mapping_stage_->WaitForBacklogAtMost(options_.tracking.max_queued_keyframes);
  }
  if (inertial_ && options_.inertial.max_mapping_lag_s > 0.0) {
    const auto wait_start = std::chrono::steady_clock::now();
    if (mapping_stage_->WaitForKeyframesTakenBefore(
            t_ns - static_cast<core::TimestampNs>(1e9 * options_.inertial.max_mapping_lag_s))) {
      ++stats_.mapping_lag_waits;
      stats_.mapping_lag_wait_ms += MsSince(wait_start);
    }
  }
  std::unique_lock frames(frame_mutex_);
  if (records_to_repredict_) RepredictRecordsSinceNewestKeyframe();
  const auto t1 = std::chrono::steady_clock::now();
  TrackingResult result = tracking_->Track(&frame);
  const double total_ms = MsSince(t1);
  // Sequential mode maps inline, inside Track: that time is local mapping's, not tracking's.
  const double mapping_ms = result.new_keyframe && mapping_stage_->sequential()
                                ? local_mapping_->last_stats().total_ms
                                : 0.0;
  stats_.tracking_ms.push_back(std::max(0.0, total_ms - mapping_ms));
  if (result.new_keyframe) stats_.keyframes_inserted += result.initialized_now ? 2 : 1;

  if (result.initialized_now) {
    ++stats_.initialisations;
    if (stats_.initialisations == 1) {
      stats_.map_start_time_s = 1e-9 * static_cast<double>(t_ns - first_image_ns_);
    }
    // The initialisation's reference frame is the map's first keyframe: tracked too.
    std::shared_lock lock(map_->mutex());
    const map::KeyframeId first = map_->first_keyframe();
    FrameRecord record;
    record.t_ns = record.reference_t_ns = map_->keyframe(first)->t_ns;
    record.reference = first;
    records_.push_back(record);
    ++stats_.tracked;
    --stats_.lost;  // it was counted lost when it arrived
  }
  if (result.T_w_b) {
    ++stats_.tracked;
    FrameRecord record;
    record.t_ns = t_ns;
    // Relative to the newest keyframe, the one nearest in time, not to tracking's reference
    // (the keyframe sharing the most points, often many metres back on a panorama): the
    // frame follows the corrections of the map where it was, with the shortest lever for
    // the rotation and scale the IMU initialisation and the BAs change later.
    std::shared_lock lock(map_->mutex());
    record.reference = map_->last_keyframe();
    record.reference_t_ns = map_->keyframe(record.reference)->t_ns;
    if (result.new_keyframe && record.reference_t_ns == t_ns) {
      // The frame is that keyframe (not yet culled). Local mapping may have moved it since it was
      // made from the frame's tracked pose (inline in sequential mode, before Track returned;
      // on its thread, by a race), and with it the keyframes and points around it: relative to
      // the keyframe's pose now, the frame would carry that move backwards forever (the
      // sequential night_very_dark run: keyframes moved 0.3-2.1 m by their first VI BA, their
      // frames as far off in the trajectory).
      record.T_ref_b = core::SE3();
    } else if (record.reference == result.newest_keyframe && result.T_w_newest_keyframe) {
      // The frame was tracked in the map as it was when its tracking began: relative to the
      // keyframe's pose then. On its thread, local mapping may have moved the keyframe since
      // (threaded night_very_dark --stride 3: a frame 0.52 m off, by its keyframe's BA move).
      record.T_ref_b = result.T_w_newest_keyframe->Inverse() * *result.T_w_b;
    } else {
      record.T_ref_b = map_->KeyframePose(record.reference).Inverse() * *result.T_w_b;
    }
    if (result.new_keyframe) LinkRecordsToNextKeyframe(record.reference);
    records_.push_back(record);
  } else {
    ++stats_.lost;
  }
  if (result.dead_reckoning) ++stats_.dead_reckoning_frames;
  frames.unlock();  // the reset waits for the mapping thread, which may want the lock
  if (result.state == TrackingState::kLost) ArchiveAndReset();
  return result;
}

void System::LinkRecordsToNextKeyframe(map::KeyframeId next) {
  const map::Keyframe* kf = map_->keyframe(next);
  for (std::size_t i = first_record_without_next_; i < records_.size(); ++i) {
    FrameRecord& r = records_[i];
    if (r.reference == next || r.reference_t_ns >= kf->t_ns) continue;
    r.next = next;
    r.next_t_ns = kf->t_ns;
    // The frame where the map has it now, relative to the new keyframe where the map has it
    // now: a local BA that already ran on it (sequential mode) moved both together.
    r.T_next_b = kf->T_w_b.Inverse() * map_->KeyframePose(r.reference) * r.T_ref_b;
  }
  first_record_without_next_ = records_.size();
}

void System::RepredictRecordsSinceNewestKeyframe() {
  records_to_repredict_ = false;
  // The frames tracked after the newest keyframe K, while K was queued and mapped, are
  // relative to K in the map before the update, whose scale may be far off: between the VI
  // start and the first refinement the local BAs follow a wrong split of tilt and
  // accelerometer bias (threaded night_very_dark --stride 3: speeds 5-36 % high; the
  // aggressive-yaw flight: a second of frames up to 2.65 m off). The update put K's velocity
  // and biases where the whole inertial chain has them; over the second or so since K the IMU
  // alone carries a pose to centimetres.
  constexpr core::TimestampNs kMaxSpanNs = 3'000'000'000;
  std::shared_lock lock(map_->mutex());
  if (!map_->imu_initialized()) return;
  const map::KeyframeId newest = map_->last_keyframe();
  const map::Keyframe* kf = map_->keyframe(newest);
  if (kf == nullptr || !kf->inertial) return;
  optimize::InertialState state;
  state.T_w_b = kf->T_w_b;
  state.v_w = kf->inertial->v_w;
  state.bias = kf->inertial->bias;
  const RepredictedRecords result =
      RepredictRecordsFromState(&records_, first_record_without_next_, newest, kf->t_ns, state,
                                imu_buffer_, imu_noise_, g_w_, kMaxSpanNs);
  if (result.moved > 0) {
    spdlog::debug(
        "run: {} frames since the newest keyframe re-predicted by the IMU, up to {:.3f} m",
        result.moved, result.largest_move_m);
  }
}

core::SE3 System::RecordPose(const FrameRecord& r) const {
  const core::SE3 from_reference = map_->KeyframePose(r.reference) * r.T_ref_b;
  if (r.next == map::kNoId || !(r.next_t_ns > r.reference_t_ns)) return from_reference;
  const core::SE3 from_next = map_->KeyframePose(r.next) * r.T_next_b;
  const double alpha = static_cast<double>(r.t_ns - r.reference_t_ns) /
                       static_cast<double>(r.next_t_ns - r.reference_t_ns);
  return core::InterpolateDecoupled(from_reference, from_next, alpha);
}

System::Epoch System::ResolveCurrent() const {
  Epoch epoch;
  std::shared_lock lock(map_->mutex());
  for (const FrameRecord& r : records_) epoch.frames.push_back({r.t_ns, RecordPose(r)});
  for (const auto& [id, kf] : map_->keyframes()) epoch.keyframes.push_back({kf->t_ns, kf->T_w_b});
  epoch.num_landmarks = map_->num_landmarks();
  return epoch;
}

void System::ArchiveAndReset() {
  mapping_stage_->Reset();  // waits for the mapping thread: the map is about to go
  archived_.push_back(ResolveCurrent());
  records_.clear();
  first_record_without_next_ = 0;
  {
    std::unique_lock lock(map_->mutex());
    map_->Clear();
  }
  tracking_->Reset();
  if (inertial_) {
    // The next map starts monocular again: the visual mount until its IMU is initialised.
    T_b_c_ = core::SE3(T_b_c_full_.so3(), Eigen::Vector3d::Zero());
    tracking_->SetMount(T_b_c_);
    local_mapping_->SetMount(T_b_c_);
    vi_initializer_->Reset();
    keyframes_at_last_attempt_ = -1;
  }
}

System::Epoch System::BestEpoch() const {
  Epoch best = ResolveCurrent();
  for (const Epoch& e : archived_) {
    if (e.frames.size() > best.frames.size()) best = e;
  }
  return best;
}

std::vector<io::StampedPose> System::FrameTrajectory() const { return BestEpoch().frames; }

std::vector<io::StampedPose> System::KeyframeTrajectory() const { return BestEpoch().keyframes; }

std::size_t System::num_keyframes() const {
  std::shared_lock lock(map_->mutex());
  return map_->num_keyframes();
}

std::size_t System::num_landmarks() const {
  std::shared_lock lock(map_->mutex());
  return map_->num_landmarks();
}

}  // namespace panoair::slam
