#include "slam/mapping_stage.h"

#include <algorithm>
#include <optional>
#include <shared_mutex>
#include <stdexcept>

namespace panoair::slam {

void MappingStageOptions::Check() const {
  if (queue_capacity < 1) throw std::invalid_argument("mapping_queue_capacity must be >= 1");
}

MappingStage::MappingStage(LocalMapping* mapping, const MappingStageOptions& options)
    : mapping_(mapping), options_(options), queue_(std::max(1, options.queue_capacity)) {
  if (mapping_ == nullptr) throw std::invalid_argument("MappingStage: mapping is null");
  options_.Check();
  if (!options_.sequential) thread_ = std::thread([this] { Run(); });
}

MappingStage::~MappingStage() {
  try {
    Finish();
  } catch (...) {
    // A destructor must not throw; Finish() called earlier reports the error.
  }
}

void MappingStage::Submit(map::KeyframeId keyframe, core::TimestampNs t_ns) {
  bool inline_mode = false;
  {
    std::lock_guard lock(mutex_);
    inline_mode = options_.sequential || finished_;
    pending_t_ns_.push_back(t_ns);
  }
  if (inline_mode) {
    Process(keyframe, nullptr);
    MarkDone(1);
    return;
  }
  RethrowError();
  // Before the push: the thread pops the keyframe after this store, so the store can only stop
  // the BA of an earlier keyframe. Stored after the push, it could come late (this thread
  // preempted by the one it woke) and stop the BA of this very keyframe, which clears the
  // flag when it starts: threaded runs then differed from one another under CPU load.
  abort_.store(true);
  if (!queue_.Push(keyframe)) MarkDone(1, /*newest=*/true);
}

bool MappingStage::inline_mode() const {
  std::lock_guard lock(mutex_);
  return options_.sequential || finished_;
}

bool MappingStage::Idle() const {
  std::lock_guard lock(mutex_);
  return pending_t_ns_.empty();
}

void MappingStage::WaitForBacklogAtMost(std::size_t max_pending) {
  std::unique_lock lock(mutex_);
  if (options_.sequential || finished_) return;
  done_cv_.wait(lock, [&] { return pending_t_ns_.size() <= max_pending; });
}

bool MappingStage::WaitForKeyframesTakenBefore(core::TimestampNs t_ns) {
  std::unique_lock lock(mutex_);
  if (options_.sequential || finished_) return false;
  auto older_done = [&] { return pending_t_ns_.empty() || pending_t_ns_.front() >= t_ns; };
  if (older_done()) return false;
  done_cv_.wait(lock, older_done);
  return true;
}

void MappingStage::Drain() {
  {
    std::unique_lock lock(mutex_);
    done_cv_.wait(lock, [this] { return pending_t_ns_.empty(); });
  }
  RethrowError();
}

void MappingStage::Reset() {
  MarkDone(queue_.Clear(), /*newest=*/true);
  abort_.store(true);
  {
    std::unique_lock lock(mutex_);
    done_cv_.wait(lock, [this] { return pending_t_ns_.empty(); });
  }
  mapping_->Reset();
  RethrowError();
}

void MappingStage::Finish() {
  {
    std::lock_guard lock(mutex_);
    if (finished_) return;
  }
  queue_.Shutdown();  // the thread processes what is queued, then leaves
  if (thread_.joinable()) thread_.join();
  {
    std::lock_guard lock(mutex_);
    finished_ = true;
  }
  RethrowError();
}

std::vector<LocalMappingStats> MappingStage::history() const {
  std::lock_guard lock(mutex_);
  return history_;
}

void MappingStage::Run() {
  while (std::optional<map::KeyframeId> keyframe = queue_.Pop()) {
    try {
      Process(*keyframe, &abort_);
      if (options_.after_keyframe) options_.after_keyframe();
    } catch (...) {
      std::lock_guard lock(mutex_);
      if (!error_) error_ = std::current_exception();
    }
    MarkDone(1);
  }
}

void MappingStage::Process(map::KeyframeId keyframe, std::atomic<bool>* abort) {
  {
    // Keyframe culling of an earlier keyframe may have erased this one while it waited.
    std::shared_lock lock(mapping_->map().mutex());
    if (mapping_->map().keyframe(keyframe) == nullptr) return;
  }
  mapping_->ProcessKeyframe(keyframe, abort);
  std::lock_guard lock(mutex_);
  history_.push_back(mapping_->last_stats());
}

void MappingStage::MarkDone(std::size_t n, bool newest) {
  if (n == 0) return;
  std::lock_guard lock(mutex_);
  for (std::size_t i = 0; i < n && !pending_t_ns_.empty(); ++i) {
    if (newest) {
      pending_t_ns_.pop_back();
    } else {
      pending_t_ns_.pop_front();
    }
  }
  done_cv_.notify_all();
}

void MappingStage::RethrowError() {
  std::exception_ptr error;
  {
    std::lock_guard lock(mutex_);
    std::swap(error, error_);
  }
  if (error) std::rethrow_exception(error);
}

}  // namespace panoair::slam
