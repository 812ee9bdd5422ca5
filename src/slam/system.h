#pragma once

#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "camera/equirectangular.h"
#include "core/se3.h"
#include "feature/orb_extractor.h"
#include "io/sensor_config.h"
#include "io/tum.h"
#include "map/map.h"
#include "slam/frame_record.h"
#include "slam/imu_buffer.h"
#include "slam/inertial_options.h"
#include "slam/inertial_tracker.h"
#include "slam/local_mapping.h"
#include "slam/mapping_stage.h"
#include "slam/tracking.h"
#include "slam/vi_initializer.h"

namespace panoair::slam {

/// The ORB pyramid's depth in the visual-inertial mode when the configuration leaves
/// orb.num_levels out (the monocular mode keeps the extractor's 8). The two coarsest of 8
/// levels carry most of the latitude error that bends the day maps (docs/BENCHMARKS.md, session
/// 12); without them the session-14 VI runs were more accurate on the seq02, seq12 and loop
/// flights and on threaded seq07, worse on sequential seq07 (0.062 -> 0.143 m) and faster
/// everywhere. Monocular runs were mixed, so they keep 8.
inline constexpr int kInertialOrbNumLevels = 6;

/// Everything a run is configured by (config/erp_mono.yaml; slam/config.h parses it).
struct SystemOptions {
  feature::OrbExtractorOptions orb;
  TrackingOptions tracking;
  LocalMappingOptions mapping;
  map::MapOptions map;
  /// Local mapping inline after each new keyframe (the same result every run) instead of on
  /// its own thread (`panoair run --sequential`).
  bool sequential = false;
  /// Visual-inertial mode (config/erp_vi.yaml); off: monocular.
  InertialOptions inertial;
  void Check() const;
};

/// Per-frame timings (milliseconds) and counters of a run.
struct SystemStats {
  int frames = 0;
  int tracked = 0;
  int lost = 0;                ///< frames that arrived while tracking was lost or not initialised
  int initialisations = 0;     ///< maps started (1 for a run that never lost track)
  int keyframes_inserted = 0;  ///< by tracking, before culling
  /// Per frame: extraction and tracking (tracking without the inline mapping of sequential
  /// mode). Per keyframe processed by local mapping: mapping_ms.
  std::vector<double> extraction_ms, tracking_ms, mapping_ms;
  /// The parts of mapping_ms, per keyframe (culling: recent landmarks and keyframes).
  std::vector<double> triangulation_ms, fusion_ms, local_ba_ms, culling_ms;
  /// Whole-map work per initialisation attempt or refinement of the IMU (visual global BA,
  /// inertial-only estimate, full VI BA), on the mapping thread (inline when sequential).
  std::vector<double> imu_update_ms;
  /// Its parts: the visual global BA before a refinement, the inertial-only estimate, the
  /// full VI BA (per update that ran it).
  std::vector<double> imu_visual_ba_ms, imu_solve_ms, imu_vi_ba_ms;
  /// The VI BA over every keyframe at Finish (inertial.init.final_ba_iterations; 0: not run).
  double final_vi_ba_ms = 0;
  int final_vi_ba_keyframes = 0;  ///< keyframes it optimised (the map's first is held fixed)
  /// inertial.init.final_ba_min_fps cut it short (or left it no time at all: keyframes 0).
  bool final_vi_ba_time_limited = false;
  int keyframes_mapped = 0;  ///< processed by local mapping (not culled while queued)
  int keyframes_culled = 0;  ///< erased as redundant by local mapping
  int ba_aborted = 0;        ///< local BAs stopped early by a new keyframe
  /// From the first image to the first map's two-view start (its second view: the first
  /// frame tracked after the reference; a hover or a slow take-off delays it).
  double map_start_time_s = 0;

  // Visual-inertial mode.
  bool imu_initialized = false;  ///< the visual-inertial phase started
  /// From the first image to the first inertial estimate (the map metric and gravity-aligned,
  /// provisionally: mapping and tracking stay visual).
  double imu_init_time_s = 0;
  double imu_init_scale = 0;  ///< metres per unit of the visual map at that estimate
  /// Scale corrections of the re-solved estimates while provisional (~1).
  std::vector<double> imu_provisional_scales;
  /// From the first image to the start of the visual-inertial phase, and the scale sigma then.
  double imu_confirm_time_s = 0;
  double imu_confirm_scale_sigma = 0;
  int imu_init_attempts = 0;
  int imu_refinements = 0;
  std::vector<double> imu_refine_scales;  ///< scale correction of each refinement (~1)
  imu::ImuBias bias;                      ///< of the newest keyframe at the end
  int dead_reckoning_frames = 0;          ///< frames that kept their IMU prediction
  /// Frames that waited for local mapping (inertial.max_mapping_lag_s), and the wall time of
  /// those waits.
  int mapping_lag_waits = 0;
  double mapping_lag_wait_ms = 0;
};

/// One image's features and their search grids, as System::Extract computes them: on any
/// thread, so that the next image is extracted while tracking runs (FeedSequence).
struct ExtractedImage {
  feature::FrameFeatures features;
  std::vector<std::shared_ptr<const feature::FeatureGrid>> grids;
  double extraction_ms = 0.0;  ///< wall time of the extraction, on whatever thread it ran
};

/// The monocular panoramic SLAM system: feature extraction (in the caller's thread, or ahead on
/// another through Extract, as FeedSequence does) and Tracking in the caller's thread,
/// LocalMapping on its own thread behind a bounded keyframe queue (MappingStage), or inline
/// after each new keyframe in sequential mode, so that a run gives the same result every
/// time. When tracking is lost, the map so far is archived and a new one starts.
class System {
 public:
  /// Monocular: options.inertial.enabled must be false.
  System(const io::CameraConfig& camera, const SystemOptions& options);
  /// Visual-inertial when options.inertial.enabled (the IMU's noise from `imu`).
  System(const io::CameraConfig& camera, const io::ImuConfig& imu, const SystemOptions& options);
  /// Finish(), without reporting a mapping-thread error.
  ~System();

  /// One IMU sample, in time order with the images (visual-inertial mode; ignored otherwise).
  void AddImu(const imu::ImuSample& sample);

  /// Processes one gray ERP image of the camera's size: Extract, then ProcessExtracted.
  TrackingResult ProcessImage(std::size_t image_index, core::TimestampNs t_ns, const cv::Mat& gray);

  /// The features of one gray ERP image of the camera's size. Thread-safe, and the result does
  /// not depend on the thread or on the system's state: extracting an image ahead of its turn
  /// gives every run the result of extracting it in ProcessImage.
  ExtractedImage Extract(const cv::Mat& gray) const;
  /// Tracks one image from its extracted features (the rest of ProcessImage).
  TrackingResult ProcessExtracted(std::size_t image_index, core::TimestampNs t_ns,
                                  ExtractedImage extracted);

  /// Lets local mapping process every queued keyframe and stops its thread; call it after the
  /// last image, before reading the trajectories. Rethrows an error of the mapping thread.
  /// Idempotent; later images are mapped inline.
  void Finish();

  /// Every tracked frame of the map that tracked the most frames, body pose in that map's
  /// world, each pose taken relative to its reference keyframe's final pose.
  std::vector<io::StampedPose> FrameTrajectory() const;
  /// The keyframes of the same map, final poses.
  std::vector<io::StampedPose> KeyframeTrajectory() const;
  /// Counters and timings so far (the mapping part is complete after Finish()).
  SystemStats stats() const;
  const map::Map& map() const { return *map_; }
  std::size_t num_keyframes() const;
  std::size_t num_landmarks() const;

 private:
  // Records since the newest keyframe get it as their `next` (the caller holds the map lock).
  void LinkRecordsToNextKeyframe(map::KeyframeId next);
  // After an IMU update's VI BA (threaded): the frames tracked since the newest keyframe, in
  // the map as it was, take their poses from that keyframe's new state and the IMU. Tracking's
  // thread, frame_mutex_ held (the IMU buffer is that thread's).
  void RepredictRecordsSinceNewestKeyframe();
  core::SE3 RecordPose(const FrameRecord& r) const;  // under the map lock
  struct Epoch {
    std::vector<io::StampedPose> frames;
    std::vector<io::StampedPose> keyframes;
    std::size_t num_landmarks = 0;
  };
  Epoch ResolveCurrent() const;
  /// The map (archived or current) that tracked the most frames.
  Epoch BestEpoch() const;
  void ArchiveAndReset();
  /// Visual-inertial, local mapping inline (sequential mode): runs a due IMU initialisation
  /// or refinement at the start of a frame, after the keyframe that made it due.
  void UpdateInertial();
  /// Visual-inertial, local mapping on its own thread: the same, on that thread, after each
  /// keyframe it processed (as ORB-SLAM3's LocalMapping::InitializeIMU): tracking goes on
  /// meanwhile and only waits while the map changes frame.
  void OnKeyframeMapped();
  /// InertialOptions::tracking_waits_before_init applies: visual-inertial, and the map not yet
  /// in its visual-inertial phase.
  bool WaitsForMappingBeforeInit() const;
  /// The IMU initialisation or refinement that is due (visual BA, inertial-only estimate, the
  /// map transformed, full VI BA), with local mapping not running. concurrent: tracking runs
  /// on another thread; it waits (frame_mutex_) for every transform of the map's frame, and
  /// for the whole of a refinement or of the start of the visual-inertial phase.
  void RunInertialUpdate(bool concurrent);
  /// The stats and log lines of an applied transform.
  void RecordTransform(const MapTransform& transform);
  /// Seconds from the first image to the newest tracked frame (0 before any).
  double NewestRecordTimeS() const;
  void FollowMapTransform(const MapTransform& transform);
  /// The initialiser's full VI BA, and its gravity correction followed; with frame_mutex_
  /// held when tracking runs on another thread.
  optimize::BAStats FullViBundleAdjustment(int window, int iterations, int num_threads,
                                           const FullBAStages& stages = {});

  camera::Equirectangular camera_;
  core::SE3 T_b_c_;       ///< the mount the optimisation uses now
  core::SE3 T_b_c_full_;  ///< the camera's T_b_c with its lever arm
  SystemOptions options_;
  bool inertial_ = false;
  bool finished_ = false;  ///< Finish() has run its final VI BA (once)
  /// Wall clock at the first image: the final VI BA's real-time budget counts from it.
  std::chrono::steady_clock::time_point first_image_clock_;
  imu::NoiseParams imu_noise_;
  Eigen::Vector3d g_w_ = Eigen::Vector3d(0, 0, -9.81);
  ImuBuffer imu_buffer_;
  std::unique_ptr<InertialTracker> inertial_tracker_;
  std::unique_ptr<ViInitializer> vi_initializer_;
  int keyframes_at_last_attempt_ = -1;
  core::TimestampNs first_image_ns_ = 0;
  feature::OrbExtractor extractor_;
  std::unique_ptr<map::Map> map_;
  std::unique_ptr<LocalMapping> local_mapping_;
  std::unique_ptr<MappingStage> mapping_stage_;  // after local_mapping_: stopped before it
  std::unique_ptr<Tracking> tracking_;
  std::vector<FrameRecord> records_;
  std::size_t first_record_without_next_ = 0;
  /// Set by an IMU update's VI BA, cleared by RepredictRecordsSinceNewestKeyframe
  /// (frame_mutex_).
  bool records_to_repredict_ = false;
  std::vector<Epoch> archived_;
  /// Held by tracking for each frame (Track and its record) and by the mapping thread while it
  /// moves the map into a new frame and the state below follows (FollowMapTransform), so that
  /// no frame is tracked half in the old frame and half in the new. Also guards the IMU stats
  /// the mapping thread writes.
  mutable std::mutex frame_mutex_;
  SystemStats stats_;
};

}  // namespace panoair::slam
