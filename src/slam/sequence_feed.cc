#include "slam/sequence_feed.h"

#include <chrono>
#include <deque>
#include <future>
#include <optional>
#include <thread>
#include <utility>

#include "slam/extraction_ahead.h"

namespace panoair::slam {

namespace {

using Clock = std::chrono::steady_clock;

// An event of the sequence; an image's comes with the future of its features.
struct AheadEvent {
  io::SequenceEvent event;
  std::future<ExtractedImage> features;
};

// The reader's events in their order, read far enough ahead that `depth` images are always
// submitted for extraction: while one is tracked, the next ones are being extracted. Images
// beyond max_images are neither submitted nor delivered.
class EventsAhead {
 public:
  EventsAhead(io::SequenceReader* reader, ExtractionAhead* extraction, std::size_t max_images,
              std::size_t depth, std::function<Clock::time_point(core::TimestampNs)> arrival)
      : reader_(reader),
        extraction_(extraction),
        max_images_(max_images),
        depth_(depth),
        arrival_(std::move(arrival)) {}

  bool Next(AheadEvent* out) {
    while (!exhausted_ && images_queued_ < depth_) Pull();
    if (queue_.empty()) return false;
    *out = std::move(queue_.front());
    queue_.pop_front();
    if (out->event.is_image()) --images_queued_;
    return true;
  }

 private:
  void Pull() {
    AheadEvent ahead;
    if (!reader_->Next(&ahead.event)) {
      exhausted_ = true;
      return;
    }
    if (ahead.event.is_image()) {
      if (submitted_ >= max_images_) {
        exhausted_ = true;
        return;
      }
      // The reader may reuse its buffer; the extraction thread reads this copy.
      ahead.features =
          extraction_->Submit(ahead.event.image.gray.clone(), arrival_(ahead.event.image.t_ns));
      ahead.event.image.gray.release();  // tracking needs only the features
      ++submitted_;
      ++images_queued_;
    }
    queue_.push_back(std::move(ahead));
  }

  io::SequenceReader* reader_;
  ExtractionAhead* extraction_;
  std::size_t max_images_;
  std::size_t depth_;
  std::function<Clock::time_point(core::TimestampNs)> arrival_;
  std::deque<AheadEvent> queue_;
  std::size_t images_queued_ = 0;
  std::size_t submitted_ = 0;
  bool exhausted_ = false;
};

// Images submitted for extraction ahead of the one being tracked: with 2, extraction keeps
// one image in hand when tracking takes a little longer than it for a frame or two.
constexpr std::size_t kExtractionDepth = 2;

}  // namespace

std::size_t FeedSequence(io::SequenceReader* reader, System* system, bool inertial,
                         std::size_t max_images, const FrameCallback& on_frame, bool real_time) {
  const std::size_t limit = max_images > 0 ? max_images : static_cast<std::size_t>(-1);
  std::size_t done = 0;
  // Real time: an image exists from its time after the first image, on the wall clock from
  // when the first one was read; neither its extraction nor its tracking starts earlier.
  std::optional<Clock::time_point> wall_start;
  core::TimestampNs first_t_ns = 0;
  const auto arrival = [&](core::TimestampNs t_ns) -> Clock::time_point {
    if (!real_time) return {};
    if (!wall_start) {
      wall_start = Clock::now();
      first_t_ns = t_ns;
    }
    return *wall_start + std::chrono::nanoseconds(t_ns - first_t_ns);
  };
  ExtractionAhead extraction(*system);
  EventsAhead events(reader, &extraction, limit, kExtractionDepth, arrival);

  const auto process = [&](AheadEvent& image) {
    if (real_time) std::this_thread::sleep_until(arrival(image.event.image.t_ns));
    const TrackingResult result = system->ProcessExtracted(
        image.event.image.index, image.event.image.t_ns, image.features.get());
    ++done;
    if (on_frame) on_frame(result, done);
  };
  std::optional<AheadEvent> pending;
  AheadEvent ahead;
  while (done < limit && events.Next(&ahead)) {
    if (!ahead.event.is_image()) {
      system->AddImu(ahead.event.imu);
      if (pending && ahead.event.imu.t_ns >= pending->event.image.t_ns) {
        process(*pending);
        pending.reset();
      }
      continue;
    }
    if (pending) process(*pending);  // no IMU sample came after it: tracked without
    pending.reset();
    if (done >= limit) break;
    if (!inertial) {
      process(ahead);
    } else {
      pending = std::move(ahead);
    }
  }
  if (pending && done < limit) process(*pending);
  return done;
}

}  // namespace panoair::slam
