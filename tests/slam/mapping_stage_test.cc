// The keyframe queue and the local-mapping stage: blocking, draining and a clean stop.

#include "slam/mapping_stage.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

#include "slam/bounded_queue.h"

namespace panoair::slam {
namespace {

TEST(BoundedQueue, HandsItemsOverInOrderAndDrainsAfterShutdown) {
  BoundedQueue<int> queue(2);
  EXPECT_TRUE(queue.Push(1));
  EXPECT_TRUE(queue.Push(2));
  EXPECT_EQ(queue.size(), 2u);
  queue.Shutdown();
  EXPECT_FALSE(queue.Push(3));  // refused once shut down
  EXPECT_EQ(queue.Pop(), 1);    // what was queued is still handed out
  EXPECT_EQ(queue.Pop(), 2);
  EXPECT_EQ(queue.Pop(), std::nullopt);
}

TEST(BoundedQueue, PushWaitsWhileFullAndPopWaitsWhileEmpty) {
  BoundedQueue<int> queue(1);
  std::vector<int> received;
  std::thread consumer([&] {
    while (std::optional<int> v = queue.Pop()) received.push_back(*v);
  });
  // Capacity 1: each push after the first waits for the consumer to take the previous item.
  for (int i = 0; i < 100; ++i) ASSERT_TRUE(queue.Push(i));
  queue.Shutdown();
  consumer.join();
  ASSERT_EQ(received.size(), 100u);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(received[i], i);
}

TEST(BoundedQueue, ShutdownWakesAWaitingConsumer) {
  BoundedQueue<int> queue(4);
  std::atomic<bool> woke{false};
  std::thread consumer([&] {
    EXPECT_EQ(queue.Pop(), std::nullopt);
    woke = true;
  });
  queue.Shutdown();
  consumer.join();
  EXPECT_TRUE(woke);
}

TEST(BoundedQueue, ClearDropsQueuedItems) {
  BoundedQueue<int> queue(3);
  queue.Push(1);
  queue.Push(2);
  EXPECT_EQ(queue.Clear(), 2u);
  EXPECT_TRUE(queue.empty());
  EXPECT_THROW(BoundedQueue<int>(0), std::invalid_argument);
}

// A map with one keyframe and no landmarks: ProcessKeyframe has nothing to triangulate,
// which is enough to check the stage's bookkeeping (tests/slam/local_mapping_test.cc checks
// what mapping does).
struct OneKeyframeMap {
  OneKeyframeMap() : camera(1280, 640), map(std::make_unique<map::Map>()) {
    auto kf = std::make_unique<map::Keyframe>();
    kf->features.sets.emplace_back();
    id = map->AddKeyframe(std::move(kf));
  }
  camera::Equirectangular camera;
  std::unique_ptr<map::Map> map;
  map::KeyframeId id = map::kNoId;
};

TEST(MappingStage, ThreadedStageProcessesEverySubmittedKeyframeBeforeFinishReturns) {
  OneKeyframeMap s;
  LocalMapping mapping(s.map.get(), s.camera, core::SE3(), LocalMappingOptions{});
  MappingStageOptions options;
  options.sequential = false;
  MappingStage stage(&mapping, options);
  for (int i = 0; i < 5; ++i) stage.Submit(s.id, 0);
  stage.Finish();
  EXPECT_TRUE(stage.Idle());
  EXPECT_EQ(stage.history().size(), 5u);
  stage.Finish();         // idempotent
  stage.Submit(s.id, 0);  // after Finish: inline
  EXPECT_EQ(stage.history().size(), 6u);
}

TEST(MappingStage, SequentialStageProcessesInlineAndSkipsErasedKeyframes) {
  OneKeyframeMap s;
  LocalMapping mapping(s.map.get(), s.camera, core::SE3(), LocalMappingOptions{});
  MappingStageOptions options;
  options.sequential = true;
  MappingStage stage(&mapping, options);
  stage.Submit(s.id, 0);
  EXPECT_EQ(stage.history().size(), 1u);
  EXPECT_TRUE(stage.Idle());
  stage.Submit(s.id + 100, 0);  // not in the map (as if culled while queued): skipped
  EXPECT_EQ(stage.history().size(), 1u);
  EXPECT_TRUE(stage.Idle());
}

TEST(MappingStage, ResetAndDrainLeaveTheStageIdle) {
  OneKeyframeMap s;
  LocalMapping mapping(s.map.get(), s.camera, core::SE3(), LocalMappingOptions{});
  MappingStage stage(&mapping, MappingStageOptions{});
  for (int i = 0; i < 3; ++i) stage.Submit(s.id, 0);
  stage.Drain();
  EXPECT_TRUE(stage.Idle());
  EXPECT_EQ(stage.history().size(), 3u);
  for (int i = 0; i < 3; ++i) stage.Submit(s.id, 0);
  stage.Reset();
  EXPECT_TRUE(stage.Idle());
  EXPECT_LE(stage.history().size(), 6u);
  EXPECT_THROW(MappingStage(nullptr, MappingStageOptions{}), std::invalid_argument);
}

TEST(MappingStage, WaitForBacklogReturnsOnlyOnceEnoughKeyframesAreDone) {
  OneKeyframeMap s;
  LocalMapping mapping(s.map.get(), s.camera, core::SE3(), LocalMappingOptions{});
  // The IMU update after each keyframe (after_keyframe) holds the thread until released.
  std::mutex m;
  std::condition_variable cv;
  bool released = false;
  MappingStageOptions options;
  options.queue_capacity = 3;
  options.after_keyframe = [&] {
    std::unique_lock lock(m);
    cv.wait(lock, [&] { return released; });
  };
  MappingStage stage(&mapping, options);
  for (int i = 0; i < 3; ++i) stage.Submit(s.id, 0);  // one in process, two queued
  std::atomic<bool> returned{false};
  std::size_t processed_at_return = 0;
  std::thread tracker([&] {
    stage.WaitForBacklogAtMost(1);
    processed_at_return = stage.history().size();
    returned = true;
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_FALSE(returned) << "returned while three keyframes were pending";
  {
    std::lock_guard lock(m);
    released = true;
  }
  cv.notify_all();
  tracker.join();
  EXPECT_GE(processed_at_return, 2u);
  stage.Finish();
  EXPECT_EQ(stage.history().size(), 3u);

  MappingStageOptions inline_options;
  inline_options.sequential = true;
  MappingStage inline_stage(&mapping, inline_options);
  inline_stage.WaitForBacklogAtMost(0);  // nothing is ever pending inline: returns at once
  EXPECT_TRUE(inline_stage.Idle());
}

TEST(MappingStage, WaitForKeyframesTakenBeforeReturnsOnceTheOlderOnesAreDone) {
  OneKeyframeMap s;
  LocalMapping mapping(s.map.get(), s.camera, core::SE3(), LocalMappingOptions{});
  // Each keyframe's IMU update (after_keyframe) waits for a permit: keyframes finish one by
  // one, when the test says so.
  std::mutex m;
  std::condition_variable cv;
  int permits = 0;
  MappingStageOptions options;
  options.queue_capacity = 3;
  options.after_keyframe = [&] {
    std::unique_lock lock(m);
    cv.wait(lock, [&] { return permits > 0; });
    --permits;
  };
  auto permit = [&](int n) {
    {
      std::lock_guard lock(m);
      permits += n;
    }
    cv.notify_all();
  };
  MappingStage stage(&mapping, options);
  constexpr core::TimestampNs kSecond = 1'000'000'000;
  for (int i = 1; i <= 3; ++i) stage.Submit(s.id, i * kSecond);  // taken at 1, 2 and 3 s
  EXPECT_FALSE(stage.WaitForKeyframesTakenBefore(kSecond));      // none taken before 1 s

  std::atomic<bool> returned{false};
  std::size_t processed_at_return = 0;
  bool waited = false;
  std::thread tracker([&] {
    waited = stage.WaitForKeyframesTakenBefore(2 * kSecond + 1);  // the 1 s and 2 s ones
    processed_at_return = stage.history().size();
    returned = true;
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_FALSE(returned) << "returned while the 1 s keyframe was being mapped";
  permit(1);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_FALSE(returned) << "returned while the 2 s keyframe was pending";
  permit(1);
  tracker.join();
  EXPECT_TRUE(waited);
  EXPECT_GE(processed_at_return, 2u);  // the 3 s one may be mapped, waiting for its permit
  permit(1);
  stage.Finish();
  EXPECT_EQ(stage.history().size(), 3u);
  EXPECT_FALSE(stage.WaitForKeyframesTakenBefore(10 * kSecond));  // finished

  // A reset drops the queued keyframes (the newest): nothing older stays pending.
  MappingStage reset_stage(&mapping, options);
  for (int i = 1; i <= 3; ++i) reset_stage.Submit(s.id, i * kSecond);
  std::thread resetter([&] { reset_stage.Reset(); });
  permit(3);
  resetter.join();
  EXPECT_FALSE(reset_stage.WaitForKeyframesTakenBefore(10 * kSecond));
  EXPECT_TRUE(reset_stage.Idle());
}

}  // namespace
}  // namespace panoair::slam
