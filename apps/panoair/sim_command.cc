// panoair sim: renders one simulated panoramic visual-inertial sequence from a scenario file.

#include <spdlog/spdlog.h>
#include <tbb/global_control.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "apps/panoair/commands.h"
#include "core/error.h"
#include "sim/scenario.h"
#include "sim/simulator.h"

namespace panoair::app {
namespace {

struct SimArgs {
  std::filesystem::path scenario;
  std::filesystem::path out;
  double duration_scale = 1.0;
  std::optional<std::uint64_t> seed;
  std::optional<std::uint64_t> imu_seed;
  std::filesystem::path images_from;
  int threads = 0;
  bool resume = false;
};

// "frames 120/2610  9.8 fps  ETA 4m15s" on one stderr line, redrawn at most twice a second.
class ProgressLine {
 public:
  using Clock = std::chrono::steady_clock;

  void operator()(std::size_t done, std::size_t total) {
    const Clock::time_point now = Clock::now();
    if (done < total && now - last_draw_ < std::chrono::milliseconds(500)) return;
    last_draw_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double fps = elapsed > 0.0 ? static_cast<double>(done) / elapsed : 0.0;
    const long eta = fps > 0.0 ? static_cast<long>(static_cast<double>(total - done) / fps) : 0;
    std::fprintf(stderr, "\rframes %zu/%zu  %.1f fps  ETA %ldm%02lds   ", done, total, fps,
                 eta / 60, eta % 60);
    if (done == total) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }

 private:
  Clock::time_point start_ = Clock::now();
  Clock::time_point last_draw_{};
};

void RunSim(const SimArgs& args) {
  if (args.threads < 0) throw core::InputError("--threads: expected 0 (all cores) or more");
  std::optional<tbb::global_control> limit;
  if (args.threads > 0) {
    limit.emplace(tbb::global_control::max_allowed_parallelism,
                  static_cast<std::size_t>(args.threads));
  }
  sim::Scenario scenario = sim::LoadScenario(args.scenario, args.duration_scale, args.seed);
  if (args.threads > 0) scenario.render.threads = args.threads;
  scenario.imu_seed = args.imu_seed;

  const auto start = std::chrono::steady_clock::now();
  const sim::Simulator simulator(scenario);
  const sim::Trajectory& traj = simulator.trajectory();
  spdlog::info(
      "scenario {} (seed {}, IMU seed {}): {} {:.0f} m in {:.1f} s, cruise {:.2f} m/s, turns r "
      "{:.1f} m, {} yaw bursts",
      scenario.name, scenario.seed, scenario.ImuSeed(), scenario.trajectory.pattern.pattern,
      traj.Length(), traj.duration_s(), traj.cruise_speed(), traj.turn_radius_m(),
      traj.yaw_bursts().size());
  spdlog::info("world {}: clearance to solids >= {:.1f} m, height above ground >= {:.1f} m",
               scenario.world.kind, simulator.min_clearance_m(),
               simulator.min_height_above_ground_m());
  spdlog::info("camera {}x{} {} {} at {} Hz: {} images; imu {} Hz", scenario.render.width,
               scenario.render.height, scenario.render.lighting, scenario.render.shutter,
               scenario.rig.rate_hz, simulator.image_offsets_ns().size(),
               scenario.imu.noise.rate_hz);

  ProgressLine progress;
  const auto report = [&progress](std::size_t done, std::size_t total) { progress(done, total); };
  if (!args.images_from.empty()) {
    const std::size_t taken = simulator.WriteWithImagesFrom(args.out, args.images_from);
    spdlog::info("took {} images from {}, wrote the IMU and ground truth", taken,
                 args.images_from.string());
  } else if (args.resume) {
    const std::size_t kept = simulator.Resume(args.out, report);
    spdlog::info("kept {} of {} images already written, rendered the rest", kept,
                 simulator.image_offsets_ns().size());
  } else {
    simulator.Write(args.out, report);
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  spdlog::info("wrote {} in {:.1f} s", args.out.string(), seconds);
}

}  // namespace

void AddSimCommand(CLI::App& root) {
  CLI::App* sub = root.add_subcommand(
      "sim",
      "Simulate one panoramic visual-inertial sequence (EuRoC layout, shared/spec/"
      "sequence-format.md): a UAV or hand-held trajectory from a scenario file, 1000 Hz IMU "
      "with noise and bias random walks, ground truth at the IMU rate, ERP images rendered "
      "from a generated world. Scenario keys: scenarios/README.md.");
  auto args = std::make_shared<SimArgs>();
  sub->add_option("--scenario", args->scenario, "scenario YAML file")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--out", args->out,
                  "output sequence folder (must not exist or be empty, unless --resume)")
      ->required();
  sub->add_option("--duration-scale", args->duration_scale,
                  "scale duration and length together (speed kept), e.g. 0.1 for a short "
                  "version")
      ->capture_default_str();
  sub->add_option("--seed", args->seed, "random seed (default: the scenario's)");
  sub->add_option("--imu-seed", args->imu_seed,
                  "seed of the IMU's noise and biases alone (default: --seed): another IMU "
                  "realisation of the same flight, same images");
  auto* images_from = sub->add_option(
      "--images-from", args->images_from,
      "take the images from this complete render of the same scenario, --seed and "
      "--duration-scale (checked; hard-linked, or copied) and write only the IMU and ground "
      "truth: with --imu-seed, a new IMU realisation in seconds");
  images_from->check(CLI::ExistingDirectory);
  sub->add_option("--threads", args->threads, "worker threads (0 = all cores)")
      ->capture_default_str();
  sub->add_flag("--resume", args->resume,
                "finish an interrupted render into --out: keep its complete images, render the "
                "rest (same scenario, --seed, --imu-seed and --duration-scale; checked first)")
      ->excludes(images_from);
  sub->callback([args] { RunSim(*args); });
}

}  // namespace panoair::app
