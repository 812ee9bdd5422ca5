#include "io/sequence_reader.h"

#include <algorithm>
#include <stdexcept>

#include "core/error.h"
#include "io/image_file.h"
#include "io/image_list.h"

namespace panoair::io {
namespace {

namespace fs = std::filesystem;

void RequireFile(const fs::path& file) {
  if (!fs::is_regular_file(file)) {
    throw core::InputError(file, 0,
                           "file not found (expected the EuRoC layout of sequence-format.md: "
                           "cam0/sensor.yaml, cam0/data.csv, imu0/sensor.yaml, imu0/data.csv)");
  }
}

}  // namespace

SequenceReader::SequenceReader(const fs::path& dir, const SequenceReaderOptions& options)
    : dir_(dir), options_(options) {
  if (options_.stride < 1)
    throw std::invalid_argument("SequenceReaderOptions: stride must be >= 1");
  if (options_.prefetch_images < 0)
    throw std::invalid_argument("SequenceReaderOptions: prefetch_images must be >= 0");
  if (!fs::is_directory(dir_)) throw core::InputError(dir_, 0, "sequence folder not found");
  const fs::path camera_yaml = dir_ / "cam0" / "sensor.yaml";
  const fs::path image_csv = dir_ / "cam0" / "data.csv";
  const fs::path imu_yaml = dir_ / "imu0" / "sensor.yaml";
  for (const fs::path& file : {camera_yaml, image_csv, imu_yaml, ImuFile()}) RequireFile(file);

  camera_ = ReadCameraConfig(camera_yaml);
  imu_ = ReadImuConfig(imu_yaml);

  const std::vector<ImageEntry> images = ReadImageList(image_csv);
  if (images.empty()) throw core::InputError(image_csv, 0, "expected at least one image row");
  image_t_ns_.reserve(images.size());
  image_files_.reserve(images.size());
  for (const ImageEntry& entry : images) {
    const fs::path file = dir_ / "cam0" / "data" / entry.filename;
    if (!fs::is_regular_file(file)) {
      throw core::InputError(image_csv, entry.line, "image file " + file.string() + " not found");
    }
    image_t_ns_.push_back(entry.t_ns);
    image_files_.push_back(entry.filename);
  }
  // Decoding every image up front would cost as much as the run; the first one catches a
  // sequence of the wrong resolution, and each later one is checked as it is loaded.
  LoadImage(0);

  ImuCsvReader imu_rows(ImuFile());
  imu::ImuSample sample;
  while (imu_rows.Next(&sample)) {
    if (num_imu_samples_ == 0) {
      imu_span_.first_t_ns = sample.t_ns;
    } else {
      imu_span_.max_gap_ns = std::max(imu_span_.max_gap_ns, sample.t_ns - imu_span_.last_t_ns);
    }
    imu_span_.last_t_ns = sample.t_ns;
    ++num_imu_samples_;
  }
  if (num_imu_samples_ == 0) throw core::InputError(ImuFile(), 0, "expected at least one IMU row");

  Rewind();
}

bool SequenceReader::Next(SequenceEvent* event) {
  FillPendingImu();
  const bool has_image = next_image_ < image_t_ns_.size();
  if (pending_imu_ && (!has_image || pending_imu_->t_ns <= image_t_ns_[next_image_])) {
    event->type = SequenceEvent::Type::kImu;
    event->imu = *pending_imu_;
    event->image = ImageFrame();
    pending_imu_.reset();
    return true;
  }
  if (!has_image) return false;
  event->type = SequenceEvent::Type::kImage;
  event->imu = imu::ImuSample();
  event->image.t_ns = image_t_ns_[next_image_];
  event->image.path = image_path(next_image_);
  event->image.index = next_image_;
  event->image.gray = prefetcher_ ? prefetcher_->Take(next_image_) : LoadImage(next_image_);
  next_image_ += static_cast<std::size_t>(options_.stride);
  return true;
}

void SequenceReader::SeekToImage(std::size_t index) {
  if (index > image_t_ns_.size()) {
    throw std::out_of_range("SequenceReader::SeekToImage: index " + std::to_string(index) +
                            " beyond " + std::to_string(image_t_ns_.size()) + " images");
  }
  imu_stream_.emplace(ImuFile());
  pending_imu_.reset();
  next_image_ = index;
  prefetcher_.reset();  // its thread stops before the next one starts
  if (options_.prefetch_images > 0) {
    prefetcher_ = std::make_unique<ImagePrefetcher>(
        [this](std::size_t i) { return LoadImage(i); }, index,
        static_cast<std::size_t>(options_.stride), image_t_ns_.size(),
        static_cast<std::size_t>(options_.prefetch_images));
  }
  if (index == 0) return;
  const core::TimestampNs previous_image_t_ns = image_t_ns_[index - 1];
  while (true) {
    FillPendingImu();
    if (!pending_imu_ || pending_imu_->t_ns > previous_image_t_ns) break;
    pending_imu_.reset();
  }
}

std::size_t SequenceReader::num_strided_images() const {
  const std::size_t stride = static_cast<std::size_t>(options_.stride);
  return (image_t_ns_.size() + stride - 1) / stride;
}

fs::path SequenceReader::image_path(std::size_t index) const {
  return dir_ / "cam0" / "data" / image_files_.at(index);
}

cv::Mat SequenceReader::LoadImage(std::size_t index) const {
  return LoadGrayImage(image_path(index), camera_.width, camera_.height);
}

bool SequenceReader::has_ground_truth() const { return fs::is_regular_file(GroundTruthFile()); }

const std::vector<GroundTruthState>& SequenceReader::ground_truth() const {
  if (!ground_truth_) {
    ground_truth_ = has_ground_truth() ? ReadEurocGroundTruth(GroundTruthFile())
                                       : std::vector<GroundTruthState>();
  }
  return *ground_truth_;
}

fs::path SequenceReader::ImuFile() const { return dir_ / "imu0" / "data.csv"; }

fs::path SequenceReader::GroundTruthFile() const {
  return dir_ / "state_groundtruth_estimate0" / "data.csv";
}

void SequenceReader::FillPendingImu() {
  if (pending_imu_ || !imu_stream_) return;
  imu::ImuSample sample;
  if (imu_stream_->Next(&sample)) {
    pending_imu_ = sample;
  } else {
    imu_stream_.reset();
  }
}

}  // namespace panoair::io
