#pragma once

#include <chrono>
#include <condition_variable>
#include <deque>
#include <future>
#include <mutex>
#include <opencv2/core.hpp>
#include <thread>

#include "slam/system.h"

namespace panoair::slam {

/// Extracts images' features on a thread of its own, in the order they are submitted, so
/// that tracking one image and extracting the next share the two cores instead of taking
/// turns on one. System::Extract depends on the image alone, so the features, and every
/// result after them, are those of extracting in the tracking thread; only their time moves.
class ExtractionAhead {
 public:
  using Clock = std::chrono::steady_clock;

  explicit ExtractionAhead(const System& system);
  /// Stops after the extraction in progress; futures of images not begun get an error.
  ~ExtractionAhead();
  ExtractionAhead(const ExtractionAhead&) = delete;
  ExtractionAhead& operator=(const ExtractionAhead&) = delete;

  /// Queues `gray` (kept by reference: do not write to it); its extraction starts no earlier
  /// than `not_before` (a live camera's image does not exist before it arrives). The future
  /// rethrows what the extraction threw.
  std::future<ExtractedImage> Submit(cv::Mat gray, Clock::time_point not_before = {});

 private:
  struct Job {
    cv::Mat gray;
    Clock::time_point not_before;
    std::promise<ExtractedImage> result;
  };
  void Run();

  const System& system_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Job> jobs_;
  bool stop_ = false;
  std::thread thread_;  // last: starts once the members above exist
};

}  // namespace panoair::slam
