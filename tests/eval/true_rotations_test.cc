#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "core/se3.h"
#include "core/sim3.h"
#include "core/so3.h"
#include "eval/alignment.h"

namespace panoair::eval {
namespace {

// A curved, climbing, turning flight: positions off a line so the Sim3 fit is well posed.
std::vector<core::SE3> TrueFlight() {
  std::vector<core::SE3> T_gt_b;
  for (int i = 0; i < 40; ++i) {
    const double t = 0.25 * i;
    const Eigen::Vector3d p(20.0 * std::sin(0.3 * t), 12.0 * std::cos(0.2 * t) + t, 0.4 * t);
    const core::SO3 R = core::SO3::Exp(Eigen::Vector3d(0.05 * std::sin(t), 0.04, 0.3 * t));
    T_gt_b.emplace_back(R, p);
  }
  return T_gt_b;
}

// The estimate's frame: a Sim3 S_est_gt away from the truth's.
const core::Sim3 kEstFromGt(core::SO3::Exp(Eigen::Vector3d(0.2, -0.1, 1.3)),
                            Eigen::Vector3d(4.0, -2.0, 7.0), 0.8);

core::SE3 InEstimateFrame(const core::SE3& T_gt_b) {
  return core::SE3(kEstFromGt.so3() * T_gt_b.so3(), kEstFromGt * T_gt_b.translation());
}

double AngleBetween(const core::SO3& a, const core::SO3& b) { return (a.Inverse() * b).Angle(); }

TEST(WithTrueRotations, ASim3ImageOfTheTruthComesBackUnchanged) {
  const std::vector<core::SE3> T_gt_b = TrueFlight();
  std::vector<core::SE3> T_est_b;
  for (const core::SE3& T : T_gt_b) T_est_b.push_back(InEstimateFrame(T));
  const std::vector<core::SE3> out = WithTrueRotations(T_est_b, T_gt_b);
  ASSERT_EQ(out.size(), T_est_b.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_LT(AngleBetween(out[i].so3(), T_est_b[i].so3()), 1e-9) << i;
    EXPECT_EQ(out[i].translation(), T_est_b[i].translation()) << i;
  }
}

TEST(WithTrueRotations, ReplacesWrongRotationsAndKeepsThePositions) {
  const std::vector<core::SE3> T_gt_b = TrueFlight();
  std::vector<core::SE3> T_exact, T_est_b;
  for (std::size_t i = 0; i < T_gt_b.size(); ++i) {
    T_exact.push_back(InEstimateFrame(T_gt_b[i]));
    // Rotations tilted by up to ~1 deg, growing along the flight (a bent map's signature),
    // positions as exact: the fit sees only positions, so it recovers the frame exactly.
    const core::SO3 tilt = core::SO3::Exp(Eigen::Vector3d(4e-4 * i, -3e-4 * i, 1e-4 * i));
    T_est_b.emplace_back(T_exact.back().so3() * tilt, T_exact.back().translation());
  }
  ASSERT_GT(AngleBetween(T_est_b.back().so3(), T_exact.back().so3()), 0.015);
  const std::vector<core::SE3> out = WithTrueRotations(T_est_b, T_gt_b);
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_LT(AngleBetween(out[i].so3(), T_exact[i].so3()), 1e-9) << i;
    EXPECT_EQ(out[i].translation(), T_est_b[i].translation()) << i;
  }
}

TEST(WithTrueRotations, RejectsMismatchedOrTooFewPoses) {
  const std::vector<core::SE3> T_gt_b = TrueFlight();
  std::vector<core::SE3> fewer(T_gt_b.begin(), T_gt_b.end() - 1);
  EXPECT_THROW(WithTrueRotations(fewer, T_gt_b), std::invalid_argument);
  std::vector<core::SE3> two(T_gt_b.begin(), T_gt_b.begin() + 2);
  EXPECT_THROW(WithTrueRotations(two, two), std::invalid_argument);
}

}  // namespace
}  // namespace panoair::eval
