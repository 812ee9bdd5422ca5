#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "core/time.h"
#include "map/ids.h"
#include "slam/bounded_queue.h"
#include "slam/local_mapping.h"

namespace panoair::slam {

/// How new keyframes reach LocalMapping.
struct MappingStageOptions {
  /// Inline: Submit processes the keyframe before it returns, so a run gives the same result
  /// every time (architecture.md's sequential mode). Otherwise LocalMapping runs on its own
  /// thread, fed through a bounded queue.
  bool sequential = false;
  /// Keyframes the queue holds; Submit waits while it is full (ORB-SLAM lets tracking insert
  /// while fewer than 3 wait, Tracking::NeedNewKeyFrame).
  int queue_capacity = 3;
  /// Called on the mapping thread after each keyframe processed there (not inline), e.g. the
  /// IMU initialisation that ORB-SLAM3 runs in LocalMapping. Its exceptions are the thread's.
  std::function<void()> after_keyframe;
  void Check() const;
};

/// The local-mapping stage of the pipeline: owns the mapping thread and the keyframe queue
/// between Tracking (producer, caller's thread) and LocalMapping (consumer). The two threads
/// meet only at the queue and at the map's lock. A keyframe arriving while local BA runs asks
/// it to stop early (ORB-SLAM's abort flag). Keyframes culled while queued are skipped.
///
/// Submit, Idle, queued, Drain, Reset and Finish are for one producer thread.
class MappingStage {
 public:
  /// `mapping` must outlive this object and is used by no one else while it lives.
  MappingStage(LocalMapping* mapping, const MappingStageOptions& options);
  /// Finish(); exceptions of the mapping thread are dropped here (call Finish to see them).
  ~MappingStage();
  MappingStage(const MappingStage&) = delete;
  MappingStage& operator=(const MappingStage&) = delete;

  /// Hands over `keyframe`, taken at `t_ns`, already in the map with its tracked
  /// observations linked.
  void Submit(map::KeyframeId keyframe, core::TimestampNs t_ns);
  /// Nothing queued and nothing being processed (always true in sequential mode).
  bool Idle() const;
  /// Keyframes waiting, not counting the one being processed.
  std::size_t queued() const { return queue_.size(); }
  /// Waits while more than `max_pending` keyframes are submitted and not done (the one being
  /// processed, with its IMU update, counts). Returns at once inline.
  void WaitForBacklogAtMost(std::size_t max_pending);
  /// Waits while a keyframe taken before `t_ns` is submitted and not done (with its IMU
  /// update); true if it had to. Returns false at once inline.
  bool WaitForKeyframesTakenBefore(core::TimestampNs t_ns);
  /// Asks a running local BA to stop at its next iteration (ORB-SLAM InterruptBA).
  void InterruptBA() { abort_.store(true); }
  /// Waits until every submitted keyframe is processed; rethrows a mapping-thread exception.
  void Drain();
  /// Drops the queued keyframes, stops the running one early, waits for it, then resets
  /// LocalMapping (a tracking reset: the map is about to be cleared).
  void Reset();
  /// Drains the queue and joins the thread; later Submits process inline. Idempotent.
  void Finish();

  /// Statistics of every processed keyframe, in processing order.
  std::vector<LocalMappingStats> history() const;
  bool sequential() const { return options_.sequential; }
  /// Submit processes inline: sequential mode, or after Finish().
  bool inline_mode() const;

 private:
  void Run();
  void Process(map::KeyframeId keyframe, std::atomic<bool>* abort);
  /// n more keyframes done: the oldest pending ones, or the newest (dropped from the queue).
  void MarkDone(std::size_t n, bool newest = false);
  void RethrowError();

  LocalMapping* mapping_;
  MappingStageOptions options_;
  BoundedQueue<map::KeyframeId> queue_;
  /// Set when a keyframe arrives (or a reset wants the thread): local BA stops early.
  std::atomic<bool> abort_{false};

  mutable std::mutex mutex_;  // guards the members below
  std::condition_variable done_cv_;
  // Times of the keyframes submitted and not yet done (processed, skipped or dropped), oldest
  // first: the backlog is its size.
  std::deque<core::TimestampNs> pending_t_ns_;
  std::vector<LocalMappingStats> history_;
  std::exception_ptr error_;
  bool finished_ = false;

  std::thread thread_;  // last: starts after everything it uses is constructed
};

}  // namespace panoair::slam
