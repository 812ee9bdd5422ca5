#include "slam/triangulation_matching.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include "feature/descriptor_distance.h"

namespace panoair::slam {
namespace {

// A ray closer than this (sine of the angle) to the baseline spans no epipolar plane.
constexpr double kAlongBaselineSine = 1e-9;

// Candidates of C1 at least this far (sine of the angle) from the baseline's axis are looked
// up by azimuth around it; the rest, two caps of 14.5 deg (3 % of the sphere), are tested all.
constexpr double kAzimuthIndexSine = 0.25;

// The candidates of C1 by azimuth around the baseline axis t_hat, so that the gate of a
// bearing of C0 needs only a window of them. In C1, every epipolar plane contains t_hat; a
// bearing f1 = cos(theta) t_hat + sin(theta) (cos(phi) e1 + sin(phi) e2) is at sine
// sin(theta) |sin(phi - phi0)| from the plane of azimuth phi0, and on the plane's positive-depth
// half only if sin(theta) cos(phi - phi0) >= -gate. For sin(theta) >= kAzimuthIndexSine and
// gate sine <= s_max, both hold only within |phi - phi0| <= asin(s_max / kAzimuthIndexSine)
// when that ratio is below 1/sqrt(2) (the half near phi0 + pi then fails the second test).
class AzimuthIndex {
 public:
  AzimuthIndex(const Eigen::Matrix<double, Eigen::Dynamic, 3>& bearings,
               const Eigen::Vector3d& t_hat, double max_gate_sine)
      : t_hat_(t_hat) {
    // Any unit vector not along t_hat completes the frame.
    const Eigen::Vector3d helper =
        std::abs(t_hat.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    e1_ = t_hat.cross(helper).normalized();
    e2_ = t_hat.cross(e1_);
    const double ratio = max_gate_sine / kAzimuthIndexSine;
    if (ratio >= 0.7) {  // a gate this wide leaves nothing to prune: every candidate is tested
      for (int j = 0; j < bearings.rows(); ++j) near_axis_.push_back(j);
      return;
    }
    half_width_ = std::asin(ratio) + 1e-6;  // and a margin for the rounding of the tests
    for (int j = 0; j < bearings.rows(); ++j) {
      const Eigen::Vector3d f = bearings.row(j).transpose();
      const Eigen::Vector3d off_axis = f - f.dot(t_hat) * t_hat;
      if (off_axis.norm() < kAzimuthIndexSine) {
        near_axis_.push_back(j);
      } else {
        by_azimuth_.push_back({Azimuth(f), j});
      }
    }
    std::sort(by_azimuth_.begin(), by_azimuth_.end());
  }

  double Azimuth(const Eigen::Vector3d& f) const { return std::atan2(f.dot(e2_), f.dot(e1_)); }

  // Calls visit(j) for every candidate that may pass the gate of the plane through f0 (in C1),
  // each once, in no particular order.
  template <typename Visit>
  void ForEachCandidate(const Eigen::Vector3d& f0, Visit visit) const {
    for (int j : near_axis_) visit(j);
    if (by_azimuth_.empty()) return;
    const double phi0 = Azimuth(f0);
    const double lo = phi0 - half_width_, hi = phi0 + half_width_;
    VisitRange(std::max(lo, -std::numbers::pi), std::min(hi, std::numbers::pi), visit);
    if (lo < -std::numbers::pi) VisitRange(lo + 2 * std::numbers::pi, std::numbers::pi, visit);
    if (hi > std::numbers::pi) VisitRange(-std::numbers::pi, hi - 2 * std::numbers::pi, visit);
  }

 private:
  template <typename Visit>
  void VisitRange(double from, double to, Visit& visit) const {
    auto it = std::lower_bound(by_azimuth_.begin(), by_azimuth_.end(),
                               std::pair<double, int>{from, std::numeric_limits<int>::min()});
    for (; it != by_azimuth_.end() && it->first <= to; ++it) visit(it->second);
  }

  Eigen::Vector3d t_hat_, e1_, e2_;
  double half_width_ = 0;
  std::vector<int> near_axis_;
  std::vector<std::pair<double, int>> by_azimuth_;  // (azimuth, candidate), ascending
};

}  // namespace

double EpipolarAngle(const core::SE3& T_c1_c0, const Eigen::Vector3d& bearing_c0,
                     const Eigen::Vector3d& bearing_c1) {
  // In C1 the ray of bearing_c0 is t + lambda R f0 (t = centre of C0); with C1's centre it
  // spans the plane of normal t x R f0, the essential matrix applied to f0.
  const Eigen::Vector3d t = T_c1_c0.translation();
  const Eigen::Vector3d f0 = T_c1_c0.rotation() * bearing_c0.normalized();
  const Eigen::Vector3d normal = t.cross(f0);
  const double norm = normal.norm();
  if (t.norm() == 0.0 || norm < kAlongBaselineSine * t.norm()) return std::numbers::pi / 2.0;
  const double s = std::abs(normal.dot(bearing_c1.normalized())) / norm;
  return std::asin(std::min(1.0, s));
}

std::vector<feature::Match> MatchForTriangulation(const feature::FeatureSet& set0,
                                                  const std::vector<int>& candidates0,
                                                  const feature::FeatureSet& set1,
                                                  const std::vector<int>& candidates1,
                                                  const core::SE3& T_c1_c0,
                                                  const TriangulationMatchOptions& options) {
  std::vector<feature::Match> matches;
  const Eigen::Vector3d t = T_c1_c0.translation();
  if (candidates0.empty() || candidates1.empty() || t.norm() == 0.0) return matches;
  const Eigen::Vector3d t_hat = t.normalized();
  const Eigen::Matrix3d R_c1_c0 = T_c1_c0.rotation();
  const bool binary = feature::LayoutOf(set0.type).binary;
  const float max_distance = binary ? static_cast<float>(options.max_hamming) : options.max_l2;

  // Bearings of the candidates in C1 as rows, and the sine of each one's gate (by level).
  const int n1 = static_cast<int>(candidates1.size());
  Eigen::Matrix<double, Eigen::Dynamic, 3> bearings1(n1, 3);
  std::vector<double> sin_gate(n1);
  double max_sin_gate = 0;
  for (int j = 0; j < n1; ++j) {
    const feature::Keypoint& kp = set1.keypoints[candidates1[j]];
    bearings1.row(j) = kp.bearing_c.normalized().transpose();
    const double gate = options.max_epipolar_angle_rad * std::pow(options.scale_factor, kp.level);
    sin_gate[j] = std::sin(std::min(gate, std::numbers::pi / 2.0));
    max_sin_gate = std::max(max_sin_gate, sin_gate[j]);
  }
  const AzimuthIndex index(bearings1, t_hat, max_sin_gate);

  for (int i0 : candidates0) {
    const Eigen::Vector3d f0 = R_c1_c0 * set0.keypoints[i0].bearing_c.normalized();
    const Eigen::Vector3d normal = t_hat.cross(f0);
    const double norm = normal.norm();
    if (norm < kAlongBaselineSine) continue;
    const Eigen::Vector3d n = normal / norm;
    // With f1 near the plane, (t x f1).n >= 0 and (f1 x f0).n >= 0 hold exactly on the arc
    // from t (depth 0 along f0) to f0 (depth infinity): the points of positive depth.
    const Eigen::Vector3d bound_t = n.cross(t_hat);
    const Eigen::Vector3d bound_f0 = f0.cross(n);
    // The best descriptor distance, the lowest candidate index among equals (the order of the
    // visits does not matter), and the second best distance.
    float best = std::numeric_limits<float>::infinity(), second = best;
    int best_j = -1;
    index.ForEachCandidate(f0, [&](int j) {
      const double s = sin_gate[j];
      const Eigen::Vector3d f1 = bearings1.row(j).transpose();
      if (std::abs(f1.dot(n)) > s || f1.dot(bound_t) < -s || f1.dot(bound_f0) < -s) return;
      const float d = feature::DescriptorDistance(set0.descriptors, i0, set1.descriptors,
                                                  candidates1[j], set0.type);
      if (d < best || (d == best && j < best_j)) {
        second = best;
        best = d;
        best_j = j;
      } else if (d < second) {
        second = d;
      }
    });
    if (best_j < 0 || best > max_distance) continue;
    if (options.ratio < 1.f && !(best < options.ratio * second)) continue;
    matches.push_back({i0, candidates1[best_j], best});
  }

  // One match per keypoint of set1: the closest descriptor wins, the earlier query on ties.
  std::vector<int> owner(set1.keypoints.size(), -1);
  for (int k = 0; k < static_cast<int>(matches.size()); ++k) {
    int& o = owner[matches[k].train];
    if (o < 0 || matches[k].distance < matches[o].distance) o = k;
  }
  std::vector<feature::Match> unique;
  for (int k = 0; k < static_cast<int>(matches.size()); ++k) {
    if (owner[matches[k].train] == k) unique.push_back(matches[k]);
  }
  std::sort(unique.begin(), unique.end(),
            [](const feature::Match& a, const feature::Match& b) { return a.query < b.query; });
  return unique;
}

}  // namespace panoair::slam
