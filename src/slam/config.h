#pragma once

#include <filesystem>

#include "core/config.h"
#include "slam/system.h"

namespace panoair::slam {

/// Parses a SLAM configuration (config/erp_mono.yaml documents every key). Every key is
/// optional and defaults to SystemOptions' in-class value (orb.num_levels: kInertialOrbNumLevels
/// when inertial.enabled is true); unknown keys and out-of-range
/// values are core::InputError naming the file, line and key.
SystemOptions ParseSystemOptions(core::ConfigNode& root);
SystemOptions LoadSystemOptions(const std::filesystem::path& file);

}  // namespace panoair::slam
