#include "io/image_prefetcher.h"

#include <stdexcept>
#include <string>
#include <utility>

namespace panoair::io {

namespace {
std::size_t AtLeastOne(std::size_t value, const char* name) {
  if (value == 0) throw std::invalid_argument(std::string("ImagePrefetcher: ") + name + " is 0");
  return value;
}
}  // namespace

ImagePrefetcher::ImagePrefetcher(Loader loader, std::size_t first, std::size_t step,
                                 std::size_t end, std::size_t depth)
    : loader_(std::move(loader)),
      next_to_take_(first),
      step_(AtLeastOne(step, "step")),
      end_(end),
      depth_(AtLeastOne(depth, "depth")),
      thread_([this, first] { Run(first); }) {}

ImagePrefetcher::~ImagePrefetcher() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  thread_.join();
}

void ImagePrefetcher::Run(std::size_t index) {
  Produce(index);
  {
    std::lock_guard lock(mutex_);
    produced_all_ = true;
  }
  changed_.notify_all();
}

void ImagePrefetcher::Produce(std::size_t index) {
  while (index < end_) {
    {
      std::unique_lock lock(mutex_);
      changed_.wait(lock, [this] { return stop_ || ready_.size() < depth_; });
      if (stop_) return;
    }
    Slot slot;
    try {
      slot.image = loader_(index);
    } catch (...) {
      slot.error = std::current_exception();
    }
    const bool failed = slot.error != nullptr;
    {
      std::lock_guard lock(mutex_);
      ready_.push_back(std::move(slot));
    }
    changed_.notify_all();
    if (failed) return;  // nothing after a failed image is wanted
    index += step_;
  }
}

cv::Mat ImagePrefetcher::Take(std::size_t index) {
  std::unique_lock lock(mutex_);
  if (index != next_to_take_ || index >= end_) {
    throw std::logic_error("ImagePrefetcher::Take: image " + std::to_string(index) + " asked, " +
                           std::to_string(next_to_take_) + " is next");
  }
  changed_.wait(lock, [this] { return !ready_.empty() || produced_all_; });
  if (ready_.empty()) {
    throw std::logic_error("ImagePrefetcher::Take: image " + std::to_string(index) +
                           " follows one that failed to load");
  }
  Slot slot = std::move(ready_.front());
  ready_.pop_front();
  next_to_take_ += step_;
  lock.unlock();
  changed_.notify_all();
  if (slot.error) std::rethrow_exception(slot.error);
  return slot.image;
}

}  // namespace panoair::io
