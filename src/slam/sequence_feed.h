#pragma once

#include <cstddef>
#include <functional>

#include "io/sequence_reader.h"
#include "slam/system.h"

namespace panoair::slam {

/// Called after each processed image with its result and the number of images done.
using FrameCallback = std::function<void(const TrackingResult& result, std::size_t done)>;

/// Feeds a sequence to the system in time order until max_images images are processed (0: all)
/// and returns how many were. IMU samples go to System::AddImu as they come. In
/// visual-inertial mode an image waits for the first IMU sample at or after its time (images
/// fall between samples), so that the IMU covers the interval up to it when it is tracked.
/// real_time: an image is handed over no earlier than its time after the first image, on the
/// wall clock from the first one, as a live camera delivers them (with --stride 3, one image
/// every 0.1 s), so that local mapping has the time it has in flight. A late image is still
/// processed, never dropped. Off, images go as fast as tracking takes them.
/// Images are extracted (System::Extract) on a thread of their own, up to two ahead of the one
/// tracked (in real time, each from its arrival); the results are those of ProcessImage.
std::size_t FeedSequence(io::SequenceReader* reader, System* system, bool inertial,
                         std::size_t max_images, const FrameCallback& on_frame = {},
                         bool real_time = false);

}  // namespace panoair::slam
