#include "slam/inertial_fit.h"

#include <memory>
#include <stdexcept>
#include <string>

#include "imu/preintegrate_samples.h"
#include "optimize/inertial_init_lever_arm.h"

namespace panoair::slam {

optimize::InertialInitResult FitInertialTrajectory(std::span<const io::StampedPose> poses,
                                                   std::span<const imu::ImuSample> samples,
                                                   const imu::NoiseParams& noise,
                                                   const InertialFitOptions& options) {
  if (poses.size() < 3) throw std::invalid_argument("the inertial fit needs at least 3 poses");
  if (samples.empty() || poses.front().t_ns < samples.front().t_ns ||
      poses.back().t_ns > samples.back().t_ns) {
    throw std::invalid_argument("the poses reach outside the IMU samples' time span");
  }
  std::vector<optimize::InertialInitKeyframe> chain(poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    if (i > 0 && poses[i].t_ns <= poses[i - 1].t_ns) {
      throw std::invalid_argument("the poses are not in strictly increasing time (pose " +
                                  std::to_string(i) + ")");
    }
    chain[i].t_ns = poses[i].t_ns;
    chain[i].T_w_b = poses[i].T_w_b;
    if (i > 0) {
      // Linearised at zero bias: the solver's bias is a first-order correction about it, and
      // the sensors' biases are small (a few 1e-2 m/s^2, 1e-3 rad/s).
      chain[i].from_previous = std::make_shared<imu::Preintegrated>(
          imu::PreintegrateBetween(samples, poses[i - 1].t_ns, poses[i].t_ns, {}, noise));
    }
  }
  optimize::InertialInitOptions solver = options.solver;
  solver.gravity_magnitude = noise.gravity_magnitude;
  solver.min_keyframes = 3;
  solver.min_duration_s = 0;
  solver.min_acceleration_excitation = 0;
  solver.max_scale_sigma = 1e3;
  solver.max_gravity_sigma_rad = 1e3;
  return optimize::InitializeInertialWithLeverArm(chain, options.t_b_c, solver);
}

}  // namespace panoair::slam
