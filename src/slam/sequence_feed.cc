#include "slam/sequence_feed.h"

#include <chrono>
#include <optional>
#include <thread>

namespace panoair::slam {

std::size_t FeedSequence(io::SequenceReader* reader, System* system, bool inertial,
                         std::size_t max_images, const FrameCallback& on_frame, bool real_time) {
  const std::size_t limit = max_images > 0 ? max_images : static_cast<std::size_t>(-1);
  std::size_t done = 0;
  std::optional<std::chrono::steady_clock::time_point> wall_start;
  core::TimestampNs first_t_ns = 0;
  const auto process = [&](const io::ImageFrame& image) {
    if (real_time) {
      if (!wall_start) {
        wall_start = std::chrono::steady_clock::now();
        first_t_ns = image.t_ns;
      }
      std::this_thread::sleep_until(*wall_start +
                                    std::chrono::nanoseconds(image.t_ns - first_t_ns));
    }
    const TrackingResult result = system->ProcessImage(image.index, image.t_ns, image.gray);
    ++done;
    if (on_frame) on_frame(result, done);
  };
  std::optional<io::ImageFrame> pending;
  io::SequenceEvent event;
  while (done < limit && reader->Next(&event)) {
    if (!event.is_image()) {
      system->AddImu(event.imu);
      if (pending && event.imu.t_ns >= pending->t_ns) {
        process(*pending);
        pending.reset();
      }
      continue;
    }
    if (pending) process(*pending);  // no IMU sample came after it: tracked without
    pending.reset();
    if (done >= limit) break;
    if (!inertial) {
      process(event.image);
    } else {
      pending = event.image;
      pending->gray = event.image.gray.clone();  // the reader may reuse its buffer
    }
  }
  if (pending && done < limit) process(*pending);
  return done;
}

}  // namespace panoair::slam
