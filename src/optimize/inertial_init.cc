#include "optimize/inertial_init.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "imu/inertial_residual.h"
#include "imu/strapdown.h"
#include "map/map.h"

namespace panoair::optimize {
namespace {

using Matrix9d = Eigen::Matrix<double, 9, 9>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

// Square root of the information of a covariance, W^T W = cov^-1, through its eigen
// decomposition so that a (numerically) semi-definite covariance still gives a finite weight:
// eigenvalues below 1e-12 of the largest are clamped there.
template <int N>
Eigen::Matrix<double, N, N> SqrtInformation(const Eigen::Matrix<double, N, N>& covariance) {
  const Eigen::Matrix<double, N, N> symmetric = 0.5 * (covariance + covariance.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> eig(symmetric);
  Eigen::Matrix<double, N, 1> lambda = eig.eigenvalues();
  const double floor = std::max(lambda.maxCoeff() * 1e-12, std::numeric_limits<double>::min());
  for (int k = 0; k < N; ++k) lambda(k) = 1.0 / std::sqrt(std::max(lambda(k), floor));
  return lambda.asDiagonal() * eig.eigenvectors().transpose();
}

// g = R_wg0 Rx(a) Ry(b) (0, 0, -G), the gravity of the angles (a, b) about the chart R_wg0.
template <typename T>
Eigen::Matrix<T, 3, 1> GravityOfAngles(const Eigen::Matrix3d& R_wg0, const T* ab, double G) {
  using std::cos;
  using std::sin;
  const Eigen::Matrix<T, 3, 1> g_g(-G * sin(ab[1]), G * cos(ab[1]) * sin(ab[0]),
                                   -G * cos(ab[1]) * cos(ab[0]));
  return R_wg0.cast<T>() * g_g;
}

core::SO3 RotationOfAngles(const core::SO3& R_wg0, const double ab[2]) {
  return R_wg0 * core::SO3::Exp(Eigen::Vector3d(ab[0], 0, 0)) *
         core::SO3::Exp(Eigen::Vector3d(0, ab[1], 0));
}

// The minimal rotation R with R (0, 0, -1) = direction (ORB-SLAM3 InitializeIMU).
core::SO3 GravityRotation(const Eigen::Vector3d& direction) {
  const Eigen::Vector3d down(0, 0, -1);
  const Eigen::Vector3d d = direction.normalized();
  const Eigen::Vector3d axis = down.cross(d);
  const double sin_angle = axis.norm();
  const double angle = std::atan2(sin_angle, down.dot(d));
  if (sin_angle < 1e-12) {
    // Already along -z, or along +z (then any half turn about a horizontal axis).
    return angle < 1.0 ? core::SO3() : core::SO3::Exp(Eigen::Vector3d(std::numbers::pi, 0, 0));
  }
  return core::SO3::Exp(axis / sin_angle * angle);
}

// The inertial residual of one interval with the poses fixed and the positions scaled
// (ORB-SLAM3 EdgeInertialGS), parameter blocks: u_i (3), u_j (3), b_g (3), b_a (3), gravity
// angles (2), log s (1), and the metric offsets d_i, d_j (3 each) of the two keyframes'
// positions (p_metric = s p + d; held at zero when the positions' noise is not modelled by
// offsets). Automatic differentiation: the problem has a few dozen blocks and is solved once
// every few seconds, so clarity beats the analytic Jacobian here.
class ScaledInertialCost {
 public:
  ScaledInertialCost(const imu::Preintegrated& preintegrated, const core::SE3& T_w_bi,
                     const core::SE3& T_w_bj, const Eigen::Matrix3d& R_wg0, double gravity,
                     const Matrix9d& covariance)
      : dT_(preintegrated.delta_time()),
        R_bi_w_(T_w_bi.so3().Inverse().matrix()),
        dp_w_(T_w_bj.translation() - T_w_bi.translation()),
        R_wg0_(R_wg0),
        gravity_(gravity),
        dV_(preintegrated.delta_velocity()),
        dP_(preintegrated.delta_position()),
        dR_dbg_(preintegrated.dR_dbg()),
        dV_dbg_(preintegrated.dV_dbg()),
        dV_dba_(preintegrated.dV_dba()),
        dP_dbg_(preintegrated.dP_dbg()),
        dP_dba_(preintegrated.dP_dba()),
        bias_lin_(preintegrated.linearization_bias()),
        sqrt_information_(SqrtInformation<9>(covariance)) {
    // dR^T R_i^T R_j at the linearisation bias; the bias correction multiplies it on the left.
    rotation_error0_ =
        (preintegrated.delta_rotation().Inverse() * T_w_bi.so3().Inverse() * T_w_bj.so3()).matrix();
  }

  template <typename T>
  bool operator()(const T* u_i, const T* u_j, const T* b_g, const T* b_a, const T* angles,
                  const T* log_s, const T* d_i, const T* d_j, T* residual) const {
    using Vec3 = Eigen::Matrix<T, 3, 1>;
    using Mat3 = Eigen::Matrix<T, 3, 3>;
    using std::exp;
    const Eigen::Map<const Vec3> ui(u_i), uj(u_j), bg(b_g), ba(b_a), di(d_i), dj(d_j);
    const Vec3 dbg = bg - bias_lin_.gyro.cast<T>();
    const Vec3 dba = ba - bias_lin_.accel.cast<T>();
    const T s = exp(log_s[0]);
    const Vec3 g = GravityOfAngles(R_wg0_, angles, gravity_);

    // r_R = Log(Exp(dR_dbg dbg)^T dR^T R_i^T R_j).
    const Vec3 minus_phi = -(dR_dbg_.cast<T>() * dbg);
    Mat3 correction;  // column-major, as ceres/rotation.h's default
    ceres::AngleAxisToRotationMatrix(minus_phi.data(), correction.data());
    const Mat3 error = correction * rotation_error0_.cast<T>();
    Vec3 r_R;
    ceres::RotationMatrixToAngleAxis(error.data(), r_R.data());

    const T dT(dT_);
    const Mat3 R_bi_w = R_bi_w_.cast<T>();
    const Vec3 r_v = R_bi_w * (s * (uj - ui) - g * dT) -
                     (dV_.cast<T>() + dV_dbg_.cast<T>() * dbg + dV_dba_.cast<T>() * dba);
    const Vec3 r_p = R_bi_w * (s * (dp_w_.cast<T>() - ui * dT) + (dj - di) - T(0.5) * g * dT * dT) -
                     (dP_.cast<T>() + dP_dbg_.cast<T>() * dbg + dP_dba_.cast<T>() * dba);

    Eigen::Matrix<T, 9, 1> r;
    r << r_R, r_v, r_p;
    Eigen::Map<Eigen::Matrix<T, 9, 1>> out(residual);
    out = sqrt_information_.cast<T>() * r;
    return true;
  }

 private:
  double dT_;
  Eigen::Matrix3d R_bi_w_;
  Eigen::Vector3d dp_w_;
  Eigen::Matrix3d R_wg0_;
  double gravity_;
  Eigen::Vector3d dV_, dP_;
  Eigen::Matrix3d dR_dbg_, dV_dbg_, dV_dba_, dP_dbg_, dP_dba_;
  imu::ImuBias bias_lin_;
  Matrix9d sqrt_information_;
  Eigen::Matrix3d rotation_error0_;
};

// d / sigma: the prior on a keyframe's metric position offset (errors in variables: the
// visual position is a measurement of the true one with independent noise sigma per axis).
class OffsetPriorCost final : public ceres::SizedCostFunction<3, 3> {
 public:
  explicit OffsetPriorCost(double sigma) : weight_(1.0 / sigma) {}
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    for (int k = 0; k < 3; ++k) residuals[k] = weight_ * parameters[0][k];
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> J(jacobians[0]);
      J = weight_ * Eigen::Matrix3d::Identity();
    }
    return true;
  }

 private:
  double weight_;
};

// sqrt(information) (b - prior), ORB-SLAM3 EdgePriorGyro / EdgePriorAcc.
class BiasPriorCost final : public ceres::SizedCostFunction<3, 3> {
 public:
  BiasPriorCost(const Eigen::Vector3d& prior, double information)
      : prior_(prior), weight_(std::sqrt(information)) {}
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    for (int k = 0; k < 3; ++k) residuals[k] = weight_ * (parameters[0][k] - prior_(k));
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> J(jacobians[0]);
      J = weight_ * Eigen::Matrix3d::Identity();
    }
    return true;
  }

 private:
  Eigen::Vector3d prior_;
  double weight_;
};

// The covariance of an interval's residual: the preintegration's, plus the visual poses' own
// noise when the options model it, 2 sigma^2 per axis in the rotation rows and, unless the
// solve models the positions' noise by offsets (with_position false), in the position rows
// (both ends of the interval; the correlation between neighbouring intervals through their
// shared keyframe is ignored).
Matrix9d ResidualCovariance(const imu::Preintegrated& preintegrated,
                            const InertialInitOptions& options, bool with_position = true) {
  Matrix9d covariance = preintegrated.covariance();
  const double rotation = options.visual_rotation_sigma_rad;
  const double position = with_position ? options.visual_position_sigma_m : 0.0;
  covariance.block<3, 3>(0, 0) += 2.0 * rotation * rotation * Eigen::Matrix3d::Identity();
  covariance.block<3, 3>(6, 6) += 2.0 * position * position * Eigen::Matrix3d::Identity();
  return covariance;
}

// The keyframes the solver uses: consecutive ones closer than min_interval_s apart are merged
// (their preintegrations joined with MergePrevious, on copies), so that each interval spans at
// least min_interval_s; the last keyframe is always kept. `kept` receives the indices of the
// kept keyframes in the input.
std::vector<InertialInitKeyframe> MergeShortIntervals(
    std::span<const InertialInitKeyframe> keyframes, double min_interval_s,
    std::vector<std::size_t>* kept) {
  kept->clear();
  const std::size_t n = keyframes.size();
  if (n == 0) return {};
  std::vector<std::size_t> index = {0};
  double since = 0.0;
  for (std::size_t k = 1; k < n; ++k) {
    since += keyframes[k].from_previous->delta_time();
    if (since >= min_interval_s - 1e-9 || k + 1 == n) {
      index.push_back(k);
      since = 0.0;
    }
  }
  // A short last interval joins the one before it.
  if (index.size() > 2) {
    double last = 0.0;
    for (std::size_t k = index[index.size() - 2] + 1; k <= index.back(); ++k) {
      last += keyframes[k].from_previous->delta_time();
    }
    if (last < min_interval_s - 1e-9) index.erase(index.end() - 2);
  }
  std::vector<InertialInitKeyframe> out;
  out.reserve(index.size());
  for (std::size_t m = 0; m < index.size(); ++m) {
    InertialInitKeyframe kf = keyframes[index[m]];
    if (m > 0 && index[m] - index[m - 1] > 1) {
      auto merged = std::make_shared<imu::Preintegrated>(*keyframes[index[m]].from_previous);
      for (std::size_t d = index[m] - 1; d > index[m - 1]; --d) {
        merged->MergePrevious(*keyframes[d].from_previous);
      }
      kf.from_previous = std::move(merged);
    }
    out.push_back(std::move(kf));
  }
  *kept = std::move(index);
  return out;
}

// Velocities of every input keyframe (metric, in N) from those of the kept ones: each merged
// keyframe's is propagated from the previous keyframe with the IMU, v_j = v_i + g dT + R_i dV.
std::vector<Eigen::Vector3d> ExpandVelocities(std::span<const InertialInitKeyframe> keyframes,
                                              const std::vector<std::size_t>& kept,
                                              const std::vector<Eigen::Vector3d>& kept_velocities,
                                              const InertialInitResult& result, double gravity) {
  std::vector<Eigen::Vector3d> v(keyframes.size(), Eigen::Vector3d::Zero());
  const core::SO3 R_gw = result.R_wg.Inverse();
  const Eigen::Vector3d g_n(0, 0, -gravity);
  for (std::size_t m = 0; m < kept.size(); ++m) {
    v[kept[m]] = kept_velocities[m];
    if (m + 1 == kept.size()) break;
    for (std::size_t k = kept[m] + 1; k < kept[m + 1]; ++k) {
      const imu::Preintegrated& pre = *keyframes[k].from_previous;
      v[k] = v[k - 1] + g_n * pre.delta_time() +
             R_gw * (keyframes[k - 1].T_w_b.so3() * pre.GetDeltaVelocity(result.bias));
    }
  }
  return v;
}

// The unknowns of the problem, in the chart the solver works in.
struct State {
  double log_s = 0.0;
  double angles[2] = {0.0, 0.0};
  core::SO3 R_wg0;
  Eigen::Vector3d b_g = Eigen::Vector3d::Zero();
  Eigen::Vector3d b_a = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> u;  // velocities up to scale, in V
  std::vector<Eigen::Vector3d> d;  // metric position offsets (see ScaledInertialCost)
};

void CheckInput(std::span<const InertialInitKeyframe> keyframes) {
  for (std::size_t i = 1; i < keyframes.size(); ++i) {
    if (keyframes[i].from_previous == nullptr) {
      throw std::invalid_argument("inertial init: keyframe " + std::to_string(i) +
                                  " has no preintegration from the previous one");
    }
    if (!(keyframes[i].from_previous->delta_time() > 0.0)) {
      throw std::invalid_argument("inertial init: keyframe " + std::to_string(i) +
                                  " has an empty preintegration");
    }
  }
}

// Standard deviation of R_i dV_ij / dT_ij over the intervals (see the options).
double AccelerationExcitation(std::span<const InertialInitKeyframe> keyframes,
                              const imu::ImuBias& bias) {
  const std::size_t n = keyframes.size();
  if (n < 3) return 0.0;
  std::vector<Eigen::Vector3d> a;
  a.reserve(n - 1);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t j = 1; j < n; ++j) {
    const imu::Preintegrated& pre = *keyframes[j].from_previous;
    a.push_back(keyframes[j - 1].T_w_b.so3() * pre.GetDeltaVelocity(bias) / pre.delta_time());
    mean += a.back();
  }
  mean /= static_cast<double>(a.size());
  double sum = 0.0;
  for (const Eigen::Vector3d& x : a) sum += (x - mean).squaredNorm();
  return std::sqrt(sum / static_cast<double>(a.size()));
}

// Gyro bias from the rotation residuals alone, Gauss-Newton from `bias` (VINS-Mono
// solveGyroscopeBias, here with the first-order bias model of the preintegration and the
// rotation block of the residual covariance as weight). The gyro prior keeps a degenerate window
// (no rotation) finite.
Eigen::Vector3d EstimateGyroBias(std::span<const InertialInitKeyframe> keyframes,
                                 const imu::ImuBias& bias, const InertialInitOptions& options) {
  imu::ImuBias b = bias;
  for (int iteration = 0; iteration < 5; ++iteration) {
    Eigen::Matrix3d H = options.prior_gyro_bias_information * Eigen::Matrix3d::Identity();
    Eigen::Vector3d rhs = -options.prior_gyro_bias_information * (b.gyro - options.bias_prior.gyro);
    for (std::size_t j = 1; j < keyframes.size(); ++j) {
      const imu::Preintegrated& pre = *keyframes[j].from_previous;
      imu::NavState si, sj;
      si.R_w_b = keyframes[j - 1].T_w_b.so3();
      sj.R_w_b = keyframes[j].T_w_b.so3();
      imu::InertialJacobians J;
      const imu::Vector9d r = imu::InertialResidual(pre, si, sj, b, Eigen::Vector3d::Zero(), &J);
      const Eigen::Matrix3d W =
          SqrtInformation<3>(ResidualCovariance(pre, options).block<3, 3>(0, 0));
      const Eigen::Matrix3d A = W * J.d_bg_i.block<3, 3>(0, 0);
      const Eigen::Vector3d e = W * r.head<3>();
      H += A.transpose() * A;
      rhs -= A.transpose() * e;
    }
    const Eigen::Vector3d step = H.ldlt().solve(rhs);
    if (!step.allFinite()) break;
    b.gyro += step;
    if (step.norm() < 1e-10) break;
  }
  return b.gyro;
}

// The closed-form starting point (see InitializeInertial). Returns false when the linear
// system gives no positive finite scale.
bool LinearGuess(std::span<const InertialInitKeyframe> keyframes, const imu::ImuBias& bias,
                 const InertialInitOptions& options, State* state, double* linear_scale,
                 double* linear_gravity_norm) {
  const int n = static_cast<int>(keyframes.size());
  const int dim = 3 * n + 4;  // metric velocities, g, s
  const int rows = 6 * (n - 1);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(rows, dim);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(rows);
  for (int j = 1; j < n; ++j) {
    const int i = j - 1;
    const imu::Preintegrated& pre = *keyframes[j].from_previous;
    const double dT = pre.delta_time();
    const Eigen::Matrix3d R_bi_w = keyframes[i].T_w_b.so3().Inverse().matrix();
    const Eigen::Vector3d dp = keyframes[j].T_w_b.translation() - keyframes[i].T_w_b.translation();
    // R_i^T (v_j - v_i - g dT) = dV,  R_i^T (s dp - v_i dT - 1/2 g dT^2) = dP.
    Eigen::Matrix<double, 6, Eigen::Dynamic> block = Eigen::MatrixXd::Zero(6, dim);
    block.block<3, 3>(0, 3 * i) = -R_bi_w;
    block.block<3, 3>(0, 3 * j) = R_bi_w;
    block.block<3, 3>(0, 3 * n) = -R_bi_w * dT;
    block.block<3, 3>(3, 3 * i) = -R_bi_w * dT;
    block.block<3, 3>(3, 3 * n) = -0.5 * R_bi_w * dT * dT;
    block.block<3, 1>(3, 3 * n + 3) = R_bi_w * dp;
    Eigen::Matrix<double, 6, 1> rhs;
    rhs << pre.GetDeltaVelocity(bias), pre.GetDeltaPosition(bias);
    const Matrix6d W = SqrtInformation<6>(ResidualCovariance(pre, options).block<6, 6>(3, 3));
    A.middleRows(6 * i, 6) = W * block;
    b.segment<6>(6 * i) = W * rhs;
  }
  // Column equilibration: velocities, gravity and scale differ by orders of magnitude.
  Eigen::VectorXd column_scale(dim);
  for (int c = 0; c < dim; ++c) {
    const double norm = A.col(c).norm();
    column_scale(c) = norm > 0.0 ? 1.0 / norm : 1.0;
  }
  const Eigen::VectorXd y = (A * column_scale.asDiagonal()).colPivHouseholderQr().solve(b);
  const Eigen::VectorXd x = column_scale.asDiagonal() * y;
  const double s = x(3 * n + 3);
  const Eigen::Vector3d g = x.segment<3>(3 * n);
  *linear_scale = s;
  *linear_gravity_norm = g.norm();
  // A (near-)singular system, as at constant velocity, gives a scale of any size: outside the
  // options' range the solver starts from ORB-SLAM3's guess instead.
  if (!std::isfinite(s) || !(s >= options.min_scale && s <= options.max_scale) || !g.allFinite() ||
      g.norm() < 1e-6) {
    return false;
  }
  state->log_s = std::log(s);
  state->R_wg0 = GravityRotation(g);
  state->u.resize(n);
  for (int i = 0; i < n; ++i) state->u[i] = x.segment<3>(3 * i) / s;
  return true;
}

// ORB-SLAM3's guess (LocalMapping::InitializeIMU): gravity along -sum R_i dV_ij (which is
// g T - (v_n - v_0)), velocities from position differences, s = 1.
void OrbSlam3Guess(std::span<const InertialInitKeyframe> keyframes, const imu::ImuBias& bias,
                   State* state) {
  const std::size_t n = keyframes.size();
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();
  state->u.assign(n, Eigen::Vector3d::Zero());
  for (std::size_t j = 1; j < n; ++j) {
    const imu::Preintegrated& pre = *keyframes[j].from_previous;
    direction -= keyframes[j - 1].T_w_b.so3() * pre.GetDeltaVelocity(bias);
    const Eigen::Vector3d v =
        (keyframes[j].T_w_b.translation() - keyframes[j - 1].T_w_b.translation()) /
        pre.delta_time();
    state->u[j] = v;
    if (j == 1) state->u[0] = v;
  }
  state->R_wg0 = GravityRotation(direction);
  state->log_s = 0.0;
}

// Marginal standard deviations of log s and of the two gravity angles at the solution, from
// the Gauss-Newton Hessian J^T J (pseudo-inverse of the Jacobi-scaled Hessian with eigenvalues
// floored at 1e-14 of the largest, so an unobservable direction gives a huge figure instead of
// a division by zero).
void Uncertainty(ceres::Problem* problem, const std::vector<double*>& blocks, double* scale_sigma,
                 double* gravity_sigma) {
  ceres::Problem::EvaluateOptions evaluate;
  evaluate.parameter_blocks = blocks;
  evaluate.num_threads = 1;
  ceres::CRSMatrix crs;
  problem->Evaluate(evaluate, nullptr, nullptr, nullptr, &crs);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r) {
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) J(r, crs.cols[k]) = crs.values[k];
  }
  // Jacobi scaling first, so that the floor is relative to a well-scaled problem: the blocks
  // differ by orders of magnitude (and with the scale, as s^2).
  Eigen::VectorXd column_scale(J.cols());
  for (int c = 0; c < J.cols(); ++c) {
    const double norm = J.col(c).norm();
    column_scale(c) = norm > 0.0 ? 1.0 / norm : 1.0;
  }
  const Eigen::MatrixXd Js = J * column_scale.asDiagonal();
  const Eigen::MatrixXd H = Js.transpose() * Js;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(H);
  const Eigen::VectorXd& lambda = eig.eigenvalues();
  const double floor = std::max(lambda.maxCoeff() * 1e-14, std::numeric_limits<double>::min());
  // Columns 0: log s, 1-2: gravity angles (the order of `blocks`).
  double variance[3] = {0.0, 0.0, 0.0};
  for (int k = 0; k < lambda.size(); ++k) {
    const double inv = 1.0 / std::max(lambda(k), floor);
    for (int c = 0; c < 3; ++c) {
      const double u = eig.eigenvectors()(c, k) * column_scale(c);
      variance[c] += u * u * inv;
    }
  }
  *scale_sigma = std::sqrt(variance[0]);
  *gravity_sigma = std::sqrt(std::max(variance[1], variance[2]));
}

InertialInitResult Solve(std::span<const InertialInitKeyframe> keyframes, State state,
                         const InertialInitOptions& options, InertialInitResult result) {
  const auto start = std::chrono::steady_clock::now();
  const std::size_t n = keyframes.size();
  const Eigen::Matrix3d R_wg0 = state.R_wg0.matrix();

  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  problem_options.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  // The visual positions' noise: offsets with a prior where modelled so, else (or when it is
  // zero) an added covariance in each interval.
  const bool offsets = options.model_position_offsets && options.visual_position_sigma_m > 0.0;
  state.d.assign(n, Eigen::Vector3d::Zero());
  std::vector<double*> blocks = {&state.log_s, state.angles, state.b_g.data(), state.b_a.data()};
  for (std::size_t i = 0; i < n; ++i) blocks.push_back(state.u[i].data());
  if (offsets) {
    for (std::size_t i = 0; i < n; ++i) blocks.push_back(state.d[i].data());
  }
  for (double* block : blocks) {
    const int size = block == &state.log_s ? 1 : (block == state.angles ? 2 : 3);
    problem.AddParameterBlock(block, size);
  }
  for (std::size_t j = 1; j < n; ++j) {
    auto* cost = new ceres::AutoDiffCostFunction<ScaledInertialCost, 9, 3, 3, 3, 3, 2, 1, 3, 3>(
        new ScaledInertialCost(
            *keyframes[j].from_previous, keyframes[j - 1].T_w_b, keyframes[j].T_w_b, R_wg0,
            options.gravity_magnitude,
            ResidualCovariance(*keyframes[j].from_previous, options, /*with_position=*/!offsets)));
    problem.AddResidualBlock(cost, nullptr, state.u[j - 1].data(), state.u[j].data(),
                             state.b_g.data(), state.b_a.data(), state.angles, &state.log_s,
                             state.d[j - 1].data(), state.d[j].data());
  }
  int num_residuals = 9 * static_cast<int>(n - 1);
  if (offsets) {
    for (std::size_t i = 0; i < n; ++i) {
      problem.AddResidualBlock(new OffsetPriorCost(options.visual_position_sigma_m), nullptr,
                               state.d[i].data());
    }
    num_residuals += 3 * static_cast<int>(n);
  } else {
    for (std::size_t i = 0; i < n; ++i) problem.SetParameterBlockConstant(state.d[i].data());
  }
  if (options.prior_gyro_bias_information > 0.0) {
    problem.AddResidualBlock(
        new BiasPriorCost(options.bias_prior.gyro, options.prior_gyro_bias_information), nullptr,
        state.b_g.data());
    num_residuals += 3;
  }
  if (options.prior_accel_bias_information > 0.0) {
    problem.AddResidualBlock(
        new BiasPriorCost(options.bias_prior.accel, options.prior_accel_bias_information), nullptr,
        state.b_a.data());
    num_residuals += 3;
  }

  ceres::Solver::Options solver_options;
  // Sparse: with offsets the unknowns are 6 per keyframe, and a refinement of a 75 s map solves
  // over a few hundred keyframes (each residual touches two keyframes and the shared blocks).
  solver_options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  // Dogleg: from the linear guess, which sits at a fraction of the optimum's scale (its
  // positions' noise attenuates it), Levenberg-Marquardt climbed log s about 1.5 % per
  // iteration and often ran out of its 200 (seq04, seq11); dogleg reaches the same optima
  // 2-15x faster (docs/BENCHMARKS.md, session 22).
  solver_options.trust_region_strategy_type = ceres::DOGLEG;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.num_threads = 1;
  solver_options.function_tolerance = 1e-12;
  solver_options.parameter_tolerance = 1e-12;
  solver_options.gradient_tolerance = 1e-14;
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);

  const int num_unknowns = (offsets ? 6 : 3) * static_cast<int>(n) + 9;
  result.initial_cost = summary.initial_cost;
  result.final_cost = summary.final_cost;
  result.normalized_cost = num_residuals > num_unknowns
                               ? 2.0 * summary.final_cost / (num_residuals - num_unknowns)
                               : 0.0;
  result.iterations = static_cast<int>(summary.iterations.size());
  result.scale = std::exp(state.log_s);
  result.R_wg = RotationOfAngles(state.R_wg0, state.angles);
  result.bias.gyro = state.b_g;
  result.bias.accel = state.b_a;
  const core::SO3 R_gw = result.R_wg.Inverse();
  result.velocities.resize(n);
  for (std::size_t i = 0; i < n; ++i) result.velocities[i] = result.scale * (R_gw * state.u[i]);
  Uncertainty(&problem, blocks, &result.scale_sigma, &result.gravity_sigma_rad);
  result.solve_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  result.success = false;
  if (summary.termination_type != ceres::CONVERGENCE) {
    result.status = InertialInitStatus::kNoConvergence;
  } else if (!std::isfinite(result.scale) || result.scale < options.min_scale ||
             result.scale > options.max_scale) {
    result.status = InertialInitStatus::kBadScale;
  } else if (!(result.scale_sigma <= options.max_scale_sigma) ||
             !(result.gravity_sigma_rad <= options.max_gravity_sigma_rad)) {
    result.status = InertialInitStatus::kPoorlyConditioned;
  } else {
    result.status = InertialInitStatus::kSuccess;
    result.success = true;
  }
  return result;
}

// The gates on the input window; returns false (and sets the status) when one fails.
bool PassesCountAndDuration(std::span<const InertialInitKeyframe> keyframes,
                            const InertialInitOptions& options, bool check_duration,
                            InertialInitResult* result) {
  if (static_cast<int>(keyframes.size()) < std::max(options.min_keyframes, 3)) {
    result->status = InertialInitStatus::kTooFewKeyframes;
    return false;
  }
  double duration = 0.0;
  for (std::size_t j = 1; j < keyframes.size(); ++j) {
    duration += keyframes[j].from_previous->delta_time();
  }
  if (check_duration && duration < options.min_duration_s) {
    result->status = InertialInitStatus::kTooShort;
    return false;
  }
  return true;
}

}  // namespace

void InertialInitOptions::Check() const {
  auto require = [](bool ok, const char* field) {
    if (!ok) throw std::invalid_argument(std::string("InertialInitOptions: bad ") + field);
  };
  require(gravity_magnitude > 0.0, "gravity_magnitude");
  require(prior_gyro_bias_information >= 0.0, "prior_gyro_bias_information");
  require(prior_accel_bias_information >= 0.0, "prior_accel_bias_information");
  require(min_keyframes >= 3, "min_keyframes");
  require(min_duration_s >= 0.0, "min_duration_s");
  require(min_acceleration_excitation >= 0.0, "min_acceleration_excitation");
  require(max_scale_sigma > 0.0, "max_scale_sigma");
  require(max_gravity_sigma_rad > 0.0, "max_gravity_sigma_rad");
  require(min_scale > 0.0 && max_scale > min_scale, "min_scale / max_scale");
  require(max_iterations > 0, "max_iterations");
  require(min_interval_s >= 0.0, "min_interval_s");
  require(visual_position_sigma_m >= 0.0, "visual_position_sigma_m");
  require(visual_rotation_sigma_rad >= 0.0, "visual_rotation_sigma_rad");
}

const char* ToString(InertialInitStatus status) {
  switch (status) {
    case InertialInitStatus::kSuccess:
      return "success";
    case InertialInitStatus::kTooFewKeyframes:
      return "too few keyframes";
    case InertialInitStatus::kTooShort:
      return "window too short";
    case InertialInitStatus::kInsufficientExcitation:
      return "insufficient acceleration excitation";
    case InertialInitStatus::kNoConvergence:
      return "solver did not converge";
    case InertialInitStatus::kBadScale:
      return "scale out of range";
    case InertialInitStatus::kPoorlyConditioned:
      return "scale or gravity poorly conditioned";
  }
  return "unknown";
}

namespace {

// The two entry points after their starting points differ: gates, merging, solve, velocities
// of every input keyframe. `start` fills the state (and the linear-guess diagnostics) from the
// merged keyframes and the bias; returns the bias it starts from.
template <typename StartFn>
InertialInitResult Run(std::span<const InertialInitKeyframe> keyframes, const imu::ImuBias& bias,
                       const InertialInitOptions& options, bool check_duration, StartFn start) {
  options.Check();
  CheckInput(keyframes);
  InertialInitResult result;
  if (!PassesCountAndDuration(keyframes, options, check_duration, &result)) return result;
  std::vector<std::size_t> kept;
  const std::vector<InertialInitKeyframe> merged =
      MergeShortIntervals(keyframes, options.min_interval_s, &kept);
  result.acceleration_excitation = AccelerationExcitation(merged, bias);
  if (merged.size() < 3 || result.acceleration_excitation < options.min_acceleration_excitation) {
    result.status = InertialInitStatus::kInsufficientExcitation;
    return result;
  }
  State state;
  start(std::span<const InertialInitKeyframe>(merged), &state, &result);
  result = Solve(merged, std::move(state), options, std::move(result));
  result.velocities =
      ExpandVelocities(keyframes, kept, result.velocities, result, options.gravity_magnitude);
  return result;
}

}  // namespace

InertialInitResult InitializeInertial(std::span<const InertialInitKeyframe> keyframes,
                                      const InertialInitOptions& options) {
  // The preintegrations' own linearisation bias is the starting bias (zero in a fresh map).
  imu::ImuBias bias = options.bias_prior;
  if (keyframes.size() > 1 && keyframes[1].from_previous != nullptr) {
    bias = keyframes[1].from_previous->linearization_bias();
  }
  return Run(
      keyframes, bias, options, /*check_duration=*/true,
      [&](std::span<const InertialInitKeyframe> merged, State* state, InertialInitResult* result) {
        imu::ImuBias start = bias;
        start.gyro = EstimateGyroBias(merged, bias, options);
        start.accel = options.bias_prior.accel;
        state->b_g = start.gyro;
        state->b_a = start.accel;
        if (!LinearGuess(merged, start, options, state, &result->linear_scale,
                         &result->linear_gravity_norm)) {
          OrbSlam3Guess(merged, start, state);
        }
      });
}

InertialInitResult RefineInertial(std::span<const InertialInitKeyframe> keyframes,
                                  const imu::ImuBias& bias, const InertialInitOptions& options) {
  return Run(
      keyframes, bias, options, /*check_duration=*/false,
      [&](std::span<const InertialInitKeyframe> merged, State* state, InertialInitResult* result) {
        state->b_g = bias.gyro;
        state->b_a = bias.accel;
        state->u.clear();
        for (const InertialInitKeyframe& kf : merged) state->u.push_back(kf.v_w);
        result->linear_scale = 1.0;
        result->linear_gravity_norm = options.gravity_magnitude;
      });
}

std::vector<map::KeyframeId> InertialChain(const map::Map& map) {
  std::vector<map::KeyframeId> chain;
  // The chain starts at the keyframe with inertial state and no previous keyframe.
  map::KeyframeId id = map::kNoId;
  for (const auto& [kf_id, kf] : map.keyframes()) {
    if (kf->inertial && map.keyframe(kf->inertial->previous) == nullptr) {
      id = kf_id;
      break;
    }
  }
  while (id != map::kNoId && chain.size() < map.num_keyframes()) {
    const map::Keyframe* kf = map.keyframe(id);
    if (kf == nullptr || !kf->inertial) break;
    if (!chain.empty() && kf->inertial->from_previous == nullptr) break;
    chain.push_back(id);
    id = kf->inertial->next;
  }
  return chain;
}

std::vector<InertialInitKeyframe> CollectInertialKeyframes(const map::Map& map) {
  std::vector<InertialInitKeyframe> out;
  for (map::KeyframeId id : InertialChain(map)) {
    const map::Keyframe* kf = map.keyframe(id);
    InertialInitKeyframe item;
    item.t_ns = kf->t_ns;
    item.T_w_b = kf->T_w_b;
    item.v_w = kf->inertial->v_w;
    if (!out.empty()) item.from_previous = kf->inertial->from_previous;
    out.push_back(std::move(item));
  }
  return out;
}

}  // namespace panoair::optimize
