#pragma once

#include <filesystem>
#include <string>

namespace panoair::sim {

/// Throws core::InputError at the first line of `found` that differs from `expected` (or
/// "missing" if `found` cannot be read), the message ending in `hint`. Used where a folder is
/// checked against what a scenario writes (Simulator::Resume, WriteWithImagesFrom).
void RequireSameText(const std::filesystem::path& expected, const std::filesystem::path& found,
                     const std::string& hint);

}  // namespace panoair::sim
