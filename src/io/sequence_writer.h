#pragma once

#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <string>

#include "core/time.h"
#include "imu/measurement.h"
#include "io/ground_truth.h"
#include "io/sensor_config.h"

namespace panoair::io {

/// Writes one sequence folder in the layout of sequence-format.md, streaming: images go to
/// cam0/data/<t_ns>.png as they come, csv rows are appended. Timestamps of each stream must be
/// strictly increasing (std::invalid_argument otherwise). Numbers are written as the shortest
/// text that reads back to the same double, so a written sequence reads back exactly. The
/// ground-truth folder is created by the first AddGroundTruth. Each image is written under a
/// temporary name and renamed when complete, so an interrupted write leaves no partial image
/// under its final name. The destructor closes the files (call Close() to see write errors: it
/// throws std::runtime_error).
class SequenceWriter {
 public:
  /// Creates dir and its sub-folders, writes both sensor.yaml files. Throws core::InputError if
  /// dir exists and is not empty.
  SequenceWriter(const std::filesystem::path& dir, const CameraConfig& camera,
                 const ImuConfig& imu);

  /// Tag of the constructor that finishes an interrupted write: images only.
  struct ImagesOnly {};
  /// Reopens dir, whose sensor files, IMU and ground truth the caller has checked complete:
  /// rewrites only cam0/data.csv, to which AddImage and AddExistingImage append; AddImu and
  /// AddGroundTruth throw std::logic_error. Removes images left half-written (*.tmp.png).
  /// Throws core::InputError if dir/cam0/data is not a folder.
  SequenceWriter(const std::filesystem::path& dir, const CameraConfig& camera, ImagesOnly);
  ~SequenceWriter();
  SequenceWriter(const SequenceWriter&) = delete;
  SequenceWriter& operator=(const SequenceWriter&) = delete;

  /// image: CV_8UC1 (gray) or CV_8UC3 (BGR) of the configured size.
  void AddImage(core::TimestampNs t_ns, const cv::Mat& image);
  /// Lists an image already in cam0/data (ImagesOnly mode): std::logic_error otherwise, or if
  /// the file is missing.
  void AddExistingImage(core::TimestampNs t_ns);
  /// cam0/data/<t_ns>.png, the file an image of that time is written to.
  std::filesystem::path ImagePath(core::TimestampNs t_ns) const;
  /// "<t_ns>.png": the name of that file.
  static std::string ImageFileName(core::TimestampNs t_ns);
  /// True for the temporary name an image has while it is being written ("<t_ns>.tmp.png").
  static bool IsPartialImageName(const std::string& file_name);
  void AddImu(const imu::ImuSample& sample);
  void AddGroundTruth(const GroundTruthState& state);
  /// Writes everything added so far to disk (std::runtime_error on a write error), e.g. once the
  /// IMU and ground truth are complete, so that an interrupted write keeps them whole.
  void Flush();
  /// Flushes and closes all files; further Add calls throw.
  void Close();

  const std::filesystem::path& dir() const { return dir_; }

 private:
  std::filesystem::path dir_;
  CameraConfig camera_;
  std::ofstream cam_csv_, imu_csv_, gt_csv_;
  core::TimestampNs last_image_t_ = 0, last_imu_t_ = 0, last_gt_t_ = 0;
  bool has_image_ = false, has_imu_ = false, has_gt_ = false, closed_ = false;
  bool images_only_ = false;
};

}  // namespace panoair::io
