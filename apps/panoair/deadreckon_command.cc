// panoair deadreckon: the IMU-only baseline. Integrates the sequence's IMU samples from the
// ground-truth state at the first image and writes the body pose at every image time. It is
// what a visual-inertial system degrades to without its camera, so every benchmark table can
// show how much the camera adds.

#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <memory>
#include <vector>

#include "apps/panoair/commands.h"
#include "apps/panoair/ground_truth_at.h"
#include "core/error.h"
#include "imu/strapdown.h"
#include "io/sequence_reader.h"
#include "io/tum.h"

namespace panoair::app {
namespace {

struct DeadReckonArgs {
  std::filesystem::path sequence;
  std::filesystem::path output;
  bool oracle_bias = true;
};

void RunDeadReckon(const DeadReckonArgs& args) {
  io::SequenceReader reader(args.sequence);
  if (!reader.has_ground_truth()) {
    throw core::InputError(args.sequence, 0,
                           "deadreckon needs state_groundtruth_estimate0/data.csv for the "
                           "initial state");
  }
  if (reader.num_images() == 0) throw core::InputError(args.sequence, 0, "no images");
  const core::TimestampNs t0 = reader.image_timestamps().front();
  const io::GroundTruthState start = GroundTruthAt(reader.ground_truth(), t0, args.sequence);

  imu::NavState initial;
  initial.t_ns = t0;
  initial.R_w_b = start.T_w_b.so3();
  initial.p_w = start.T_w_b.translation();
  initial.v_w = start.v_w;
  const Eigen::Vector3d g_w(0, 0, -reader.imu().noise.gravity_magnitude);
  const Eigen::Vector3d bg = args.oracle_bias ? start.bias_gyro : Eigen::Vector3d::Zero();
  const Eigen::Vector3d ba = args.oracle_bias ? start.bias_accel : Eigen::Vector3d::Zero();
  imu::StrapdownIntegrator integrator(initial, g_w, bg, ba);

  std::vector<io::StampedPose> poses;
  poses.reserve(reader.num_images());
  io::SequenceEvent event;
  imu::ImuSample last_sample;
  bool has_sample = false;
  while (reader.Next(&event)) {
    if (!event.is_image()) {
      if (event.imu.t_ns < t0) continue;
      integrator.Add(event.imu);
      last_sample = event.imu;
      has_sample = true;
      continue;
    }
    if (event.image.t_ns < t0) continue;
    // Bring the state to the image time by holding the last sample (same scheme as Add).
    imu::StrapdownIntegrator at_image = integrator;
    if (has_sample && event.image.t_ns > integrator.state().t_ns) {
      imu::ImuSample held = last_sample;
      held.t_ns = event.image.t_ns;
      at_image.Add(held);
    }
    const imu::NavState& s = at_image.state();
    poses.push_back({event.image.t_ns, core::SE3(s.R_w_b, s.p_w)});
  }
  io::WriteTum(args.output, poses);
  spdlog::info("deadreckon: {} poses written to {}", poses.size(), args.output.string());
}

}  // namespace

void AddDeadReckonCommand(CLI::App& root) {
  CLI::App* sub = root.add_subcommand(
      "deadreckon",
      "IMU-only baseline: integrates the IMU from the ground-truth state at the first image "
      "(position, attitude, velocity and, unless --zero-bias, biases) and writes the body pose "
      "at every image time as a TUM trajectory.");
  auto args = std::make_shared<DeadReckonArgs>();
  sub->add_option("--sequence", args->sequence, "sequence folder (EuRoC layout, with ground truth)")
      ->required();
  sub->add_option("--output", args->output, "TUM trajectory file to write")->required();
  sub->add_flag("--zero-bias{false}", args->oracle_bias,
                "start from zero biases instead of the true initial biases");
  sub->callback([args] { RunDeadReckon(*args); });
}

}  // namespace panoair::app
