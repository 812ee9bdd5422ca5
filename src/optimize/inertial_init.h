#pragma once

#include <Eigen/Core>
#include <memory>
#include <span>
#include <vector>

#include "core/se3.h"
#include "core/so3.h"
#include "core/time.h"
#include "imu/bias.h"
#include "imu/preintegration.h"
#include "map/ids.h"

namespace panoair::map {
class Map;
}  // namespace panoair::map

namespace panoair::optimize {

/// One keyframe of the inertial-only initialisation, in time order.
struct InertialInitKeyframe {
  core::TimestampNs t_ns = 0;
  /// Body pose in the visual world V (arbitrary orientation and scale; the positions are up
  /// to the unknown scale, the rotations are exact). Held fixed by the solver.
  core::SE3 T_w_b;
  /// The IMU preintegrated from the previous keyframe of the list to this one; null only for
  /// the first keyframe.
  std::shared_ptr<const imu::Preintegrated> from_previous;
  /// Velocity guess in V's units (m/s once V is metric). Used by RefineInertial only;
  /// InitializeInertial computes its own guess.
  Eigen::Vector3d v_w = Eigen::Vector3d::Zero();
};

/// Options of the inertial-only MAP estimate. The defaults are ORB-SLAM3's first
/// initialisation of a monocular map (LocalMapping::InitializeIMU(1e2, 1e10): two seconds and
/// ten keyframes at least) except for the accelerometer-bias prior and the visual pose noise,
/// see below.
struct InertialInitOptions {
  double gravity_magnitude = 9.81;  ///< m/s^2
  /// Gaussian priors on the shared biases, as information (inverse variance per axis) about
  /// `bias_prior` (ORB-SLAM3 EdgePriorGyro / EdgePriorAcc, centred on zero). 0 drops a prior.
  ///
  /// Gyroscope: ORB-SLAM3's 1e2 (rad/s)^-2, sigma 0.1 rad/s, i.e. practically free: the
  /// rotation residuals observe the gyro bias well.
  ///
  /// Accelerometer: ORB-SLAM3 uses 1e10 for monocular (sigma 1e-5 m/s^2: b_a fixed at zero)
  /// and 1e5 for stereo at the first initialisation. A fixed-zero b_a leaks the true bias into
  /// the gravity direction (b_a / g ~ 0.3 deg for 0.05 m/s^2) and into the scale (up to
  /// b_a / |a| ~ 5 % for 1 m/s^2 of excitation), so the default is a prior with the bias
  /// spread that the simulator draws for the Insta360 X3 (sigma 0.05 m/s^2, information 400):
  /// the bias is estimated where rotations make it observable and stays near zero where not.
  /// Set 1e10 for ORB-SLAM3's exact behaviour.
  double prior_gyro_bias_information = 1e2;
  double prior_accel_bias_information = 4e2;
  imu::ImuBias bias_prior;

  /// Gates before solving: ORB-SLAM3 waits for 10 keyframes over 2 s (monocular).
  int min_keyframes = 10;
  double min_duration_s = 2.0;
  /// Standard deviation over the intervals of the mean world acceleration that the IMU
  /// measures, R_i dV_ij / dT_ij (m/s^2; gravity, constant over the window, drops out). Below
  /// it the motion cannot separate scale from velocity (hover, constant velocity).
  double min_acceleration_excitation = 0.1;
  /// Gates after solving: the relative standard deviation of the scale and the standard
  /// deviation of the gravity direction from the inverse Hessian of the inertial problem
  /// (the visual poses taken as exact, so the figures are optimistic: they flag
  /// ill-conditioning, they do not certify accuracy).
  double max_scale_sigma = 0.02;
  double max_gravity_sigma_rad = 0.02;
  /// The scale must lie in [min_scale, max_scale] (sanity: the visual map's unit is of the
  /// order of its initial baseline or median depth).
  double min_scale = 1e-3;
  double max_scale = 1e3;

  int max_iterations = 200;  ///< ORB-SLAM3 InertialOptimization runs 200 iterations

  /// Noise of the visual keyframe poses (metres, radians per axis), added to the residuals'
  /// covariance. ORB-SLAM3 takes the poses as exact (0), but the scale comes from the second
  /// differences of the visual positions, and with the IMU's tiny position covariance
  /// (~1e-5 m over 0.2 s) millimetres of visual noise then dominate and least squares shrinks
  /// the scale (measured on the tests' flight, keyframes 0.2 s apart, 1 m/s^2: 2 mm of noise
  /// gives -7 % of scale, 5 mm -34 %, all reported as well conditioned). Modelled, the same
  /// windows give 0.06 % and 0.08 %, and the scale sigma grows with the noise, so that noisier
  /// poses fail the max_scale_sigma gate instead of passing with a wrong scale. The defaults,
  /// 2 mm and 0.05 deg, suit a panoramic front end after local BA at a few metres of depth;
  /// set the figures of the front end at hand.
  double visual_position_sigma_m = 0.002;
  double visual_rotation_sigma_rad = 1e-3;
  /// How the positions' noise enters: true, as one metric offset per keyframe with a Gaussian
  /// prior of visual_position_sigma_m (errors in variables, p_metric = s p + d: each keyframe's
  /// noise is shared by its two intervals, as it is); false, as an added covariance per interval
  /// that ignores that correlation. Per interval the second difference of positions 0.2 s apart
  /// carries 6 sigma^2 / dT^4 of noise, so the added covariance made denser keyframes *less*
  /// informative: on seq02 x0.4 with every keyframe kept, the estimate after 2.5 s of map had
  /// a scale sigma of 524 % and a scale of 0.23 of the final one (docs/BENCHMARKS.md, session 9).
  bool model_position_offsets = true;
  /// Consecutive keyframes closer than this (s) are merged for the solve (their
  /// preintegrations joined, the velocities of the merged ones propagated with the IMU
  /// afterwards): longer intervals reduce the visual noise on the implied accelerations as
  /// 1 / dT^2, at the price of fewer residuals. 0 uses every keyframe (ORB-SLAM3); with the
  /// visual noise modelled, merging did not improve the tests' accuracy.
  double min_interval_s = 0.0;

  /// Throws std::invalid_argument naming the first out-of-range field.
  void Check() const;
};

/// Why an initialisation failed; the caller retries with more keyframes.
enum class InertialInitStatus {
  kSuccess,
  kTooFewKeyframes,
  kTooShort,
  kInsufficientExcitation,
  kNoConvergence,
  kBadScale,
  kPoorlyConditioned,
};
const char* ToString(InertialInitStatus status);

/// The estimate. The new world N is gravity-aligned with z up and metric:
///   p_N = scale * R_wg^T p_V,  R_N_b = R_wg^T R_V_b,
/// which is Map::ApplyScaledRotation(R_wg.Inverse(), scale). Its yaw (about gravity) is that
/// of the minimal rotation taking V's gravity direction to -z; the origin is V's.
struct InertialInitResult {
  bool success = false;
  InertialInitStatus status = InertialInitStatus::kTooFewKeyframes;
  double scale = 1.0;  ///< metres per unit of V
  /// Rotation of the gravity-aligned frame into V: g_V = R_wg (0, 0, -gravity_magnitude).
  core::SO3 R_wg;
  imu::ImuBias bias;  ///< shared by all keyframes
  /// Per keyframe, metric (m/s), in N: v_N = scale R_wg^T v_V.
  std::vector<Eigen::Vector3d> velocities;

  double initial_cost = 0.0;  ///< Ceres cost (1/2 sum of squared whitened residuals)
  double final_cost = 0.0;
  /// 2 final_cost / (number of residuals - number of unknowns): ~1 when the visual poses are
  /// exact and the IMU noise model right; grows with visual pose errors.
  double normalized_cost = 0.0;
  int iterations = 0;
  double solve_time_s = 0.0;

  /// Quality: relative standard deviation of the scale (the std of log s), standard deviation
  /// of the gravity direction (rad, the larger of its two axes), both from the inverse Hessian,
  /// and the acceleration excitation (m/s^2, see InertialInitOptions).
  double scale_sigma = 0.0;
  double gravity_sigma_rad = 0.0;
  double acceleration_excitation = 0.0;
  /// The closed-form guess the solver started from (diagnostic): scale, and |g| as the linear
  /// system estimated it (m/s^2; near gravity_magnitude when the guess is good).
  double linear_scale = 0.0;
  double linear_gravity_norm = 0.0;
};

/// Inertial-only MAP initialisation (Campos et al., "Inertial-Only Optimization for
/// Visual-Inertial Initialization", ICRA 2020; ORB-SLAM3, Campos et al., T-RO 2021,
/// Optimizer::InertialOptimization). With the visual poses fixed, estimates the scale s
/// (as log s, so s > 0), the gravity direction R_wg (2 dof: R_wg Rx(a) Ry(b), rotations about
/// the gravity frame's x and y), one gyro and one accel bias with Gaussian priors, and every
/// keyframe's velocity u_i up to scale (metric velocity s u_i, ORB-SLAM3 EdgeInertialGS):
///
///   r_R = Log(dR(b_g)^T R_i^T R_j)
///   r_v = R_i^T (s (u_j - u_i) - g dT) - dV(b)
///   r_p = R_i^T (s (p_j - p_i - u_i dT) + d_j - d_i - 1/2 g dT^2) - dP(b),  g = R_wg (0, 0, -G),
///
/// each whitened by the preintegration's covariance; d_k is keyframe k's metric position offset
/// with the prior d_k / visual_position_sigma_m (model_position_offsets; otherwise d = 0 and that
/// noise is added to each interval's covariance). Ceres' dogleg trust region, one thread,
/// deterministic.
///
/// Starting point, closed form: the gyro bias from the rotation residuals alone (Gauss-Newton,
/// as VINS-Mono's solveGyroscopeBias), then the linear system of the velocity and position
/// residuals in [metric velocities, g (free norm), s] with b_a at its prior (Mur-Artal and
/// Tardos, "Visual-Inertial Monocular SLAM with Map Reuse", RA-L 2017; VINS-Mono's
/// LinearAlignment). Should it give a non-positive scale, ORB-SLAM3's own guess is used: the
/// gravity direction of -sum R_i dV_ij, velocities from position differences, s = 1.
///
/// Fails (success = false, status says why) on too few keyframes, too short a window, too
/// little acceleration excitation, a solver that did not converge, a scale outside the
/// options' range, or a poorly conditioned scale or gravity. Throws std::invalid_argument for
/// a keyframe after the first without preintegration.
InertialInitResult InitializeInertial(std::span<const InertialInitKeyframe> keyframes,
                                      const InertialInitOptions& options = {});

/// The same estimate started from the current state, for the refinements that ORB-SLAM3 runs
/// after the first VI BA (at 5 s with priors (1, 1e5), at 15 s without priors: pass them in
/// options): the keyframes are in the gravity-aligned metric world, v_w their velocities, and
/// the solver starts from s = 1, R_wg = identity and `bias`. The result is applied as for
/// InitializeInertial; it returns s ~ 1 and R_wg ~ identity (tilt only: the chart about the
/// identity has no yaw). slam::ViInitializer does not use it: after VI BAs the velocities
/// belong to a map bent to the current scale, so it solves InitializeInertial afresh on the
/// visual optimum instead (docs/BENCHMARKS.md, session 3).
InertialInitResult RefineInertial(std::span<const InertialInitKeyframe> keyframes,
                                  const imu::ImuBias& bias,
                                  const InertialInitOptions& options = {});

/// The ids of the map's inertial chain in time order: from the first keyframe with `inertial`
/// whose previous keyframe is not in the map, along KeyframeInertial::next, up to a keyframe
/// without a preintegration. Call under the map's lock.
std::vector<map::KeyframeId> InertialChain(const map::Map& map);

/// The map's inertial chain in time order: from the first keyframe with `inertial` along
/// KeyframeInertial::next, each with its pose, velocity and preintegration (the first
/// keyframe's preintegration is dropped). Call under the map's lock.
std::vector<InertialInitKeyframe> CollectInertialKeyframes(const map::Map& map);

}  // namespace panoair::optimize
