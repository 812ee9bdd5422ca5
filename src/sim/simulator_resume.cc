// Simulator::Resume: finishing an interrupted write. Every image has its own noise seed, so the
// images still missing can be rendered alone and the folder ends as an uninterrupted write.

#include <tbb/parallel_for.h>

#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <string>
#include <vector>

#include "core/error.h"
#include "sim/imu_simulator.h"
#include "sim/same_text.h"
#include "sim/simulator.h"

namespace panoair::sim {
namespace {

namespace fs = std::filesystem;

// The files Write produces besides the images; cam0/data.csv is rewritten on resume.
constexpr const char* kCheckedFiles[] = {"cam0/sensor.yaml", "imu0/sensor.yaml", "imu0/data.csv",
                                         "state_groundtruth_estimate0/data.csv"};

constexpr const char* kOtherSequence =
    "differs from what this scenario writes (another scenario, --seed, --imu-seed or "
    "--duration-scale?); resume with the same ones, or write to a new folder";

// Removes a folder when it goes out of scope, whatever happens.
struct RemoveOnExit {
  fs::path dir;
  ~RemoveOnExit() {
    std::error_code ignored;
    fs::remove_all(dir, ignored);
  }
};

}  // namespace

void Simulator::CheckSameSequence(const fs::path& dir) const {
  // Write the non-image files once more beside dir (same file system, no images), compare.
  fs::path beside = dir.lexically_normal();
  if (!beside.has_filename()) beside = beside.parent_path();  // "seq/" names the folder "seq"
  RemoveOnExit scratch{beside.concat(".resume-check")};
  fs::remove_all(scratch.dir);
  {
    io::SequenceWriter writer(scratch.dir, camera_config(), imu_config());
    WriteImuAndGroundTruth(&writer);
    writer.Close();
  }
  for (const char* file : kCheckedFiles) {
    if (fs::exists(scratch.dir / file) || fs::exists(dir / file)) {
      RequireSameText(scratch.dir / file, dir / file, kOtherSequence);
    }
  }
}

std::vector<char> Simulator::FindCompleteImages(const fs::path& dir) const {
  if (!fs::is_directory(dir / "cam0" / "data")) {
    throw core::InputError(dir / "cam0" / "data", 0, "missing: not a folder panoair sim wrote");
  }
  const io::CameraConfig camera = camera_config();
  const auto file_of = [&](std::size_t k) {
    return dir / "cam0" / "data" /
           io::SequenceWriter::ImageFileName(scenario_.start_time_ns + image_offsets_ns_[k]);
  };
  const auto read = [&](std::size_t k) {
    return fs::is_regular_file(file_of(k)) ? cv::imread(file_of(k).string(), cv::IMREAD_UNCHANGED)
                                           : cv::Mat();
  };
  // An image of another time belongs to another schedule (frame rate, exposure, duration).
  std::set<std::string> names;
  for (std::size_t k = 0; k < image_offsets_ns_.size(); ++k) {
    names.insert(file_of(k).filename().string());
  }
  for (const fs::directory_entry& e : fs::directory_iterator(dir / "cam0" / "data")) {
    const std::string name = e.path().filename().string();
    if (e.path().extension() == ".png" && !names.count(name) &&
        !io::SequenceWriter::IsPartialImageName(name)) {
      throw core::InputError(e.path(), 0,
                             "is not an image time of this scenario (another frame rate, "
                             "exposure or --duration-scale?); resume with the same scenario, or "
                             "write to a new folder");
    }
  }
  std::vector<char> keep(image_offsets_ns_.size(), 0);
  // Images are renamed into place when complete (SequenceWriter); decoding each one still
  // guards against a file cut short by a full disk or a copy. Decoding is the slow part.
  tbb::parallel_for(std::size_t{0}, keep.size(), [&](std::size_t k) {
    const cv::Mat image = read(k);
    keep[k] = image.cols == camera.width && image.rows == camera.height ? 1 : 0;
  });
  std::size_t last = keep.size();
  while (last > 0 && keep[last - 1] == 0) --last;
  if (last == 0) return keep;
  const cv::Mat found = read(last - 1), rendered = RenderImage(last - 1);
  if (rendered.type() != found.type() || cv::norm(rendered, found, cv::NORM_INF) != 0.0) {
    throw core::InputError(file_of(last - 1), 0,
                           "differs from this scenario's render (another camera, lighting or "
                           "world?); resume with the same scenario, or write to a new folder");
  }
  return keep;
}

std::size_t Simulator::Resume(const fs::path& dir, const SimProgress& progress) const {
  if (!fs::exists(dir) || (fs::is_directory(dir) && fs::is_empty(dir))) {
    Write(dir, progress);
    return 0;
  }
  CheckSameSequence(dir);
  const std::vector<char> keep = FindCompleteImages(dir);
  std::size_t kept = 0;
  for (char k : keep) kept += k != 0 ? 1 : 0;
  io::SequenceWriter writer(dir, camera_config(), io::SequenceWriter::ImagesOnly{});
  WriteImages(&writer, progress, &keep);
  writer.Close();
  return kept;
}

}  // namespace panoair::sim
