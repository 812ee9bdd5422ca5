#pragma once

#include <chrono>
#include <optional>
#include <vector>

#include "core/se3.h"
#include "core/time.h"
#include "map/map.h"
#include "optimize/inertial_init.h"
#include "optimize/vi_local_ba.h"

namespace panoair::slam {

/// When and how the map's IMU is initialised (ORB-SLAM3 LocalMapping::InitializeIMU; Campos
/// et al., T-RO 2021, Sec. V-B): the inertial-only MAP estimate once the map spans
/// solver.min_duration_s and solver.min_keyframes, retried on every later keyframe until it
/// succeeds; then refinements with the VI BA between them, after refine_after_s seconds of map.
/// How a full VI BA splits its iterations around the outlier test (the fields of
/// optimize::BAProblemOptions of the same names).
struct FullBAStages {
  std::optional<int> first_stage_iterations;  ///< unset: half of the iterations
  bool second_stage_keeps_trust_region = false;
  /// Optional wall-clock limit (optimize::BAProblemOptions::deadline).
  std::optional<std::chrono::steady_clock::time_point> deadline;
  /// Unset: ViInitializerOptions::visual_noise_px (final_ba_visual_noise_px for the last).
  std::optional<double> visual_noise_px;
  /// Priors on the biases of the chain's start (ViInitializerOptions::vi_start_ba_bias_prior).
  bool bias_prior = false;
};

struct ViInitializerOptions {
  /// The inertial-only estimate; its max_scale_sigma gates the provisional metric map.
  /// The keyframe positions of a young visual map are 1-4 cm off (measured on short_loop):
  /// the solver's 2 mm default would make it overconfident (scale 0.86 there). Its first
  /// estimate is only provisional (confirm_max_scale_sigma decides), so it may be looser
  /// than the solver's 2 % default.
  optimize::InertialInitOptions solver = [] {
    optimize::InertialInitOptions o;
    o.visual_position_sigma_m = 0.01;
    o.max_scale_sigma = 0.05;
    return o;
  }();
  /// The estimate is re-solved on every new keyframe while the map is only provisionally
  /// metric; the visual-inertial phase (VI BA, VI tracking) starts once the estimate's scale
  /// sigma is at most this. Before that the map stays a visual map moved into the metric,
  /// gravity-aligned world: a VI BA started from a scale a few percent off bends the map to
  /// fit it (the accelerometer bias and the tilt absorb the rest) and no later inertial-only
  /// refinement sees the error again (measured on short_loop, docs/BENCHMARKS.md).
  double confirm_max_scale_sigma = 0.02;
  /// Refinements of scale, gravity and biases this long after the first keyframe (ORB-SLAM3:
  /// 5 s and 15 s, then scale refinements every 10 s up to 75 s). Ascending. The VI local BA
  /// cannot change the scale of a map its fixed keyframes hold; these can (60 s loop, SE3
  /// ATE 0.67 m with {5, 15} only, docs/BENCHMARKS.md).
  std::vector<double> refine_after_s = {5.0, 15.0, 25.0, 35.0, 45.0, 55.0, 65.0, 75.0};
  /// refine_after_s counts from the start of the visual-inertial phase (ORB-SLAM3's mTinit)
  /// instead of from the first keyframe. A flight that starts straight at constant speed
  /// turns visual-inertial late (seq05: 27 s); counted from the first keyframe, its first
  /// refinements came all at once and the last one before the flight's second half. Off by
  /// default: on, seq05 went from 2 of 5 threaded runs under 0.1 % of the path to 3 of 3, but
  /// seq02 x0.8 from 4 of 5 to 1 of 3 (docs/BENCHMARKS.md, session 15).
  bool refine_after_init = false;
  /// Counted from the first keyframe (refine_after_init false), a visual-inertial start that
  /// finds two or more refinements due (later than refine_after_s[1]) delays the whole schedule
  /// by its lateness for refine_after_s[0]: the first refinement comes on the next keyframe, the
  /// others keep their spacing after it. Without it every refinement already due fires at once
  /// on the same keyframes (seq05: three at 27-29 s) and the last one before the flight's second
  /// half. Earlier starts (every other flight of session 15: 4.3-7.6 s of map) keep it.
  bool refine_shift_after_late_start = true;
  /// Iterations of the visual-only global BA that precedes each refinement (0: none). The VI
  /// BAs bend the map to agree with the IMU at the current scale and gravity, so an
  /// inertial-only estimate on their poses only confirms them; the visual optimum restores
  /// the poses the estimate needs (the refinement is then solved afresh, like the first).
  int refine_visual_ba_iterations = 20;
  /// That BA holds the map's scale to this relative sigma (GlobalBAOptions::hold_scale_sigma;
  /// 0: free). The map is metric by then; a free scale gauge drifted by up to 1.47x in 20
  /// iterations (threaded seq02, 2 of 7 runs), and the refinement, shrinking it back, left a
  /// bent map (SE3 ATE 0.64 and 1.40 m).
  double refine_visual_ba_hold_scale_sigma = 1e-4;
  /// A refinement is applied only when its scale sigma is at most this fraction of the sigma
  /// of the estimate in force: one solved right after the confirmation, on nearly the same
  /// keyframes, would only add its own noise (measured: -2 % of scale at 5 s, threaded runs;
  /// 0.7 applied 4 of the 5 refinements of the 60 s loop, 0.9 all 5: SE3 ATE 0.088 -> 0.082 m).
  double refine_min_sigma_ratio = 0.9;
  /// Keyframes in the full VI BA that follows an initialisation or a refinement.
  int full_ba_window = 200;
  /// Its iterations. The refinement's inertial-only estimate rests on the visual rotations,
  /// which can make the IMU accept a wrong size; enough iterations let the VI BA reach the
  /// joint optimum. 15 left seq07 where the refinements put it, 1.5 % too small (SE3 ATE
  /// 0.81-1.17 m in 5 threaded runs); 50 gave 0.11-0.31 m at a few percent fewer frames/s,
  /// better sequential runs on the 60 s loop, seq05 and seq12, and worse ones on the bent
  /// seq02 flights (docs/BENCHMARKS.md, session 13).
  int full_ba_iterations = 50;
  /// Iterations of a VI BA over every keyframe of the map once the run ends (System::Finish;
  /// 0: none). The local BAs hold the map's scale by their fixed keyframes, and the refinements
  /// solve it on the visual rotations; this lets the whole inertial chain set it. Threaded,
  /// against 0: seq11 (night, 481 m) SE3 ATE 0.403-0.577 m, size +0.55 to +0.82 % -> 0.027-0.228
  /// m, -0.07 to +0.31 %; seq04, seq05, seq13, seq17 and seq02 better too, for 3-38 s after the
  /// last frame (docs/BENCHMARKS.md, session 18).
  int final_ba_iterations = 50;
  /// ...of which this many with every observation before the chi-square test drops the
  /// outliers (optimize::BAProblemOptions::first_stage_iterations); the local BAs take half.
  int final_ba_first_stage_iterations = 10;
  /// ...and the second stage goes on from the first's Levenberg-Marquardt damping
  /// (optimize::BAProblemOptions::second_stage_keeps_trust_region). Restarted, a 10-iteration
  /// first stage left seq11 at 0.350 m (the second stopped on Ceres' function tolerance while
  /// the scale still moved; 25: 0.057 m); carried on, 10 give seq11 0.056 m and seq04 1.012 m
  /// (25 restarted: 1.017 m) in 30 % less time (sequential; docs/BENCHMARKS.md, session 21).
  bool final_ba_keeps_trust_region = true;
  /// Threaded mode only: the final VI BA stops (at its next iteration) when the whole run,
  /// from its first frame, would fall below this many frames per second, and is skipped when
  /// no time is left; 0: no limit. The sequential mode ignores it, since a time limit is not
  /// reproducible. A real-time budget for a run that must keep pace with the camera; the
  /// trajectory is then that of an unfinished final BA (docs/BENCHMARKS.md, session 25).
  double final_ba_min_fps = 0.0;
  /// > 0: the final VI BA weighs its observations as this many pixels of noise instead of
  /// InertialOptions::visual_noise_px, i.e. trusts the IMU more against the whole map (its
  /// errors are correlated along the tracks, so their count overstates what they know). 0: the
  /// weight of every other VI BA. Sequential, 2 px against 0.5: SE3 ATE seq02 x0.8 0.638 ->
  /// 0.489 m, seq10 0.150 -> 0.060 m, aggressive yaw 0.118 -> 0.093 m, seq12 0.251 -> 0.252 m,
  /// the Sim3 ATE within 0.01 m; 4 px made seq12 worse and every shape (docs/BENCHMARKS.md,
  /// session 26).
  double final_ba_visual_noise_px = 2.0;
  /// The full VI BA estimates the gravity direction with the map (see
  /// optimize::ViLocalBAOptions::estimate_gravity).
  bool full_ba_gravity = true;
  /// The full VI BA at the visual-inertial start (FullBAStages::bias_prior) keeps the
  /// inertial-only estimate's bias priors (solver.bias_prior, prior_*_bias_information) on
  /// the biases of the chain's start. Without them that BA, on two or three seconds of map,
  /// traded the accelerometer bias against the tilt it re-estimates (b_a ~ g * tilt) and left
  /// a fake acceleration that the local BAs then followed: on night_very_dark 0.2-0.4 m/s^2
  /// along the flight, the map's speed 3-36 % too high within 3 s, until the first refinement.
  /// The refinements and the final BA have more turns to separate the two and go without.
  /// Sequential SE3 ATE: night_very_dark 0.056 -> 0.026 m, seq12 0.252 -> 0.058 m
  /// (docs/BENCHMARKS.md, session 31).
  bool vi_start_ba_bias_prior = true;
  /// System sets it from InertialOptions::visual_noise_px: the full VI BA's visual weight.
  double visual_noise_px = 1.0;
  void Check() const;
};

/// One change of the map's frame that the initialiser made: the map moved into a gravity-
/// aligned metric world, p_new = scale R_new_old p_old for every keyframe, landmark and
/// velocity, and (at the first initialisation) the body origin moved from the camera centre
/// (the monocular map's body) to the IMU's: T_w_b_new = T_w_b_old * T_old_new_body.
/// Whatever the caller keeps in the map's frame (frame poses, relative poses) must follow.
struct MapTransform {
  core::SO3 R_new_old;
  double scale = 1.0;
  core::SE3 T_old_new_body;  ///< identity for a refinement
  bool first = false;        ///< the first metric transform (the body origin moves)
  bool confirms = false;     ///< the visual-inertial phase starts with it
  optimize::InertialInitResult result;
  double map_time_s = 0;  ///< of the newest keyframe, since the map's first keyframe
};

/// Runs the initialisation and its refinements on a map whose keyframes carry the inertial
/// chain, in three phases: a first inertial-only estimate makes the visual map metric and
/// gravity-aligned (provisional: mapping and tracking stay visual); it is re-solved on every
/// new keyframe until its scale sigma reaches confirm_max_scale_sigma, which starts the
/// visual-inertial phase (Map::imu_initialized()); refinements follow at refine_after_s. Two
/// phases, so that the caller can run the solve off its own critical path: Solve reads the map
/// under its shared lock and solves without a lock; Apply transforms the map under the unique lock.
/// Deterministic.
class ViInitializer {
 public:
  /// T_b_c_visual: the mount the monocular map was built with (its rotation, no lever arm);
  /// T_b_c: the true mount. The first initialisation moves the body origin from one to the
  /// other.
  /// line_delay_s: the rolling shutter's, for the BAs it runs (0: global shutter).
  ViInitializer(const ViInitializerOptions& options, const core::SE3& T_b_c_visual,
                const core::SE3& T_b_c, double line_delay_s = 0.0);

  /// Whether Solve would attempt anything now: no initialisation yet and the map spans the
  /// solver's minimum keyframes and duration, or a refinement's time has come. Takes the
  /// map's shared lock.
  bool Due(const map::Map& map) const;

  /// Before Solve, when a refinement is due: the visual-only global BA of
  /// refine_visual_ba_iterations (locks itself; the caller must not hold map.mutex()).
  /// Returns whether it ran.
  bool PrepareRefinement(map::Map& map, const camera::Equirectangular& camera,
                         camera::ResidualKind residual, int num_threads = 1) const;
  /// Solves when one is due (first initialisation, or a refinement whose time has come) for
  /// the map as it is; nullopt when none is due or the solver failed (then it is retried on the
  /// next call). The caller must not hold map.mutex().
  std::optional<MapTransform> Solve(const map::Map& map);

  /// Moves the map (ApplyScaledRotation, velocities and biases of the result, preintegrations
  /// reintegrated at the new bias, the body origin at the first initialisation) and marks the
  /// IMU initialised. The caller holds map->mutex() uniquely.
  void Apply(const MapTransform& transform, map::Map* map);

  /// The VI BA over the newest `window` keyframes (full_ba_window after an Apply, every
  /// keyframe at the end of a run), `iterations` long, split into two stages by `stages`
  /// (locks itself). With full_ba_gravity it
  /// re-estimates the gravity direction and rotates the map so that gravity is g_w again;
  /// *R_new_old (when not null) receives that rotation, which the caller's world-frame state
  /// must follow.
  optimize::BAStats FullBundleAdjustment(map::Map& map, const camera::Equirectangular& camera,
                                         const Eigen::Vector3d& g_w, camera::ResidualKind residual,
                                         int window, int iterations, core::SO3* R_new_old,
                                         int num_threads, const FullBAStages& stages = {}) const;

  /// The visual-inertial phase has started (the map is imu_initialized()).
  bool initialized() const { return initialized_; }
  /// A metric transform has been applied (provisional or confirmed).
  bool metric() const { return metric_; }
  int attempts() const { return attempts_; }
  /// The last solver result (successful or not), for the stats.
  const std::optional<optimize::InertialInitResult>& last_result() const { return last_; }
  void Reset();

 private:
  /// Whether the next refinement's time has come: refine_after_s against the map's span (less
  /// late_start_shift_s_), or against the time since the VI start (refine_after_init).
  bool RefinementDue(double map_span_s, core::TimestampNs newest_t_ns) const;

  ViInitializerOptions options_;
  core::SE3 T_b_c_visual_, T_b_c_;
  double line_delay_s_ = 0.0;
  double sigma_in_force_ = 0.0;  ///< scale sigma of the last applied estimate
  bool metric_ = false;
  bool initialized_ = false;
  std::size_t refinements_done_ = 0;
  core::TimestampNs vi_start_t_ns_ = 0;  ///< newest keyframe's time when the VI phase began
  /// How late the VI phase began for refine_after_s[0], in seconds of map (>= 0).
  double late_start_shift_s_ = 0.0;
  int attempts_ = 0;
  std::optional<optimize::InertialInitResult> last_;
};

}  // namespace panoair::slam
