#include "slam/extraction_ahead.h"

#include <exception>
#include <stdexcept>
#include <utility>

namespace panoair::slam {

ExtractionAhead::ExtractionAhead(const System& system)
    : system_(system), thread_([this] { Run(); }) {}

ExtractionAhead::~ExtractionAhead() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  thread_.join();
  for (Job& job : jobs_) {
    job.result.set_exception(std::make_exception_ptr(
        std::logic_error("ExtractionAhead: stopped before the image was extracted")));
  }
}

std::future<ExtractedImage> ExtractionAhead::Submit(cv::Mat gray, Clock::time_point not_before) {
  Job job;
  job.gray = std::move(gray);
  job.not_before = not_before;
  std::future<ExtractedImage> future = job.result.get_future();
  {
    std::lock_guard lock(mutex_);
    jobs_.push_back(std::move(job));
  }
  changed_.notify_all();
  return future;
}

void ExtractionAhead::Run() {
  while (true) {
    Job job;
    {
      std::unique_lock lock(mutex_);
      changed_.wait(lock, [this] { return stop_ || !jobs_.empty(); });
      if (stop_) return;
      // Waiting for its arrival, the job stays queued: stopping fails it with the others.
      if (changed_.wait_until(lock, jobs_.front().not_before, [this] { return stop_; })) return;
      job = std::move(jobs_.front());
      jobs_.pop_front();
    }
    try {
      job.result.set_value(system_.Extract(job.gray));
    } catch (...) {
      job.result.set_exception(std::current_exception());
    }
  }
}

}  // namespace panoair::slam
