#include "io/sequence_writer.h"

#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <string>

#include "core/error.h"
#include "io/image_list.h"
#include "io/imu_csv.h"

namespace panoair::io {
namespace {

namespace fs = std::filesystem;

constexpr const char* kPartialImageSuffix = ".tmp.png";

void OpenCsv(const fs::path& file, const std::string& header, std::ofstream* out) {
  out->open(file, std::ios::binary);
  if (!*out) throw std::runtime_error(file.string() + ": cannot create file");
  *out << header << '\n';
}

void CheckIncreasing(const char* stream, core::TimestampNs t_ns, bool has_previous,
                     core::TimestampNs previous) {
  if (t_ns < 0) {
    throw std::invalid_argument(std::string("SequenceWriter: negative ") + stream + " timestamp");
  }
  if (has_previous && t_ns <= previous) {
    throw std::invalid_argument(std::string("SequenceWriter: ") + stream + " timestamp " +
                                std::to_string(t_ns) + " does not follow " +
                                std::to_string(previous));
  }
}

// True when the stream was closed without a write error (or was never opened).
bool CloseCsv(std::ofstream* out) {
  if (!out->is_open()) return true;
  out->close();
  return static_cast<bool>(*out);
}

}  // namespace

SequenceWriter::SequenceWriter(const fs::path& dir, const CameraConfig& camera,
                               const ImuConfig& imu)
    : dir_(dir), camera_(camera) {
  if (fs::exists(dir_) && !(fs::is_directory(dir_) && fs::is_empty(dir_))) {
    throw core::InputError(dir_, 0, "expected a new or empty folder for the sequence");
  }
  fs::create_directories(dir_ / "cam0" / "data");
  fs::create_directories(dir_ / "imu0");
  WriteCameraConfig(dir_ / "cam0" / "sensor.yaml", camera_);
  WriteImuConfig(dir_ / "imu0" / "sensor.yaml", imu);
  OpenCsv(dir_ / "cam0" / "data.csv", ImageListHeader(), &cam_csv_);
  OpenCsv(dir_ / "imu0" / "data.csv", ImuCsvHeader(), &imu_csv_);
}

SequenceWriter::SequenceWriter(const fs::path& dir, const CameraConfig& camera, ImagesOnly)
    : dir_(dir), camera_(camera), images_only_(true) {
  const fs::path images = dir_ / "cam0" / "data";
  if (!fs::is_directory(images)) {
    throw core::InputError(images, 0, "expected the image folder of an interrupted sequence");
  }
  for (const fs::directory_entry& entry : fs::directory_iterator(images)) {
    if (IsPartialImageName(entry.path().filename().string())) fs::remove(entry.path());
  }
  OpenCsv(dir_ / "cam0" / "data.csv", ImageListHeader(), &cam_csv_);
}

SequenceWriter::~SequenceWriter() {
  try {
    Close();
  } catch (const std::exception&) {
    // A destructor must not throw; callers who care about write errors call Close().
  }
}

void SequenceWriter::AddImage(core::TimestampNs t_ns, const cv::Mat& image) {
  if (closed_) throw std::logic_error("SequenceWriter::AddImage after Close");
  CheckIncreasing("image", t_ns, has_image_, last_image_t_);
  if ((image.type() != CV_8UC1 && image.type() != CV_8UC3) || image.cols != camera_.width ||
      image.rows != camera_.height) {
    throw std::invalid_argument("SequenceWriter::AddImage: expected an 8-bit gray or BGR " +
                                std::to_string(camera_.width) + "x" +
                                std::to_string(camera_.height) + " image");
  }
  const fs::path file = ImagePath(t_ns);
  // Written whole under a temporary name, then renamed: a file under the final name is complete.
  const fs::path partial = fs::path(file).replace_extension(kPartialImageSuffix);
  if (!cv::imwrite(partial.string(), image)) {
    throw std::runtime_error(partial.string() + ": cannot write image");
  }
  fs::rename(partial, file);
  cam_csv_ << t_ns << ',' << file.filename().string() << '\n';
  last_image_t_ = t_ns;
  has_image_ = true;
}

void SequenceWriter::AddExistingImage(core::TimestampNs t_ns) {
  if (closed_) throw std::logic_error("SequenceWriter::AddExistingImage after Close");
  if (!images_only_) throw std::logic_error("SequenceWriter::AddExistingImage: not resuming");
  CheckIncreasing("image", t_ns, has_image_, last_image_t_);
  const fs::path file = ImagePath(t_ns);
  if (!fs::is_regular_file(file)) {
    throw std::logic_error("SequenceWriter::AddExistingImage: no file " + file.string());
  }
  cam_csv_ << t_ns << ',' << file.filename().string() << '\n';
  last_image_t_ = t_ns;
  has_image_ = true;
}

fs::path SequenceWriter::ImagePath(core::TimestampNs t_ns) const {
  return dir_ / "cam0" / "data" / ImageFileName(t_ns);
}

std::string SequenceWriter::ImageFileName(core::TimestampNs t_ns) {
  return std::to_string(t_ns) + ".png";
}

bool SequenceWriter::IsPartialImageName(const std::string& file_name) {
  const std::string suffix = kPartialImageSuffix;
  return file_name.size() > suffix.size() &&
         file_name.compare(file_name.size() - suffix.size(), suffix.size(), suffix) == 0;
}

void SequenceWriter::AddImu(const imu::ImuSample& sample) {
  if (closed_) throw std::logic_error("SequenceWriter::AddImu after Close");
  if (images_only_) throw std::logic_error("SequenceWriter::AddImu: resuming images only");
  CheckIncreasing("IMU", sample.t_ns, has_imu_, last_imu_t_);
  imu_csv_ << FormatImuRow(sample) << '\n';
  last_imu_t_ = sample.t_ns;
  has_imu_ = true;
}

void SequenceWriter::AddGroundTruth(const GroundTruthState& state) {
  if (closed_) throw std::logic_error("SequenceWriter::AddGroundTruth after Close");
  if (images_only_) throw std::logic_error("SequenceWriter::AddGroundTruth: resuming images only");
  CheckIncreasing("ground-truth", state.t_ns, has_gt_, last_gt_t_);
  if (!gt_csv_.is_open()) {
    // Created on first use: the ground truth is optional, and its folder's presence is what
    // tells a reader there is one.
    fs::create_directories(dir_ / "state_groundtruth_estimate0");
    OpenCsv(dir_ / "state_groundtruth_estimate0" / "data.csv", EurocGroundTruthHeader(), &gt_csv_);
  }
  gt_csv_ << FormatGroundTruthRow(state) << '\n';
  last_gt_t_ = state.t_ns;
  has_gt_ = true;
}

void SequenceWriter::Flush() {
  for (std::ofstream* out : {&cam_csv_, &imu_csv_, &gt_csv_}) {
    if (out->is_open() && !out->flush()) {
      throw std::runtime_error(dir_.string() + ": writing the sequence's csv files failed");
    }
  }
}

void SequenceWriter::Close() {
  if (closed_) return;
  closed_ = true;
  const bool cam_ok = CloseCsv(&cam_csv_);
  const bool imu_ok = CloseCsv(&imu_csv_);
  const bool gt_ok = CloseCsv(&gt_csv_);
  if (!cam_ok || !imu_ok || !gt_ok) {
    throw std::runtime_error(dir_.string() + ": writing the sequence's csv files failed");
  }
}

}  // namespace panoair::io
