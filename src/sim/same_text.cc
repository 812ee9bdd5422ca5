#include "sim/same_text.h"

#include <fstream>

#include "core/error.h"

namespace panoair::sim {

void RequireSameText(const std::filesystem::path& expected, const std::filesystem::path& found,
                     const std::string& hint) {
  std::ifstream a(expected, std::ios::binary), b(found, std::ios::binary);
  if (!b) throw core::InputError(found, 0, "missing: not a folder panoair sim wrote");
  std::string line_a, line_b;
  for (long line = 1;; ++line) {
    const bool more_a = static_cast<bool>(std::getline(a, line_a));
    const bool more_b = static_cast<bool>(std::getline(b, line_b));
    if (!more_a && !more_b) return;
    if (more_a != more_b || line_a != line_b) throw core::InputError(found, line, hint);
  }
}

}  // namespace panoair::sim
