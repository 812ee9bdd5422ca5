#include "apps/panoair/ground_truth_at.h"

#include <algorithm>
#include <string>

#include "core/error.h"
#include "core/se3.h"
#include "io/tum.h"

namespace panoair::app {

io::GroundTruthState GroundTruthAt(const std::vector<io::GroundTruthState>& gt,
                                   core::TimestampNs t_ns, const std::filesystem::path& sequence) {
  auto after = std::lower_bound(
      gt.begin(), gt.end(), t_ns,
      [](const io::GroundTruthState& s, core::TimestampNs t) { return s.t_ns < t; });
  if (after == gt.end() || (after == gt.begin() && after->t_ns != t_ns)) {
    throw core::InputError(sequence / "state_groundtruth_estimate0/data.csv", 0,
                           "no ground truth around " + io::FormatNsAsSeconds(t_ns) + " s");
  }
  if (after->t_ns == t_ns) return *after;
  const io::GroundTruthState& a = *(after - 1);
  const io::GroundTruthState& b = *after;
  const double s = static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  io::GroundTruthState out = a;
  out.t_ns = t_ns;
  out.T_w_b = core::InterpolateDecoupled(a.T_w_b, b.T_w_b, s);
  out.v_w = (1 - s) * a.v_w + s * b.v_w;
  out.bias_gyro = (1 - s) * a.bias_gyro + s * b.bias_gyro;
  out.bias_accel = (1 - s) * a.bias_accel + s * b.bias_accel;
  return out;
}

}  // namespace panoair::app
