#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "core/config.h"
#include "core/se3.h"
#include "core/time.h"
#include "sim/imu_simulator.h"
#include "sim/renderer.h"
#include "sim/trajectory.h"
#include "sim/world.h"

namespace panoair::sim {

/// Camera timing and mounting (scenario key `camera_rig`).
struct CameraRig {
  double rate_hz = 30.0;
  /// Camera in body (IMU) frame: camera z (forward) along body x, camera y (down) along body
  /// -z, then tilted a few degrees, with a lever arm of about 10 cm.
  core::SE3 T_b_c;
};

/// The camera-to-body rotation of a forward-looking camera on a body with x forward, z up,
/// before any tilt: columns are the camera axes in the body frame.
Eigen::Matrix3d ForwardCameraRotation();
/// ForwardCameraRotation() * Rx(tilt.x) * Ry(tilt.y) * Rz(tilt.z) (about camera axes,
/// degrees) with the camera centre at lever_arm_m in the body frame.
core::SE3 MakeCameraMount(const Eigen::Vector3d& lever_arm_m, const Eigen::Vector3d& tilt_deg);

/// One simulated sequence, as a scenario file describes it (keys in scenarios/README.md).
struct Scenario {
  std::filesystem::path file;
  std::string name;
  std::uint64_t seed = 1;
  /// Seed of the IMU's noise and biases alone (`panoair sim --imu-seed`): another realisation
  /// of the same flight's IMU, with the same trajectory, world and images. Unset: seed.
  std::optional<std::uint64_t> imu_seed;
  core::TimestampNs start_time_ns = 1'600'000'000'000'000'000;  ///< > 2^53, as real data
  TrajectoryOptions trajectory;
  /// "world": altitudes are world z; "terrain": above the ground under the body (hand-held).
  std::string altitude_reference = "world";
  long trajectory_line = 0;  ///< line of the `trajectory` key, for errors found when building
  ImuSimOptions imu;
  CameraRig rig;
  RenderOptions render;
  WorldOptions world;
  double world_clearance_m = 6.0;  ///< no solid geometry within this of the body path

  double duration_s() const { return trajectory.duration_s; }
  std::uint64_t ImuSeed() const { return imu_seed.value_or(seed); }
};

/// Reads a scenario strictly (unknown keys and bad values throw core::InputError naming the
/// file, line and key). duration_scale scales the duration and the length together (the
/// speed stays), and the number of yaw bursts; hovers and ramps shrink with short durations.
/// seed, when given, replaces the scenario's.
Scenario LoadScenario(const std::filesystem::path& file, double duration_scale = 1.0,
                      std::optional<std::uint64_t> seed = std::nullopt);

/// The `trajectory` mapping (Finish() inside); exposed for tests of single options.
TrajectoryOptions ParseTrajectoryOptions(core::ConfigNode& node, std::string* altitude_reference);

/// Builds the scenario's trajectory; the options that cannot be met throw core::InputError at
/// the scenario's `trajectory` line.
Trajectory BuildScenarioTrajectory(const Scenario& scenario,
                                   const Trajectory::GroundHeight& ground_height = nullptr);

}  // namespace panoair::sim
