// panoair truthba: is a monocular map's shape the optimum of its observations, or a place the
// incremental mapping got stuck in? Runs the monocular pipeline (sequentially) on a simulated
// sequence, then a global bundle adjustment over the whole map twice: from the run's estimate,
// and from the true keyframe poses (carried into the map's frame and scale by a Sim3) with the
// landmarks re-triangulated there. Both reaching the same cost and shape means the observations
// themselves prefer that shape. --synthetic replaces the observations (all, or only their u or
// v coordinate) by exact projections of the landmarks' true points with Gaussian noise, which
// tells whether the shape comes from the measurements or from the estimator (docs/BENCHMARKS.md,
// session 12). Writes the keyframes (TUM) of the run and of both adjustments.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "apps/panoair/commands.h"
#include "apps/panoair/ground_truth_at.h"
#include "apps/panoair/map_truth.h"
#include "core/error.h"
#include "io/sequence_reader.h"
#include "io/tum.h"
#include "optimize/global_ba.h"
#include "sim/scenario.h"
#include "sim/simulator.h"
#include "slam/config.h"
#include "slam/system.h"

namespace panoair::app {
namespace {

struct TruthBaArgs {
  std::filesystem::path sequence;
  std::filesystem::path config;
  std::filesystem::path output;
  std::filesystem::path scenario;
  double duration_scale = 1.0;
  int iterations = 50;
  std::string synthetic = "none";
  double noise_px = 0.5;
};

// The non-bad keyframes in time order: the body's rotation at the camera centre (the
// monocular mount has no lever arm), as a monocular run's keyframes.txt.
std::vector<io::StampedPose> KeyframePoses(const map::Map& map) {
  std::vector<io::StampedPose> poses;
  for (const auto& [id, kf] : map.keyframes()) {
    if (!kf->bad) poses.push_back({kf->t_ns, kf->T_w_b});
  }
  std::sort(poses.begin(), poses.end(),
            [](const io::StampedPose& a, const io::StampedPose& b) { return a.t_ns < b.t_ns; });
  return poses;
}

void Report(const char* what, const optimize::BAStats& stats) {
  std::cout << what << ": " << stats.residuals << " residuals, cost " << stats.initial_cost
            << " -> " << stats.final_cost << " (" << stats.solve_ms << " ms)\n";
}

void RunTruthBa(const TruthBaArgs& args) {
  if (args.synthetic != "none" && args.scenario.empty()) {
    throw core::InputError(args.sequence, 0, "--synthetic needs --scenario (the world)");
  }
  std::filesystem::create_directories(args.output);
  io::SequenceReader reader(args.sequence);
  slam::SystemOptions options = slam::LoadSystemOptions(args.config);
  if (options.inertial.enabled) {
    throw core::InputError(args.config, 0,
                           "truthba needs a monocular configuration (inertial.enabled: false)");
  }
  if (!reader.has_ground_truth()) {
    throw core::InputError(args.sequence, 0, "truthba needs the sequence's ground truth");
  }
  options.sequential = true;
  slam::System system(reader.camera(), options);
  for (io::SequenceEvent event; reader.Next(&event);) {
    if (event.is_image())
      system.ProcessImage(event.image.index, event.image.t_ns, event.image.gray);
  }
  system.Finish();
  // The run is over: nothing else touches the map now.
  map::Map& map = const_cast<map::Map&>(system.map());
  const camera::Equirectangular camera(reader.camera().width, reader.camera().height);
  // The monocular system's mount: the camera's rotation, no lever arm (slam::System).
  const core::SE3 T_b_c(reader.camera().T_b_c.so3(), Eigen::Vector3d::Zero());
  const core::SE3 T_b_c_true = reader.camera().T_b_c;
  const std::vector<io::GroundTruthState>& gt = reader.ground_truth();
  const TrueCameraPose truth = [&](core::TimestampNs t_ns) {
    return GroundTruthAt(gt, t_ns, args.sequence).T_w_b * T_b_c_true;
  };
  io::WriteTum(args.output / "keyframes_run.txt", KeyframePoses(map));
  std::cout << map.num_keyframes() << " keyframes, " << map.num_landmarks() << " landmarks\n";

  optimize::GlobalBAOptions ba;
  ba.max_iterations = args.iterations;
  ba.remove_outliers = false;  // both adjustments see the same observations
  ba.num_threads = 2;
  Report("BA from the estimate", optimize::GlobalBundleAdjustment(map, camera, T_b_c, ba));
  io::WriteTum(args.output / "keyframes_ba_estimate.txt", KeyframePoses(map));

  const core::Sim3 S = AlignMapToTruth(map, T_b_c, truth);
  SetKeyframesToTruth(&map, T_b_c, truth, S);
  if (args.synthetic == "none") {
    std::cout << "re-triangulated " << RetriangulateLandmarks(&map, T_b_c) << " landmarks\n";
  } else {
    const sim::Scenario scenario = sim::LoadScenario(args.scenario, args.duration_scale);
    const sim::Simulator simulator(scenario);
    const auto points = CastLandmarksIntoWorld(map, simulator, truth);
    const SyntheticPart part = args.synthetic == "u"   ? SyntheticPart::kU
                               : args.synthetic == "v" ? SyntheticPart::kV
                                                       : SyntheticPart::kBoth;
    std::mt19937 rng(7);
    std::cout << "synthetic " << args.synthetic << ": "
              << ReplaceWithSyntheticObservations(&map, camera, points, truth, S, part,
                                                  args.noise_px, &rng)
              << " observations of " << points.size() << " landmarks\n";
  }
  Report("BA from the truth", optimize::GlobalBundleAdjustment(map, camera, T_b_c, ba));
  io::WriteTum(args.output / "keyframes_ba_truth.txt", KeyframePoses(map));
}

}  // namespace

void AddTruthBaCommand(CLI::App& root) {
  CLI::App* sub = root.add_subcommand(
      "truthba",
      "Diagnostic: a monocular run, then a global BA of its map from the estimate and from the "
      "true poses (optionally on synthetic observations): is the map's shape the optimum of "
      "its observations?");
  auto args = std::make_shared<TruthBaArgs>();
  sub->add_option("--sequence", args->sequence, "simulated sequence folder")
      ->required()
      ->check(CLI::ExistingDirectory);
  sub->add_option("--config", args->config, "monocular configuration, e.g. config/erp_mono.yaml")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--output", args->output, "folder for the keyframe files")->required();
  sub->add_option("--iterations", args->iterations, "iterations of each global BA")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  sub->add_option("--synthetic", args->synthetic,
                  "none, or replace the observations' both / u / v coordinates by exact "
                  "projections of the true points plus noise")
      ->check(CLI::IsMember({"none", "both", "u", "v"}))
      ->capture_default_str();
  sub->add_option("--noise", args->noise_px, "synthetic noise, level-0 pixels x eta^level")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--scenario", args->scenario, "the sequence's scenario file (for --synthetic)")
      ->check(CLI::ExistingFile);
  sub->add_option("--duration-scale", args->duration_scale, "as given to panoair sim")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->callback([args] { RunTruthBa(*args); });
}

}  // namespace panoair::app
