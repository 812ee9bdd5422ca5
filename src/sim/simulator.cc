#include "sim/simulator.h"

#include <tbb/parallel_pipeline.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "core/error.h"
#include "sim/imu_simulator.h"
#include "sim/random.h"

namespace panoair::sim {
namespace {

constexpr std::uint64_t kStreamWorld = 100, kStreamImageNoise = 1'000'000;
// Below this the body (and the camera under it) would be in the ground.
constexpr double kMinHeightAboveGroundM = 0.3;

// Path samples for the world's keep-clear test are spaced at most this fraction of the
// clearance apart; with the clearance inflated by kClearanceMargin the whole path between
// samples keeps the clearance: sqrt(1.01^2 - 0.1^2) > 1.
constexpr double kSampleSpacing = 0.2, kClearanceMargin = 1.01;

std::vector<Eigen::Vector3d> KeepClearPath(const Trajectory& trajectory, const Scenario& s) {
  const double spacing_m = kSampleSpacing * s.world_clearance_m;
  // Jitter and corners take the speed a little above cruise.
  const double max_speed = 1.25 * std::max(trajectory.cruise_speed(), 0.1);
  const double step_s = std::clamp(spacing_m / max_speed, 0.02, 1.0);
  std::vector<Eigen::Vector3d> path = trajectory.SamplePositions(step_s);
  if (s.altitude_reference != "terrain" || s.world.terrain_amplitude_m <= 0.0) return path;
  // The terrain (unknown until the world exists) will lift the path by up to its amplitude:
  // keep the whole band of heights clear.
  const int k = static_cast<int>(std::ceil(s.world.terrain_amplitude_m / spacing_m));
  std::vector<Eigen::Vector3d> band;
  band.reserve(path.size() * (2 * k + 1));
  for (const Eigen::Vector3d& p : path) {
    for (int i = -k; i <= k; ++i) band.push_back(p + Eigen::Vector3d(0.0, 0.0, i * spacing_m));
  }
  return band;
}

}  // namespace

Simulator::Simulator(const Scenario& scenario) : scenario_(scenario) {
  trajectory_.emplace(BuildScenarioTrajectory(scenario_));
  world_ = std::make_unique<World>(World::Generate(
      scenario_.world, MixSeed(scenario_.seed, kStreamWorld),
      KeepClearPath(*trajectory_, scenario_), kClearanceMargin * scenario_.world_clearance_m));
  if (scenario_.altitude_reference == "terrain") {
    const World& world = *world_;
    trajectory_.emplace(BuildScenarioTrajectory(
        scenario_, [&world](double x, double y) { return world.TerrainHeight(x, y); }));
  }
  try {
    renderer_ = std::make_unique<Renderer>(*world_, scenario_.render);
  } catch (const std::invalid_argument& e) {
    throw core::InputError(scenario_.file, 0, std::string("camera: ") + e.what());
  }

  min_clearance_m_ = std::numeric_limits<double>::infinity();
  min_height_above_ground_m_ = std::numeric_limits<double>::infinity();
  double t_lowest = 0.0;
  const double duration = trajectory_->duration_s();
  for (double t = 0.0; t <= duration; t += 0.5) {
    const Eigen::Vector3d p = trajectory_->Evaluate(t).p_w;
    min_clearance_m_ = std::min(min_clearance_m_, world_->DistanceToSolid(p));
    const double h = p.z() - world_->TerrainHeight(p.x(), p.y());
    if (h < min_height_above_ground_m_) {
      min_height_above_ground_m_ = h;
      t_lowest = t;
    }
  }
  if (min_height_above_ground_m_ < kMinHeightAboveGroundM) {
    std::ostringstream msg;
    msg << "trajectory: the body is " << min_height_above_ground_m_
        << " m above the ground at t = " << t_lowest
        << " s; raise altitude_m / altitude_profile or use altitude_reference: terrain";
    throw core::InputError(scenario_.file, scenario_.trajectory_line, msg.str());
  }

  // Each image's exposure and rolling readout stay inside [0, duration]; the first image sits
  // on the IMU grid, the later ones at exact multiples of the frame period from it.
  const double half_rows = scenario_.render.shutter == "rolling"
                               ? 0.5 * scenario_.render.height * scenario_.render.line_delay_s
                               : 0.0;
  const double half_span_s = 0.5 * renderer_->exposure_s() + half_rows;
  const double imu_period_ns = 1e9 / scenario_.imu.noise.rate_hz;
  const std::int64_t first_ns =
      std::llround(std::ceil(half_span_s * 1e9 / imu_period_ns) * imu_period_ns);
  const double last_ns = (duration - half_span_s) * 1e9;
  for (std::int64_t k = 0;; ++k) {
    const std::int64_t t_ns =
        first_ns + std::llround(static_cast<double>(k) * 1e9 / scenario_.rig.rate_hz);
    if (static_cast<double>(t_ns) > last_ns) break;
    image_offsets_ns_.push_back(t_ns);
  }
}

Simulator::~Simulator() = default;

core::SE3 Simulator::CameraPose(double t_s) const {
  return trajectory_->Pose(t_s) * scenario_.rig.T_b_c;
}

io::CameraConfig Simulator::camera_config() const {
  io::CameraConfig c;
  c.width = scenario_.render.width;
  c.height = scenario_.render.height;
  c.rate_hz = scenario_.rig.rate_hz;
  c.shutter = scenario_.render.shutter;
  c.line_delay_s = scenario_.render.shutter == "rolling" ? scenario_.render.line_delay_s : 0.0;
  c.T_b_c = scenario_.rig.T_b_c;
  return c;
}

io::ImuConfig Simulator::imu_config() const {
  io::ImuConfig c;
  c.noise = scenario_.imu.noise;
  return c;
}

void Simulator::Write(const std::filesystem::path& dir, const SimProgress& progress) const {
  io::SequenceWriter writer(dir, camera_config(), imu_config());
  WriteImuAndGroundTruth(&writer);
  writer.Flush();  // on disk whole before the long part: a stopped render can be resumed
  WriteImages(&writer, progress);
  writer.Close();
}

void Simulator::WriteImuAndGroundTruth(io::SequenceWriter* writer) const {
  ImuSimulator imu(*trajectory_, scenario_.imu, scenario_.ImuSeed(), scenario_.start_time_ns);
  imu::ImuSample sample;
  io::GroundTruthState truth;
  while (imu.Next(&sample, &truth)) {
    writer->AddImu(sample);
    writer->AddGroundTruth(truth);
  }
}

cv::Mat Simulator::RenderImage(std::size_t k) const {
  const auto T_w_c_at = [this](double t_s) { return CameraPose(t_s); };
  return renderer_->Render(T_w_c_at, core::NsToSeconds(image_offsets_ns_[k]),
                           MixSeed(scenario_.seed, kStreamImageNoise + k));
}

void Simulator::WriteImages(io::SequenceWriter* writer, const SimProgress& progress,
                            const std::vector<char>* keep) const {
  struct Frame {
    std::size_t index = 0;
    cv::Mat image;  // empty for a kept image
  };
  const std::size_t total = image_offsets_ns_.size();
  std::size_t next = 0, done = 0;
  const auto kept = [keep](std::size_t k) { return keep != nullptr && (*keep)[k] != 0; };
  // Two frames in flight: one renders while the other is encoded and written, in order.
  tbb::parallel_pipeline(
      2, tbb::make_filter<void, std::size_t>(tbb::filter_mode::serial_in_order,
                                             [&](tbb::flow_control& fc) -> std::size_t {
                                               if (next >= total) {
                                                 fc.stop();
                                                 return 0;
                                               }
                                               return next++;
                                             }) &
             tbb::make_filter<std::size_t, Frame>(
                 tbb::filter_mode::parallel,
                 [&](std::size_t k) {
                   return Frame{k, kept(k) ? cv::Mat() : RenderImage(k)};
                 }) &
             tbb::make_filter<Frame, void>(tbb::filter_mode::serial_in_order, [&](const Frame& f) {
               const core::TimestampNs t_ns = scenario_.start_time_ns + image_offsets_ns_[f.index];
               if (kept(f.index)) {
                 writer->AddExistingImage(t_ns);
               } else {
                 writer->AddImage(t_ns, f.image);
               }
               ++done;
               if (progress) progress(done, total);
             }));
}

}  // namespace panoair::sim
