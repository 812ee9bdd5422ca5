#include "optimize/pose_inertial.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>

#include "optimize/inertial_cost.h"
#include "optimize/pose_manifold.h"
#include "optimize/pose_visual_problem.h"

namespace panoair::optimize {
namespace {

using Vector15d = Eigen::Matrix<double, 15, 1>;
using Matrix15d = Eigen::Matrix<double, 15, 15>;

// ORB-SLAM3 drops the robust kernel from the third round on, as in PoseOptimization.
constexpr int kHuberRounds = 2;
// The frame's free state; its tangent is [dp, dphi (PoseManifold), dv, dbg, dba].
struct FrameState {
  std::array<double, 7> pose{};
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  Eigen::Vector3d bg = Eigen::Vector3d::Zero();
  Eigen::Vector3d ba = Eigen::Vector3d::Zero();

  explicit FrameState(const InertialState& s) : v(s.v_w), bg(s.bias.gyro), ba(s.bias.accel) {
    PoseToBlock(s.T_w_b, pose.data());
  }
  InertialState ToState() const {
    InertialState s;
    s.T_w_b = BlockToPose(pose.data());
    s.v_w = v;
    s.bias.gyro = bg;
    s.bias.accel = ba;
    return s;
  }
  bool AllFinite() const {
    return std::all_of(pose.begin(), pose.end(), [](double x) { return std::isfinite(x); }) &&
           v.allFinite() && bg.allFinite() && ba.allFinite();
  }
  // The state moved by a tangent step.
  FrameState Plus(const Eigen::Matrix<double, 15, 1>& dx) const {
    FrameState out = *this;
    PoseManifold().Plus(pose.data(), dx.data(), out.pose.data());
    out.v += dx.segment<3>(6);
    out.bg += dx.segment<3>(9);
    out.ba += dx.segment<3>(12);
    return out;
  }
};

// The residuals both variants share: the frame's observations, and the IMU and the bias walk
// from the reference (or the previous frame) to it.
struct FrameTerms {
  FrameTerms(const camera::Equirectangular& camera, const core::SE3& T_b_c,
             const Eigen::Vector3d& g_w, const std::shared_ptr<const imu::Preintegrated>& imu,
             const std::vector<PoseObservation>& observations, const PoseInertialOptions& options)
      : visual(camera, T_b_c, observations, options.residual),
        inertial(imu, g_w),
        bias_walk(imu->bias_walk_covariance()),
        visual_weight(1.0 / (options.visual_noise_px * options.visual_noise_px)) {}

  PoseVisualProblem visual;
  InertialCost inertial;
  BiasWalkCost bias_walk;
  double visual_weight;
};

template <int N>
struct LinearizationN {
  Eigen::Matrix<double, N, N> H = Eigen::Matrix<double, N, N>::Zero();
  Eigen::Matrix<double, N, 1> g = Eigen::Matrix<double, N, 1>::Zero();
  double cost = 0.0;
};
using Linearization = LinearizationN<15>;

// The frame's cost: visual_weight * sum rho(|r_k|^2) over the active observations, plus the
// squared whitened InertialCost from the fixed reference and BiasWalkCost to it; the same
// cost functions as the VI BA, evaluated directly instead of through a Ceres problem (which
// cost more to build each round than the 15-dof solve itself).
class PoseInertialProblem {
 public:
  PoseInertialProblem(const camera::Equirectangular& camera, const core::SE3& T_b_c,
                      const Eigen::Vector3d& g_w, const InertialState& reference,
                      const std::shared_ptr<const imu::Preintegrated>& reference_to_frame,
                      const std::vector<PoseObservation>& observations,
                      const PoseInertialOptions& options)
      : terms_(camera, T_b_c, g_w, reference_to_frame, observations, options),
        reference_(reference) {}

  Linearization Linearize(const FrameState& s, const std::vector<bool>& active, bool huber,
                          double delta) const {
    Linearization lin;
    const PoseLinearization visual = terms_.visual.Linearize(s.pose.data(), active, huber, delta);
    if (!std::isfinite(visual.cost)) {
      lin.cost = std::numeric_limits<double>::infinity();
      return lin;
    }
    lin.H.topLeftCorner<6, 6>() = terms_.visual_weight * visual.H;
    lin.g.head<6>() = terms_.visual_weight * visual.g;
    lin.cost = terms_.visual_weight * visual.cost;

    Eigen::Matrix<double, 9, 1> r_inertial;
    Eigen::Matrix<double, 9, 7, Eigen::RowMajor> J_pose;
    Eigen::Matrix<double, 9, 3, Eigen::RowMajor> J_v;
    const double* inertial_blocks[6] = {reference_.pose.data(), reference_.v.data(),
                                        reference_.bg.data(),   reference_.ba.data(),
                                        s.pose.data(),          s.v.data()};
    double* inertial_jacobians[6] = {nullptr, nullptr, nullptr, nullptr, J_pose.data(), J_v.data()};
    if (!terms_.inertial.Evaluate(inertial_blocks, r_inertial.data(), inertial_jacobians)) {
      lin.cost = std::numeric_limits<double>::infinity();
      return lin;
    }
    Eigen::Matrix<double, 9, 9> J_i;  // columns: pose tangent (6), velocity (3)
    J_i.leftCols<6>() = J_pose.leftCols<6>();
    J_i.rightCols<3>() = J_v;
    lin.H.topLeftCorner<9, 9>().noalias() += J_i.transpose() * J_i;
    lin.g.head<9>().noalias() += J_i.transpose() * r_inertial;
    lin.cost += r_inertial.squaredNorm();

    Eigen::Matrix<double, 6, 1> r_walk;
    Eigen::Matrix<double, 6, 3, Eigen::RowMajor> J_bg, J_ba;
    const double* walk_blocks[4] = {reference_.bg.data(), reference_.ba.data(), s.bg.data(),
                                    s.ba.data()};
    double* walk_jacobians[4] = {nullptr, nullptr, J_bg.data(), J_ba.data()};
    terms_.bias_walk.Evaluate(walk_blocks, r_walk.data(), walk_jacobians);
    Eigen::Matrix<double, 6, 6> J_b;  // columns: gyro bias, accel bias
    J_b.leftCols<3>() = J_bg;
    J_b.rightCols<3>() = J_ba;
    lin.H.bottomRightCorner<6, 6>().noalias() += J_b.transpose() * J_b;
    lin.g.tail<6>().noalias() += J_b.transpose() * r_walk;
    lin.cost += r_walk.squaredNorm();
    return lin;
  }

  FrameState Retract(const FrameState& s, const Vector15d& dx) const { return s.Plus(dx); }

  void Chi2(const FrameState& s, std::vector<double>* chi2) const {
    terms_.visual.Chi2(s.pose.data(), chi2);
  }

 private:
  FrameTerms terms_;
  FrameState reference_;
};

// The previous and the current frame of the frame-to-frame variant; tangent [i (15), j (15)].
struct PairState {
  FrameState i;
  FrameState j;
  bool AllFinite() const { return i.AllFinite() && j.AllFinite(); }
};

using Vector30d = Eigen::Matrix<double, 30, 1>;

// The prior residual e = x_i - x_prior in InertialPrior's tangent (PoseManifold's Minus for
// the pose: [R0^T (p - p0), Log(R0^T R)]) and its Jacobian in the right-perturbation of x_i:
// d e_p / d dp = R0^T R, d e_phi / d dphi = Jr^-1(e_phi) (Forster et al. 2017, Eq. 8).
void PriorResidual(const FrameState& x, const FrameState& prior, Vector15d* e, Matrix15d* J) {
  const core::SE3 T = BlockToPose(x.pose.data());
  const core::SE3 T0 = BlockToPose(prior.pose.data());
  const core::SO3 R0_inv = T0.so3().Inverse();
  const Eigen::Vector3d e_phi = (R0_inv * T.so3()).Log();
  e->segment<3>(0) = R0_inv * (T.translation() - T0.translation());
  e->segment<3>(3) = e_phi;
  e->segment<3>(6) = x.v - prior.v;
  e->segment<3>(9) = x.bg - prior.bg;
  e->segment<3>(12) = x.ba - prior.ba;
  J->setIdentity();
  J->block<3, 3>(0, 0) = (R0_inv * T.so3()).matrix();
  J->block<3, 3>(3, 3) = core::SO3::RightJacobianInverse(e_phi);
}

// The frame-to-frame problem: visual_weight * sum rho(|r_k|^2) on j's pose, the InertialCost
// and BiasWalkCost from i to j (both ends free), and e^T A e, the prior of i (A its
// information).
class PoseInertialPairProblem {
 public:
  PoseInertialPairProblem(const camera::Equirectangular& camera, const core::SE3& T_b_c,
                          const Eigen::Vector3d& g_w, const InertialPrior& previous,
                          const std::shared_ptr<const imu::Preintegrated>& previous_to_frame,
                          const std::vector<PoseObservation>& observations,
                          const PoseInertialOptions& options)
      : terms_(camera, T_b_c, g_w, previous_to_frame, observations, options),
        prior_state_(previous.state),
        prior_information_(previous.information) {}

  LinearizationN<30> Linearize(const PairState& s, const std::vector<bool>& active, bool huber,
                               double delta) const {
    LinearizationN<30> lin;
    const PoseLinearization visual = terms_.visual.Linearize(s.j.pose.data(), active, huber, delta);
    if (!std::isfinite(visual.cost)) {
      lin.cost = std::numeric_limits<double>::infinity();
      return lin;
    }
    lin.H.block<6, 6>(15, 15) = terms_.visual_weight * visual.H;
    lin.g.segment<6>(15) = terms_.visual_weight * visual.g;
    lin.cost = terms_.visual_weight * visual.cost;

    Eigen::Matrix<double, 9, 1> r_inertial;
    Eigen::Matrix<double, 9, 7, Eigen::RowMajor> J_pose_i, J_pose_j;
    Eigen::Matrix<double, 9, 3, Eigen::RowMajor> J_v_i, J_bg_i, J_ba_i, J_v_j;
    const double* inertial_blocks[6] = {s.i.pose.data(), s.i.v.data(),    s.i.bg.data(),
                                        s.i.ba.data(),   s.j.pose.data(), s.j.v.data()};
    double* inertial_jacobians[6] = {J_pose_i.data(), J_v_i.data(),    J_bg_i.data(),
                                     J_ba_i.data(),   J_pose_j.data(), J_v_j.data()};
    if (!terms_.inertial.Evaluate(inertial_blocks, r_inertial.data(), inertial_jacobians)) {
      lin.cost = std::numeric_limits<double>::infinity();
      return lin;
    }
    // Columns in the 30-dof tangent: i's pose, v, bg, ba (0-14), j's pose, v (15-23).
    Eigen::Matrix<double, 9, 24> J_inertial;
    J_inertial.leftCols<6>() = J_pose_i.leftCols<6>();
    J_inertial.middleCols<3>(6) = J_v_i;
    J_inertial.middleCols<3>(9) = J_bg_i;
    J_inertial.middleCols<3>(12) = J_ba_i;
    J_inertial.middleCols<6>(15) = J_pose_j.leftCols<6>();
    J_inertial.middleCols<3>(21) = J_v_j;
    lin.H.topLeftCorner<24, 24>().noalias() += J_inertial.transpose() * J_inertial;
    lin.g.head<24>().noalias() += J_inertial.transpose() * r_inertial;
    lin.cost += r_inertial.squaredNorm();

    Eigen::Matrix<double, 6, 1> r_walk;
    Eigen::Matrix<double, 6, 3, Eigen::RowMajor> J_bg_wi, J_ba_wi, J_bg_wj, J_ba_wj;
    const double* walk_blocks[4] = {s.i.bg.data(), s.i.ba.data(), s.j.bg.data(), s.j.ba.data()};
    double* walk_jacobians[4] = {J_bg_wi.data(), J_ba_wi.data(), J_bg_wj.data(), J_ba_wj.data()};
    terms_.bias_walk.Evaluate(walk_blocks, r_walk.data(), walk_jacobians);
    Eigen::Matrix<double, 6, 12> J_walk;  // columns: bg_i, ba_i (9-14), bg_j, ba_j (24-29)
    J_walk << J_bg_wi, J_ba_wi, J_bg_wj, J_ba_wj;
    const Eigen::Matrix<double, 12, 12> H_walk = J_walk.transpose() * J_walk;
    const Eigen::Matrix<double, 12, 1> g_walk = J_walk.transpose() * r_walk;
    lin.H.block<6, 6>(9, 9) += H_walk.topLeftCorner<6, 6>();
    lin.H.block<6, 6>(9, 24) += H_walk.topRightCorner<6, 6>();
    lin.H.block<6, 6>(24, 9) += H_walk.bottomLeftCorner<6, 6>();
    lin.H.block<6, 6>(24, 24) += H_walk.bottomRightCorner<6, 6>();
    lin.g.segment<6>(9) += g_walk.head<6>();
    lin.g.segment<6>(24) += g_walk.tail<6>();
    lin.cost += r_walk.squaredNorm();

    Vector15d e;
    Matrix15d J_prior;
    PriorResidual(s.i, prior_state_, &e, &J_prior);
    const Matrix15d A_J = prior_information_ * J_prior;
    lin.H.topLeftCorner<15, 15>().noalias() += J_prior.transpose() * A_J;
    lin.g.head<15>().noalias() += J_prior.transpose() * (prior_information_ * e);
    lin.cost += e.dot(prior_information_ * e);
    return lin;
  }

  PairState Retract(const PairState& s, const Vector30d& dx) const {
    return PairState{s.i.Plus(dx.head<15>()), s.j.Plus(dx.tail<15>())};
  }

  void Chi2(const PairState& s, std::vector<double>* chi2) const {
    terms_.visual.Chi2(s.j.pose.data(), chi2);
  }

 private:
  FrameTerms terms_;
  FrameState prior_state_;
  Matrix15d prior_information_;
};

// The 4-round chi-square classification shared by both variants (OptimizePose's scheme):
// Huber in the first kHuberRounds rounds, every observation re-tested after each round. Fills
// the state, the inliers and `converged`; returns the active set of the last round.
template <int N, typename State, typename Problem>
std::vector<bool> RunRounds(const Problem& problem, std::size_t n,
                            const PoseInertialOptions& options, State* state,
                            std::vector<double>* chi2, bool* converged_out) {
  const double delta = std::sqrt(options.chi2_threshold);
  problem.Chi2(*state, chi2);
  std::vector<bool> active(n);
  for (std::size_t k = 0; k < n; ++k) active[k] = std::isfinite((*chi2)[k]);
  bool converged = false;
  std::vector<bool> previous_active;
  bool previous_huber = false;
  for (int round = 0; round < options.rounds; ++round) {
    const bool use_huber = options.use_huber && round < kHuberRounds;
    // The same problem from the point where the last round converged would only confirm it.
    if (converged && use_huber == previous_huber && active == previous_active) break;
    const State before = *state;
    converged = RunLevenbergMarquardtRound<N>(
        [&](const State& s) { return problem.Linearize(s, active, use_huber, delta); },
        [&problem](const State& s, const Eigen::Matrix<double, N, 1>& dx) {
          return problem.Retract(s, dx);
        },
        options.iterations_per_round, state);
    if (!state->AllFinite()) {
      *state = before;
      converged = false;
      break;
    }
    previous_active = active;
    previous_huber = use_huber;
    // Re-test every observation, the excluded ones too (ORB-SLAM re-evaluates them).
    problem.Chi2(*state, chi2);
    for (std::size_t k = 0; k < n; ++k) active[k] = (*chi2)[k] <= options.chi2_threshold;
  }
  *converged_out = converged && state->AllFinite();
  return active;
}

void ClassifyObservations(const std::vector<double>& chi2, const PoseInertialOptions& options,
                          PoseInertialResult* result) {
  result->num_inliers = 0;
  for (std::size_t k = 0; k < chi2.size(); ++k) {
    result->inlier[k] = chi2[k] <= options.chi2_threshold;
    result->num_inliers += result->inlier[k];
  }
}

}  // namespace

PoseInertialResult OptimizePoseInertial(
    const camera::Equirectangular& camera, const core::SE3& T_b_c, const Eigen::Vector3d& g_w,
    const InertialState& reference,
    const std::shared_ptr<const imu::Preintegrated>& reference_to_frame,
    const InertialState& initial, const std::vector<PoseObservation>& observations,
    const PoseInertialOptions& options) {
  assert(reference_to_frame != nullptr);
  const std::size_t n = observations.size();
  PoseInertialResult result;
  result.state = initial;
  result.inlier.assign(n, false);

  const PoseInertialProblem problem(camera, T_b_c, g_w, reference, reference_to_frame, observations,
                                    options);
  FrameState frame(initial);
  std::vector<double> chi2;
  bool converged = false;
  RunRounds<15>(problem, n, options, &frame, &chi2, &converged);
  result.state = frame.ToState();
  ClassifyObservations(chi2, options, &result);
  result.converged = converged;
  if (converged) {
    // The inliers without the robust kernel: the information the next frame starts from.
    result.information = problem.Linearize(frame, result.inlier, false, 0.0).H;
  }
  return result;
}

PoseInertialResult OptimizePoseInertialFromFrame(
    const camera::Equirectangular& camera, const core::SE3& T_b_c, const Eigen::Vector3d& g_w,
    const InertialPrior& previous,
    const std::shared_ptr<const imu::Preintegrated>& previous_to_frame,
    const InertialState& initial, const std::vector<PoseObservation>& observations,
    const PoseInertialOptions& options) {
  assert(previous_to_frame != nullptr);
  const std::size_t n = observations.size();
  PoseInertialResult result;
  result.state = initial;
  result.inlier.assign(n, false);

  const PoseInertialPairProblem problem(camera, T_b_c, g_w, previous, previous_to_frame,
                                        observations, options);
  PairState pair{FrameState(previous.state), FrameState(initial)};
  std::vector<double> chi2;
  bool converged = false;
  RunRounds<30>(problem, n, options, &pair, &chi2, &converged);
  result.state = pair.j.ToState();
  ClassifyObservations(chi2, options, &result);
  result.converged = converged;
  if (converged) {
    // Marginalise the previous frame: the Schur complement H_jj - H_ji H_ii^-1 H_ij
    // (ORB-SLAM3's Marginalize). H_ii is positive definite: it holds the prior.
    const Eigen::Matrix<double, 30, 30> H = problem.Linearize(pair, result.inlier, false, 0.0).H;
    const Matrix15d H_ii = H.topLeftCorner<15, 15>();
    const Eigen::Matrix<double, 15, 15> H_ij = H.topRightCorner<15, 15>();
    const Eigen::LDLT<Matrix15d> ldlt(H_ii);
    Matrix15d info = H.bottomRightCorner<15, 15>() - H_ij.transpose() * ldlt.solve(H_ij);
    result.information = 0.5 * (info + info.transpose());
  }
  return result;
}

}  // namespace panoair::optimize
