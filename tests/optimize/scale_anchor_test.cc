#include "optimize/scale_anchor.h"

#include <gtest/gtest.h>

#include <random>

#include "optimize/pose_manifold.h"

namespace panoair::optimize {
namespace {

// The Jacobian (PoseManifold's tangent in the first 6 columns) equals central differences
// along that tangent, for random poses; the residual is the distance error over sigma.
TEST(ScaleAnchorCost, JacobianMatchesCentralDifferencesOnThePoseTangent) {
  std::mt19937_64 rng(31);
  std::normal_distribution<double> n(0.0, 1.0);
  const PoseManifold manifold;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector3d p_fixed(n(rng), n(rng), n(rng));
    const core::SE3 T(core::SO3::Exp(Eigen::Vector3d(n(rng), n(rng), n(rng))),
                      p_fixed + 5.0 * Eigen::Vector3d(n(rng), n(rng), n(rng)));
    const double d0 = 4.0, sigma = 0.01;
    const ScaleAnchorCost cost(p_fixed, d0, sigma);
    double block[7];
    PoseToBlock(T, block);
    const double* parameters[1] = {block};
    double residual = 0;
    Eigen::Matrix<double, 1, 7, Eigen::RowMajor> J;
    double* jacobians[1] = {J.data()};
    ASSERT_TRUE(cost.Evaluate(parameters, &residual, jacobians));
    EXPECT_NEAR(residual, ((T.translation() - p_fixed).norm() - d0) / sigma, 1e-9);
    EXPECT_EQ(J(6), 0.0);
    const double h = 1e-6;
    for (int k = 0; k < 6; ++k) {
      double delta[6] = {0, 0, 0, 0, 0, 0};
      double plus[7], minus[7];
      delta[k] = h;
      manifold.Plus(block, delta, plus);
      delta[k] = -h;
      manifold.Plus(block, delta, minus);
      double rp = 0, rm = 0;
      const double* pp[1] = {plus};
      const double* pm[1] = {minus};
      ASSERT_TRUE(cost.Evaluate(pp, &rp, nullptr));
      ASSERT_TRUE(cost.Evaluate(pm, &rm, nullptr));
      EXPECT_NEAR(J(k), (rp - rm) / (2 * h), 1e-5 * (1 + std::abs(J(k)))) << "column " << k;
    }
  }
}

}  // namespace
}  // namespace panoair::optimize
