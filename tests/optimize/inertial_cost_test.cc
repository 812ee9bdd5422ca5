#include "optimize/inertial_cost.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <Eigen/QR>
#include <array>
#include <random>
#include <vector>

#include "imu/inertial_residual.h"
#include "optimize/pose_manifold.h"
#include "vi_test_scene.h"

namespace panoair::optimize {
namespace {

using namespace panoair::optimize::testing;

using MatrixRM = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Central differences of a cost function in each block's tangent: PoseManifold::Plus for the
// 7-double pose blocks, plain addition for the others. Returns num_residuals x tangent_size.
MatrixRM NumericTangentJacobian(const ceres::CostFunction& cost,
                                std::vector<std::vector<double>> blocks, int block, double h) {
  const int n = cost.num_residuals();
  const bool pose = blocks[block].size() == 7;
  const int tangent = pose ? 6 : static_cast<int>(blocks[block].size());
  const PoseManifold manifold;
  const std::vector<double> x0 = blocks[block];
  MatrixRM J(n, tangent);
  for (int k = 0; k < tangent; ++k) {
    Eigen::VectorXd r[2];
    for (int s = 0; s < 2; ++s) {
      std::vector<double> delta(tangent, 0.0);
      delta[k] = s == 0 ? h : -h;
      if (pose) {
        manifold.Plus(x0.data(), delta.data(), blocks[block].data());
      } else {
        for (int a = 0; a < tangent; ++a) blocks[block][a] = x0[a] + delta[a];
      }
      std::vector<const double*> params;
      for (const auto& b : blocks) params.push_back(b.data());
      r[s].resize(n);
      EXPECT_TRUE(cost.Evaluate(params.data(), r[s].data(), nullptr));
    }
    J.col(k) = (r[0] - r[1]) / (2.0 * h);
  }
  return J;
}

// Every analytic block (its tangent columns) against central differences; pose blocks must
// have a zero last (w) column.
void ExpectJacobiansMatch(const ceres::CostFunction& cost,
                          const std::vector<std::vector<double>>& blocks, double h,
                          double relative_tolerance) {
  const int n = cost.num_residuals();
  std::vector<const double*> params;
  for (const auto& b : blocks) params.push_back(b.data());
  std::vector<MatrixRM> analytic;
  std::vector<double*> jacobian_ptrs;
  for (const auto& b : blocks) analytic.emplace_back(n, static_cast<int>(b.size()));
  for (auto& J : analytic) jacobian_ptrs.push_back(J.data());
  Eigen::VectorXd r(n);
  ASSERT_TRUE(cost.Evaluate(params.data(), r.data(), jacobian_ptrs.data()));
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    const MatrixRM numeric = NumericTangentJacobian(cost, blocks, static_cast<int>(b), h);
    const MatrixRM tangent = analytic[b].leftCols(numeric.cols());
    const double scale = std::max(1.0, numeric.cwiseAbs().maxCoeff());
    EXPECT_LE((tangent - numeric).cwiseAbs().maxCoeff(), relative_tolerance * scale)
        << "block " << b << "\nanalytic\n"
        << tangent << "\nnumeric\n"
        << numeric;
    if (blocks[b].size() == 7) {
      EXPECT_EQ(analytic[b].col(6).cwiseAbs().maxCoeff(), 0.0) << "block " << b;
    }
  }
}

std::vector<double> PoseBlock(const core::SE3& T) {
  std::vector<double> b(7);
  PoseToBlock(T, b.data());
  return b;
}
std::vector<double> Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

struct InertialFixture {
  ViTrajectory trajectory;
  std::shared_ptr<const imu::Preintegrated> preintegrated;
  imu::NavState state_i, state_j;
  imu::ImuBias bias_i;
};

// States near (not at) the truth and a bias away from the linearisation point, so that every
// term of the residual and of its Jacobians is non-zero.
InertialFixture MakeFixture(double t_i, double t_j) {
  InertialFixture f;
  imu::ImuBias linearization;
  linearization.gyro = Eigen::Vector3d(0.001, 0.002, -0.001);
  linearization.accel = Eigen::Vector3d(0.02, 0.0, -0.03);
  f.preintegrated = Preintegrate(f.trajectory, t_i, t_j, TrueBias(), linearization);
  f.state_i = f.trajectory.State(t_i);
  f.state_j = f.trajectory.State(t_j);
  f.state_i.R_w_b = f.state_i.R_w_b * core::SO3::Exp(Eigen::Vector3d(0.01, -0.02, 0.015));
  f.state_j.R_w_b = f.state_j.R_w_b * core::SO3::Exp(Eigen::Vector3d(-0.02, 0.01, 0.03));
  f.state_i.p_w += Eigen::Vector3d(0.02, -0.01, 0.03);
  f.state_j.p_w += Eigen::Vector3d(-0.03, 0.02, 0.01);
  f.state_i.v_w += Eigen::Vector3d(0.05, 0.02, -0.04);
  f.state_j.v_w += Eigen::Vector3d(-0.02, 0.06, 0.01);
  f.bias_i = TrueBias();
  f.bias_i.gyro += Eigen::Vector3d(0.003, -0.002, 0.004);
  f.bias_i.accel += Eigen::Vector3d(-0.05, 0.08, 0.02);
  return f;
}

std::vector<std::vector<double>> InertialBlocks(const InertialFixture& f) {
  return {PoseBlock(core::SE3(f.state_i.R_w_b, f.state_i.p_w)),
          Vec(f.state_i.v_w),
          Vec(f.bias_i.gyro),
          Vec(f.bias_i.accel),
          PoseBlock(core::SE3(f.state_j.R_w_b, f.state_j.p_w)),
          Vec(f.state_j.v_w)};
}

TEST(InertialCostTest, JacobiansMatchCentralDifferences) {
  for (const auto& [t_i, t_j] : {std::pair{0.5, 0.6}, std::pair{1.0, 1.5}, std::pair{2.0, 3.0}}) {
    SCOPED_TRACE(t_j - t_i);
    const InertialFixture f = MakeFixture(t_i, t_j);
    const InertialCost cost(f.preintegrated, kGravityW);
    // The whitened residual is ~1e4-1e6 per unit of state: the tolerance is relative.
    ExpectJacobiansMatch(cost, InertialBlocks(f), 1e-6, 1e-5);
  }
}

TEST(InertialCostTest, ResidualIsWhitenedByTheCovariance) {
  const InertialFixture f = MakeFixture(1.0, 1.4);
  const InertialCost cost(f.preintegrated, kGravityW);
  const std::vector<std::vector<double>> blocks = InertialBlocks(f);
  std::vector<const double*> params;
  for (const auto& b : blocks) params.push_back(b.data());
  imu::Vector9d r;
  ASSERT_TRUE(cost.Evaluate(params.data(), r.data(), nullptr));
  const imu::Vector9d r0 =
      imu::InertialResidual(*f.preintegrated, f.state_i, f.state_j, f.bias_i, kGravityW);
  const double expected = r0.dot(f.preintegrated->covariance().inverse() * r0);
  EXPECT_GT(expected, 1.0);
  EXPECT_NEAR(r.squaredNorm(), expected, 1e-8 * expected);
  // L L^T = C^-1 with L = W^T.
  const imu::Matrix9d information = f.preintegrated->covariance().inverse();
  const imu::Matrix9d LLt = cost.sqrt_information().transpose() * cost.sqrt_information();
  EXPECT_LE((LLt - information).cwiseAbs().maxCoeff(), 1e-8 * information.cwiseAbs().maxCoeff());
}

TEST(InertialCostTest, NoiseFreeTruthGivesAZeroResidual) {
  ViTrajectory trajectory;
  const auto preintegrated = Preintegrate(trajectory, 1.0, 1.5, TrueBias(), {});
  const imu::NavState s_i = trajectory.State(1.0), s_j = trajectory.State(1.5);
  const InertialCost cost(preintegrated, kGravityW);
  const std::vector<std::vector<double>> blocks = {PoseBlock(core::SE3(s_i.R_w_b, s_i.p_w)),
                                                   Vec(s_i.v_w),
                                                   Vec(TrueBias().gyro),
                                                   Vec(TrueBias().accel),
                                                   PoseBlock(core::SE3(s_j.R_w_b, s_j.p_w)),
                                                   Vec(s_j.v_w)};
  std::vector<const double*> params;
  for (const auto& b : blocks) params.push_back(b.data());
  imu::Vector9d r;
  ASSERT_TRUE(cost.Evaluate(params.data(), r.data(), nullptr));
  // The first-order bias correction from 0 to the true bias and the 1 kHz integration leave
  // a whitened error far below 1 sigma.
  EXPECT_LT(r.norm(), 0.1);
}

TEST(InertialGravityCostTest, EqualsInertialCostAtItsGravityWithMatchingJacobians) {
  const InertialFixture f = MakeFixture(1.0, 1.5);
  const double G = kGravityW.norm();
  // A tilted, not normalised direction: the cost normalises it and its Jacobian says so.
  const Eigen::Vector3d u =
      1.3 * (core::SO3::Exp(Eigen::Vector3d(0.02, -0.015, 0)) * Eigen::Vector3d(0, 0, -1));
  const InertialGravityCost cost(f.preintegrated, G);
  std::vector<std::vector<double>> blocks = InertialBlocks(f);
  blocks.push_back(Vec(u));
  std::vector<const double*> params;
  for (const auto& b : blocks) params.push_back(b.data());
  imu::Vector9d r, r_fixed;
  ASSERT_TRUE(cost.Evaluate(params.data(), r.data(), nullptr));
  const InertialCost fixed(f.preintegrated, G * u.normalized());
  ASSERT_TRUE(fixed.Evaluate(params.data(), r_fixed.data(), nullptr));
  EXPECT_LE((r - r_fixed).cwiseAbs().maxCoeff(), 1e-12 * r.cwiseAbs().maxCoeff());
  // The tilt is felt: 1 deg of gravity over 0.5 s is far above the velocity noise.
  const InertialCost level(f.preintegrated, kGravityW);
  imu::Vector9d r_level;
  ASSERT_TRUE(level.Evaluate(params.data(), r_level.data(), nullptr));
  EXPECT_GT((r - r_level).norm(), 10.0);
  ExpectJacobiansMatch(cost, blocks, 1e-6, 1e-5);
}

TEST(SqrtInformationTest, ClampsSingularAndIndefiniteCovariances) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::MatrixXd A(9, 9);
  for (int i = 0; i < 81; ++i) A(i) = n(rng);
  // Rank 6 plus a slightly negative direction and an asymmetric rounding error.
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(A);
  const Eigen::MatrixXd Q = qr.householderQ();
  Eigen::VectorXd d(9);
  d << 1e-6, 2e-6, 3e-6, 4e-6, 5e-6, 6e-6, 0.0, 0.0, -1e-22;
  Eigen::MatrixXd C = Q * d.asDiagonal() * Q.transpose();
  C(0, 1) += 1e-20;
  const Eigen::MatrixXd W = SqrtInformation(C);
  ASSERT_TRUE(W.allFinite());
  // Bounded: no weight beyond 1 / sqrt(floor).
  const double floor = kMinEigenvalueRatio * 6e-6;
  EXPECT_LE(W.norm(), 3.0 / std::sqrt(floor));
  // In the well-determined directions W is the exact whitening.
  for (int k = 0; k < 6; ++k) {
    EXPECT_NEAR((W * Q.col(k)).norm(), 1.0 / std::sqrt(d(k)), 1e-6 / std::sqrt(d(k)));
  }
  // A zero covariance stays finite too.
  EXPECT_TRUE(SqrtInformation(Eigen::MatrixXd::Zero(6, 6)).allFinite());
}

TEST(BiasWalkCostTest, JacobiansAndWhitening) {
  ViTrajectory trajectory;
  const auto preintegrated = Preintegrate(trajectory, 1.0, 1.5, TrueBias(), {});
  const BiasWalkCost cost(preintegrated->bias_walk_covariance());
  const std::vector<std::vector<double>> blocks = {{0.001, 0.002, -0.003},
                                                   {0.01, -0.02, 0.03},
                                                   {0.0015, 0.0021, -0.0028},
                                                   {0.012, -0.018, 0.026}};
  ExpectJacobiansMatch(cost, blocks, 1e-6, 1e-7);
  std::vector<const double*> params;
  for (const auto& b : blocks) params.push_back(b.data());
  Eigen::Matrix<double, 6, 1> r, db;
  ASSERT_TRUE(cost.Evaluate(params.data(), r.data(), nullptr));
  for (int a = 0; a < 3; ++a) {
    db(a) = blocks[2][a] - blocks[0][a];
    db(3 + a) = blocks[3][a] - blocks[1][a];
  }
  const double expected = db.dot(preintegrated->bias_walk_covariance().inverse() * db);
  EXPECT_NEAR(r.squaredNorm(), expected, 1e-10 * expected);
}

TEST(BiasPriorCostTest, JacobiansAndSigmaWeighting) {
  imu::ImuBias prior;
  prior.gyro = Eigen::Vector3d(0.001, 0.0, -0.002);
  prior.accel = Eigen::Vector3d(0.1, -0.1, 0.05);
  const BiasPriorCost cost(prior, 0.01, 0.1);
  const std::vector<std::vector<double>> blocks = {{0.011, 0.0, -0.002}, {0.1, 0.1, 0.05}};
  ExpectJacobiansMatch(cost, blocks, 1e-6, 1e-8);
  std::vector<const double*> params = {blocks[0].data(), blocks[1].data()};
  Eigen::Matrix<double, 6, 1> r;
  ASSERT_TRUE(cost.Evaluate(params.data(), r.data(), nullptr));
  // One sigma off in gyro x, two in accel y.
  EXPECT_NEAR(r.squaredNorm(), 1.0 + 4.0, 1e-9);

  const Vector3PriorCost single(Eigen::Vector3d(1, 2, 3), 0.5);
  ExpectJacobiansMatch(single, {{1.5, 2.0, 2.0}}, 1e-6, 1e-8);
}

}  // namespace
}  // namespace panoair::optimize
