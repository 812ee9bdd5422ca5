// Simulator::WriteWithImagesFrom: a sequence that shares its images with an earlier render.
// The IMU is cheap to simulate and the images are not: another IMU noise realisation of the
// same flight (--imu-seed) needs only the IMU and the ground truth written anew.

#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <string>
#include <system_error>
#include <utility>

#include "core/error.h"
#include "sim/same_text.h"
#include "sim/simulator.h"

namespace panoair::sim {
namespace {

namespace fs = std::filesystem;

constexpr const char* kOtherImages =
    "differs from what this scenario writes (another scenario, camera, --seed or "
    "--duration-scale?); take the images from a render of the same ones";

// Undoes a write into a folder on scope exit unless Keep() was called: removes the folder,
// or, if it existed (empty) before, what was written into it.
class RemoveUnlessKept {
 public:
  RemoveUnlessKept(fs::path dir, bool existed) : dir_(std::move(dir)), existed_(existed) {}
  ~RemoveUnlessKept() {
    if (keep_) return;
    std::error_code ignored;
    if (!existed_) {
      fs::remove_all(dir_, ignored);
      return;
    }
    for (const fs::directory_entry& e : fs::directory_iterator(dir_, ignored)) {
      fs::remove_all(e.path(), ignored);
    }
  }
  void Keep() { keep_ = true; }

 private:
  fs::path dir_;
  bool existed_;
  bool keep_ = false;
};

// A hard link where the file system allows it, else a copy.
void LinkOrCopy(const fs::path& from, const fs::path& to) {
  std::error_code link_error;
  fs::create_hard_link(from, to, link_error);
  if (!link_error) return;
  std::error_code copy_error;
  if (!fs::copy_file(from, to, copy_error)) {
    throw core::InputError(
        from, 0, "could not be linked or copied to " + to.string() + ": " + copy_error.message());
  }
}

}  // namespace

std::size_t Simulator::WriteWithImagesFrom(const fs::path& dir, const fs::path& images_dir) const {
  const fs::path from = images_dir / "cam0";
  if (!fs::is_directory(from / "data")) {
    throw core::InputError(from / "data", 0, "missing: not a folder panoair sim wrote");
  }
  const io::CameraConfig camera = camera_config();
  const auto file_name = [&](std::size_t k) {
    return io::SequenceWriter::ImageFileName(scenario_.start_time_ns + image_offsets_ns_[k]);
  };
  // Every image first (cheap), then the last one against its render (one render).
  for (std::size_t k = 0; k < image_offsets_ns_.size(); ++k) {
    if (!fs::is_regular_file(from / "data" / file_name(k))) {
      throw core::InputError(from / "data" / file_name(k), 0,
                             "missing: not a complete render of this scenario (finish it with "
                             "--resume, or render the images anew)");
    }
  }
  if (!image_offsets_ns_.empty()) {
    const std::size_t last = image_offsets_ns_.size() - 1;
    const cv::Mat found =
        cv::imread((from / "data" / file_name(last)).string(), cv::IMREAD_UNCHANGED);
    const cv::Mat rendered = RenderImage(last);
    if (found.cols != camera.width || found.rows != camera.height ||
        found.type() != rendered.type() || cv::norm(rendered, found, cv::NORM_INF) != 0.0) {
      throw core::InputError(from / "data" / file_name(last), 0,
                             "differs from this scenario's render (another camera, lighting, "
                             "world or --seed?); take the images from a render of the same ones");
    }
  }

  const bool existed = fs::exists(dir);
  std::optional<io::SequenceWriter> first;
  first.emplace(dir, camera, imu_config());  // throws unless dir is new or empty
  RemoveUnlessKept cleanup(dir, existed);
  WriteImuAndGroundTruth(&*first);
  first->Close();
  first.reset();
  io::SequenceWriter writer(dir, camera, io::SequenceWriter::ImagesOnly{});
  for (std::size_t k = 0; k < image_offsets_ns_.size(); ++k) {
    LinkOrCopy(from / "data" / file_name(k), dir / "cam0" / "data" / file_name(k));
    writer.AddExistingImage(scenario_.start_time_ns + image_offsets_ns_[k]);
  }
  writer.Close();
  // The image list and the camera file as this scenario writes them: the same times, rate,
  // shutter and mounting as the render the images came from.
  RequireSameText(dir / "cam0" / "sensor.yaml", from / "sensor.yaml", kOtherImages);
  RequireSameText(dir / "cam0" / "data.csv", from / "data.csv", kOtherImages);
  cleanup.Keep();
  return image_offsets_ns_.size();
}

}  // namespace panoair::sim
