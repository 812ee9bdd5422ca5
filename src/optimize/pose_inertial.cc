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
};

struct Linearization {
  Matrix15d H = Matrix15d::Zero();
  Vector15d g = Vector15d::Zero();
  double cost = 0.0;
};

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
      : visual_(camera, T_b_c, observations, options.residual),
        inertial_(reference_to_frame, g_w),
        bias_walk_(reference_to_frame->bias_walk_covariance()),
        visual_weight_(1.0 / (options.visual_noise_px * options.visual_noise_px)),
        reference_(reference) {}

  Linearization Linearize(const FrameState& s, const std::vector<bool>& active, bool huber,
                          double delta) const {
    Linearization lin;
    const PoseLinearization visual = visual_.Linearize(s.pose.data(), active, huber, delta);
    if (!std::isfinite(visual.cost)) {
      lin.cost = std::numeric_limits<double>::infinity();
      return lin;
    }
    lin.H.topLeftCorner<6, 6>() = visual_weight_ * visual.H;
    lin.g.head<6>() = visual_weight_ * visual.g;
    lin.cost = visual_weight_ * visual.cost;

    Eigen::Matrix<double, 9, 1> r_inertial;
    Eigen::Matrix<double, 9, 7, Eigen::RowMajor> J_pose;
    Eigen::Matrix<double, 9, 3, Eigen::RowMajor> J_v;
    const double* inertial_blocks[6] = {reference_.pose.data(), reference_.v.data(),
                                        reference_.bg.data(),   reference_.ba.data(),
                                        s.pose.data(),          s.v.data()};
    double* inertial_jacobians[6] = {nullptr, nullptr, nullptr, nullptr, J_pose.data(), J_v.data()};
    if (!inertial_.Evaluate(inertial_blocks, r_inertial.data(), inertial_jacobians)) {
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
    bias_walk_.Evaluate(walk_blocks, r_walk.data(), walk_jacobians);
    Eigen::Matrix<double, 6, 6> J_b;  // columns: gyro bias, accel bias
    J_b.leftCols<3>() = J_bg;
    J_b.rightCols<3>() = J_ba;
    lin.H.bottomRightCorner<6, 6>().noalias() += J_b.transpose() * J_b;
    lin.g.tail<6>().noalias() += J_b.transpose() * r_walk;
    lin.cost += r_walk.squaredNorm();
    return lin;
  }

  FrameState Retract(const FrameState& s, const Vector15d& dx) const {
    FrameState out = s;
    manifold_.Plus(s.pose.data(), dx.data(), out.pose.data());
    out.v += dx.segment<3>(6);
    out.bg += dx.segment<3>(9);
    out.ba += dx.segment<3>(12);
    return out;
  }

  void Chi2(const FrameState& s, std::vector<double>* chi2) const {
    visual_.Chi2(s.pose.data(), chi2);
  }

 private:
  PoseVisualProblem visual_;
  InertialCost inertial_;
  BiasWalkCost bias_walk_;
  double visual_weight_;
  FrameState reference_;
  PoseManifold manifold_;
};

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
  const double delta = std::sqrt(options.chi2_threshold);
  FrameState frame(initial);
  // The first round takes every observation with a defined residual (Huber bounds the gross
  // ones); later rounds the inliers of the previous round.
  std::vector<double> chi2;
  problem.Chi2(frame, &chi2);
  std::vector<bool> active(n);
  for (std::size_t k = 0; k < n; ++k) active[k] = std::isfinite(chi2[k]);
  bool converged = false;
  std::vector<bool> previous_active;
  bool previous_huber = false;
  for (int round = 0; round < options.rounds; ++round) {
    const bool use_huber = options.use_huber && round < kHuberRounds;
    // The same problem from the point where the last round converged would only confirm it.
    if (converged && use_huber == previous_huber && active == previous_active) break;
    const FrameState before = frame;
    converged = RunLevenbergMarquardtRound<15>(
        [&](const FrameState& state) { return problem.Linearize(state, active, use_huber, delta); },
        [&problem](const FrameState& state, const Vector15d& dx) {
          return problem.Retract(state, dx);
        },
        options.iterations_per_round, &frame);
    if (!frame.AllFinite()) {
      frame = before;
      converged = false;
      break;
    }
    previous_active = active;
    previous_huber = use_huber;
    // Re-test every observation, the excluded ones too (ORB-SLAM re-evaluates them).
    problem.Chi2(frame, &chi2);
    for (std::size_t k = 0; k < n; ++k) active[k] = chi2[k] <= options.chi2_threshold;
  }
  result.state = frame.ToState();
  result.num_inliers = 0;
  for (std::size_t k = 0; k < n; ++k) {
    result.inlier[k] = chi2[k] <= options.chi2_threshold;
    result.num_inliers += result.inlier[k];
  }
  result.converged = converged && frame.AllFinite();
  return result;
}

}  // namespace panoair::optimize
