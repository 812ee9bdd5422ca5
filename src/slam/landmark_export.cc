#include "slam/landmark_export.h"

#include <fmt/format.h>

#include <fstream>
#include <mutex>
#include <shared_mutex>

#include "core/error.h"
#include "io/tum.h"

namespace panoair::slam {

void WriteLandmarks(const map::Map& map, const std::filesystem::path& file) {
  std::ofstream out(file);
  if (!out) throw core::InputError(file, 0, "cannot write");
  out << "# x y z observations t_first_observer_s\n";
  std::shared_lock lock(map.mutex());
  for (const auto& [id, landmark] : map.landmarks()) {
    if (landmark->bad) continue;
    bool found = false;
    core::TimestampNs t_first_ns = 0;
    for (const auto& [keyframe_id, ref] : landmark->observations) {
      const map::Keyframe* keyframe = map.keyframe(keyframe_id);
      if (keyframe != nullptr && (!found || keyframe->t_ns < t_first_ns)) {
        t_first_ns = keyframe->t_ns;
        found = true;
      }
    }
    if (!found) continue;
    out << fmt::format("{} {} {} {} {}\n", landmark->p_w.x(), landmark->p_w.y(), landmark->p_w.z(),
                       landmark->num_observations(), io::FormatNsAsSeconds(t_first_ns));
  }
  out.flush();
  if (!out) throw core::InputError(file, 0, "cannot write");
}

}  // namespace panoair::slam
