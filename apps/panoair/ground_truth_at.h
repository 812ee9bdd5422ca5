#pragma once

#include <filesystem>
#include <vector>

#include "core/time.h"
#include "io/ground_truth.h"

namespace panoair::app {

/// The ground-truth state at t_ns, linearly interpolated between the two rows around it (the
/// pose with core::InterpolateDecoupled). Throws core::InputError naming the sequence's
/// ground-truth file when t_ns lies outside it.
io::GroundTruthState GroundTruthAt(const std::vector<io::GroundTruthState>& gt,
                                   core::TimestampNs t_ns, const std::filesystem::path& sequence);

}  // namespace panoair::app
