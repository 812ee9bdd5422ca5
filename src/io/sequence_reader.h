#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/time.h"
#include "imu/measurement.h"
#include "io/ground_truth.h"
#include "io/image_prefetcher.h"
#include "io/imu_csv.h"
#include "io/sensor_config.h"

namespace panoair::io {

struct SequenceReaderOptions {
  /// Deliver every stride-th image of cam0/data.csv (rows 0, stride, 2 stride, ... counted from
  /// the image sought to); IMU samples are all delivered whatever the stride. Must be >= 1.
  int stride = 1;
  /// > 0: images are decoded this many ahead on a thread of their own (ImagePrefetcher); the
  /// events are the same, they only come sooner. 0: each is decoded in Next.
  int prefetch_images = 0;
};

/// One image of the sequence, loaded when its event is produced.
struct ImageFrame {
  core::TimestampNs t_ns = 0;  ///< middle of the exposure
  cv::Mat gray;                ///< CV_8UC1, width x height of cam0/sensor.yaml (BGR converted)
  std::filesystem::path path;  ///< the file it was read from
  std::size_t index = 0;       ///< 0-based row of cam0/data.csv, whatever the stride
};

/// An IMU sample or an image, in the time-ordered merge of the two streams.
struct SequenceEvent {
  enum class Type { kImu, kImage };
  Type type = Type::kImu;
  imu::ImuSample imu;  ///< valid when type == kImu
  ImageFrame image;    ///< valid when type == kImage

  bool is_image() const { return type == Type::kImage; }
  core::TimestampNs t_ns() const { return is_image() ? image.t_ns : imu.t_ns; }
};

/// Reads one sequence folder in the layout of shared/spec/sequence-format.md.
///
/// The constructor validates everything it can without decoding every image: the folder and
/// its files exist, both sensor.yaml files, every csv row (column count, int64 timestamps,
/// numbers, strictly increasing time), that every listed image file exists, and the size and
/// type of the first image. It throws core::InputError as "<file>:<line>: <expected form>".
/// Then Next() streams the events in time order, IMU samples with t <= an image's t before that
/// image; neither images nor IMU rows are held in memory beyond the current one. Each image is
/// checked again when loaded. Not thread-safe.
class SequenceReader {
 public:
  explicit SequenceReader(const std::filesystem::path& dir,
                          const SequenceReaderOptions& options = {});
  SequenceReader(const SequenceReader&) = delete;  // the prefetcher's loader points here
  SequenceReader& operator=(const SequenceReader&) = delete;

  /// The next event; false once both streams are exhausted.
  bool Next(SequenceEvent* event);
  /// Restarts the streams so that the next image event is row `index` of cam0/data.csv (then
  /// every stride-th), preceded by the IMU samples after image index - 1: the events after the
  /// seek are those a stride-1 read would produce after image index - 1. index == num_images()
  /// leaves only the IMU samples after the last image. std::out_of_range beyond that.
  void SeekToImage(std::size_t index);
  void Rewind() { SeekToImage(0); }

  const std::filesystem::path& dir() const { return dir_; }
  const SequenceReaderOptions& options() const { return options_; }
  const CameraConfig& camera() const { return camera_; }
  const ImuConfig& imu() const { return imu_; }

  /// All rows of cam0/data.csv, whatever the stride.
  const std::vector<core::TimestampNs>& image_timestamps() const { return image_t_ns_; }
  std::size_t num_images() const { return image_t_ns_.size(); }
  /// Number of image events a read from the start delivers: ceil(num_images / stride).
  std::size_t num_strided_images() const;
  std::filesystem::path image_path(std::size_t index) const;
  /// Random access to one image (checked, gray), independent of the stream position.
  cv::Mat LoadImage(std::size_t index) const;
  std::size_t num_imu_samples() const { return num_imu_samples_; }
  /// When imu0/data.csv starts and ends, and its longest step between consecutive rows.
  struct ImuSpan {
    core::TimestampNs first_t_ns = 0, last_t_ns = 0, max_gap_ns = 0;
  };
  const ImuSpan& imu_span() const { return imu_span_; }
  /// The path of imu0/data.csv (for messages).
  std::filesystem::path imu_file() const { return ImuFile(); }

  /// True when state_groundtruth_estimate0/data.csv exists.
  bool has_ground_truth() const;
  /// The ground truth (T_w_b, v_w, biases), read and validated on the first call (InputError
  /// then); empty without ground truth.
  const std::vector<GroundTruthState>& ground_truth() const;

 private:
  std::filesystem::path ImuFile() const;
  std::filesystem::path GroundTruthFile() const;
  // Reads one sample ahead so that Next can compare it with the next image's timestamp.
  void FillPendingImu();

  std::filesystem::path dir_;
  SequenceReaderOptions options_;
  CameraConfig camera_;
  ImuConfig imu_;
  std::vector<core::TimestampNs> image_t_ns_;
  std::vector<std::string> image_files_;
  std::size_t num_imu_samples_ = 0;
  ImuSpan imu_span_;

  std::optional<ImuCsvReader> imu_stream_;  ///< empty once the IMU file is exhausted
  std::optional<imu::ImuSample> pending_imu_;
  std::size_t next_image_ = 0;
  std::unique_ptr<ImagePrefetcher> prefetcher_;  ///< from next_image_ on, with prefetch_images

  mutable std::optional<std::vector<GroundTruthState>> ground_truth_;  ///< lazy cache
};

}  // namespace panoair::io
