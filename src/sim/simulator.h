#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "core/se3.h"
#include "io/sensor_config.h"
#include "io/sequence_writer.h"
#include "sim/renderer.h"
#include "sim/scenario.h"
#include "sim/trajectory.h"
#include "sim/world.h"

namespace panoair::sim {

/// Called after each image is written: images done, images in total.
using SimProgress = std::function<void(std::size_t done, std::size_t total)>;

/// One simulated sequence: the scenario's trajectory, the world generated around it and the
/// renderer, ready to write a sequence folder (sequence-format.md).
class Simulator {
 public:
  /// Builds the trajectory, the world (kept clear of the body path) and the renderer; throws
  /// core::InputError naming the scenario when its options cannot be met, e.g. a path that goes
  /// below the ground.
  explicit Simulator(const Scenario& scenario);
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  /// Writes dir (which must not exist or be empty): IMU and ground truth at the IMU rate, then
  /// the images. Deterministic for the scenario's seed, whatever the thread count.
  void Write(const std::filesystem::path& dir, const SimProgress& progress = nullptr) const;

  /// Finishes a Write into dir that was interrupted (or writes dir anew if it does not exist or
  /// is empty). It first checks that dir holds this scenario's sequence: both sensor.yaml files,
  /// the IMU and the ground truth must equal what Write writes (core::InputError naming the
  /// first file and line that differ, before anything in dir changes), and the last complete
  /// image must equal its render again. Then it keeps every complete image, renders the others
  /// and rewrites cam0/data.csv. The result equals an uninterrupted Write byte for byte.
  /// Returns the number of images kept; progress counts kept images as done.
  std::size_t Resume(const std::filesystem::path& dir, const SimProgress& progress = nullptr) const;

  /// Writes dir (which must not exist or be empty) as Write would, but takes the images from
  /// images_dir, a complete render of the same trajectory and camera (another --imu-seed, say)
  /// instead of rendering them: IMU and ground truth are written, each image is hard-linked
  /// (copied where links fail, e.g. across file systems). images_dir must list exactly this
  /// scenario's image times, hold each image and have the same cam0/sensor.yaml, and its last
  /// image must equal its render again; otherwise core::InputError naming the file (and
  /// line), and dir is left as it was (removed, or emptied if it was an empty folder). Returns
  /// the number of images taken.
  std::size_t WriteWithImagesFrom(const std::filesystem::path& dir,
                                  const std::filesystem::path& images_dir) const;

  /// Camera pose in the world at sequence time t (s): T_w_b(t) * T_b_c.
  core::SE3 CameraPose(double t_s) const;
  /// Image timestamps as offsets (ns) from the sequence start; each exposure (and rolling
  /// readout) lies inside [0, duration].
  const std::vector<std::int64_t>& image_offsets_ns() const { return image_offsets_ns_; }
  io::CameraConfig camera_config() const;
  io::ImuConfig imu_config() const;

  const Scenario& scenario() const { return scenario_; }
  const Trajectory& trajectory() const { return *trajectory_; }
  const World& world() const { return *world_; }
  const Renderer& renderer() const { return *renderer_; }
  /// Smallest distance from the body path (sampled every 0.5 s) to solid geometry, and
  /// smallest height above the ground, both metres; computed once at construction.
  double min_clearance_m() const { return min_clearance_m_; }
  double min_height_above_ground_m() const { return min_height_above_ground_m_; }

 private:
  void WriteImuAndGroundTruth(io::SequenceWriter* writer) const;
  /// Image k of image_offsets_ns(), rendered with its own noise seed.
  cv::Mat RenderImage(std::size_t k) const;
  /// Renders and writes every image, except those marked in keep (if given), which the writer
  /// lists as already written.
  void WriteImages(io::SequenceWriter* writer, const SimProgress& progress,
                   const std::vector<char>* keep = nullptr) const;
  /// Complete images already in dir: keep[k] for image k; checks the last one against a render.
  std::vector<char> FindCompleteImages(const std::filesystem::path& dir) const;
  /// core::InputError unless dir's sensor files, IMU and ground truth equal what Write writes.
  void CheckSameSequence(const std::filesystem::path& dir) const;

  Scenario scenario_;
  std::optional<Trajectory> trajectory_;
  std::unique_ptr<World> world_;  // the renderer keeps a reference: a stable address
  std::unique_ptr<Renderer> renderer_;
  std::vector<std::int64_t> image_offsets_ns_;
  double min_clearance_m_ = 0.0;
  double min_height_above_ground_m_ = 0.0;
};

}  // namespace panoair::sim
