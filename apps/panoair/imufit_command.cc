// panoair imufit: does a trajectory agree with the IMU? The inertial-only MAP estimate of scale,
// gravity and biases (slam::FitInertialTrajectory) on a run's keyframes, or on the ground truth
// at the same times. On the ground truth it reads scale ~1 and the true biases; on a metric
// estimate, a scale away from 1 means the IMU disagrees with the estimate's size, and a scale
// ~1 with other biases means an IMU-consistent but differently shaped estimate. With the true
// rotations under the estimate's positions (--true-rotations), the fit tells whether the
// estimate's rotations are what makes the IMU accept a wrong size (docs/BENCHMARKS.md,
// session 13).

#include <CLI/CLI.hpp>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/panoair/commands.h"
#include "apps/panoair/ground_truth_at.h"
#include "core/error.h"
#include "eval/alignment.h"
#include "eval/trajectory_input.h"
#include "io/ground_truth.h"
#include "io/imu_csv.h"
#include "io/sensor_config.h"
#include "slam/inertial_fit.h"

namespace panoair::app {
namespace {

struct ImuFitArgs {
  std::filesystem::path sequence;
  std::filesystem::path poses;
  bool ground_truth = false;
  bool camera_centred = false;
  bool true_rotations = false;
  double from_s = 0.0;
  double to_s = 1e9;
  double position_sigma_m = 0.01;
  std::filesystem::path json;
};

void RunImuFit(const ImuFitArgs& args) {
  const io::ImuConfig imu = io::ReadImuConfig(args.sequence / "imu0/sensor.yaml");
  const std::vector<io::StampedPose> all = eval::ReadTrajectory(args.poses);
  std::vector<io::StampedPose> poses;
  for (const io::StampedPose& p : all) {
    const double t_s = 1e-9 * static_cast<double>(p.t_ns - all.front().t_ns);
    if (t_s >= args.from_s && t_s <= args.to_s) poses.push_back(p);
  }
  if (poses.size() < 3) {
    throw core::InputError(args.poses, 0, "fewer than 3 poses in the window");
  }
  if (args.ground_truth && args.true_rotations) {
    throw core::InputError(args.poses, 0, "--ground-truth and --true-rotations exclude each other");
  }
  if (args.ground_truth || args.true_rotations) {
    const std::vector<io::GroundTruthState> gt =
        io::ReadEurocGroundTruth(args.sequence / "state_groundtruth_estimate0/data.csv");
    std::vector<core::SE3> T_gt_b;
    for (const io::StampedPose& p : poses) {
      T_gt_b.push_back(GroundTruthAt(gt, p.t_ns, args.sequence).T_w_b);
    }
    if (args.ground_truth) {
      for (std::size_t i = 0; i < poses.size(); ++i) poses[i].T_w_b = T_gt_b[i];
    } else {
      std::vector<core::SE3> T_est_b;
      for (const io::StampedPose& p : poses) T_est_b.push_back(p.T_w_b);
      const std::vector<core::SE3> T_true_rotations = eval::WithTrueRotations(T_est_b, T_gt_b);
      for (std::size_t i = 0; i < poses.size(); ++i) poses[i].T_w_b = T_true_rotations[i];
    }
  }
  std::vector<imu::ImuSample> samples;
  io::ImuCsvReader reader(args.sequence / "imu0/data.csv");
  for (imu::ImuSample s; reader.Next(&s);) {
    if (s.t_ns + core::SecondsToNs(1.0) < poses.front().t_ns) continue;
    if (s.t_ns > poses.back().t_ns + core::SecondsToNs(1.0)) break;
    samples.push_back(s);
  }
  slam::InertialFitOptions options;
  options.solver.visual_position_sigma_m = args.position_sigma_m;
  if (args.camera_centred && !args.ground_truth) {
    options.t_b_c = io::ReadCameraConfig(args.sequence / "cam0/sensor.yaml").T_b_c.translation();
  }
  const optimize::InertialInitResult r =
      slam::FitInertialTrajectory(poses, samples, imu.noise, options);
  const double span_s = 1e-9 * static_cast<double>(poses.back().t_ns - poses.front().t_ns);
  std::cout << (args.ground_truth     ? "ground truth"
                : args.true_rotations ? "poses with the true rotations"
                                      : "poses")
            << ", " << poses.size() << " poses over " << span_s
            << " s: " << optimize::ToString(r.status) << "\n"
            << "  scale " << r.scale << " (sigma " << 100 * r.scale_sigma << " %), normalised cost "
            << r.normalized_cost << ", " << r.iterations << " iterations in " << r.solve_time_s
            << " s\n"
            << "  bias accel (" << r.bias.accel.transpose() << ") m/s^2, gyro ("
            << r.bias.gyro.transpose() << ") rad/s\n";
  if (!args.json.empty()) {
    nlohmann::json j;
    j["status"] = optimize::ToString(r.status);
    j["poses"] = poses.size();
    j["span_s"] = span_s;
    j["scale"] = r.scale;
    j["scale_sigma"] = r.scale_sigma;
    j["normalized_cost"] = r.normalized_cost;
    j["iterations"] = r.iterations;
    j["solve_time_s"] = r.solve_time_s;
    j["bias_accel"] = {r.bias.accel.x(), r.bias.accel.y(), r.bias.accel.z()};
    j["bias_gyro"] = {r.bias.gyro.x(), r.bias.gyro.y(), r.bias.gyro.z()};
    std::ofstream out(args.json);
    out << j.dump(2) << "\n";
    if (!out) throw core::InputError(args.json, 0, "cannot write");
  }
}

}  // namespace

void AddImuFitCommand(CLI::App& root) {
  CLI::App* sub = root.add_subcommand(
      "imufit",
      "Does a trajectory agree with the IMU? The inertial-only estimate (scale, gravity, "
      "biases; ORB-SLAM3's inertial-only optimisation) of the poses of a TUM file, with the "
      "sequence's IMU preintegrated between them. Scale ~1 on a metric estimate means the IMU "
      "accepts its size.");
  auto args = std::make_shared<ImuFitArgs>();
  sub->add_option("--sequence", args->sequence, "sequence folder (imu0/, cam0/, ground truth)")
      ->required()
      ->check(CLI::ExistingDirectory);
  sub->add_option("--poses", args->poses, "TUM poses, e.g. a run's keyframes.txt")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_flag("--ground-truth", args->ground_truth,
                "fit the ground truth at the poses' times instead of the poses");
  sub->add_flag("--true-rotations", args->true_rotations,
                "keep the poses' positions but take the ground truth's rotations: do the "
                "estimate's rotations make the IMU accept its size?");
  sub->add_flag("--camera-centred", args->camera_centred,
                "the poses are of the camera centre (a monocular run's): use cam0's lever arm");
  sub->add_option("--from", args->from_s, "window start, seconds after the first pose")
      ->capture_default_str();
  sub->add_option("--to", args->to_s, "window end, seconds after the first pose");
  sub->add_option("--position-sigma", args->position_sigma_m,
                  "noise of the poses' positions, in their units")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_option("--json", args->json, "also write the result as JSON");
  sub->callback([args] { RunImuFit(*args); });
}

}  // namespace panoair::app
