#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <opencv2/core.hpp>
#include <thread>

namespace panoair::io {

/// Loads images ahead of their use on a thread of its own: first, first + step, ... below end,
/// at most `depth` ahead of the one taken last. Decoding a 1280x640 PNG takes ~5 ms that the
/// tracking thread would otherwise spend per frame. The images are those the loader returns
/// for each index, so results do not depend on it; only the time they are ready does.
class ImagePrefetcher {
 public:
  using Loader = std::function<cv::Mat(std::size_t index)>;

  ImagePrefetcher(Loader loader, std::size_t first, std::size_t step, std::size_t end,
                  std::size_t depth);
  ~ImagePrefetcher();
  ImagePrefetcher(const ImagePrefetcher&) = delete;
  ImagePrefetcher& operator=(const ImagePrefetcher&) = delete;

  /// The image of `index`, which must be the next in the prefetch order (std::logic_error
  /// otherwise). Waits for it; rethrows what the loader threw for it.
  cv::Mat Take(std::size_t index);

 private:
  struct Slot {
    cv::Mat image;
    std::exception_ptr error;
  };
  void Run(std::size_t first);
  void Produce(std::size_t first);  // until end_, stop_ or a failed load

  Loader loader_;
  std::size_t next_to_take_;
  std::size_t step_;
  std::size_t end_;
  std::size_t depth_;

  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Slot> ready_;
  bool stop_ = false;
  bool produced_all_ = false;  // the thread has loaded all it will
  std::thread thread_;         // last: starts once the members above exist
};

}  // namespace panoair::io
