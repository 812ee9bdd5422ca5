#pragma once

#include <filesystem>

#include "map/map.h"

namespace panoair::slam {

/// Writes the map's landmarks (the bad ones left out) to `file`, one per line after a '#'
/// header: `x y z observations t_first_observer_s`. The position is in the map's world frame,
/// the frame of the run's trajectories; observations counts the observing keyframes; the time
/// is that of the earliest keyframe still observing it (9 decimals, the sequence's clock), so
/// that a tool can cast the ray from that camera into the ground truth's world. Landmarks
/// without an observing keyframe are skipped. Takes the map's mutex shared. Throws
/// core::InputError naming the file when it cannot be written.
void WriteLandmarks(const map::Map& map, const std::filesystem::path& file);

}  // namespace panoair::slam
