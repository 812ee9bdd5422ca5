// Micro-benchmarks of optimize/: pose-only optimisation (tracking) at 300 / 500 / 1000
// observations with 20 % gross outliers, against the same ORB-SLAM scheme run through Ceres;
// local BA of 10 keyframes and 3000 landmarks with DENSE_SCHUR and SPARSE_SCHUR; global BA
// of 40-320 keyframes with both, for the dense / sparse crossover; visual-inertial local BA
// (10 free keyframes + 1 fixed, 3000 landmarks) and visual-inertial pose optimisation.
//
//   build-opt/bin/optimize_bench --benchmark_repetitions=10 --benchmark_report_aggregates_only

#include <benchmark/benchmark.h>
#include <ceres/loss_function.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include <cmath>
#include <random>
#include <vector>

#include "../tests/optimize/ba_test_scene.h"
#include "../tests/optimize/vi_test_scene.h"
#include "camera/equirectangular.h"
#include "optimize/ba_problem.h"
#include "optimize/local_ba.h"
#include "optimize/pose_inertial.h"
#include "optimize/pose_manifold.h"
#include "optimize/pose_only.h"
#include "optimize/reprojection_cost.h"
#include "optimize/vi_local_ba.h"

namespace {

namespace optimize = panoair::optimize;
namespace core = panoair::core;
namespace map = panoair::map;
using optimize::testing::RandomUnit;
using optimize::testing::TestMount;
using panoair::camera::Equirectangular;
using panoair::camera::ResidualKind;

const Equirectangular kCamera(1280, 640);

struct PoseScene {
  core::SE3 T_w_b_start;
  std::vector<optimize::PoseObservation> observations;
};

// Landmarks 2-20 m away all around the frame, 0.5 px noise, `outliers` of them mismatched
// anywhere in the image; the start is 0.1 m / 1 deg off, what a motion model gives.
PoseScene MakePoseScene(int n, double outliers) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.5);
  const core::SE3 T_b_c = TestMount();
  const core::SE3 T_w_b(core::SO3::Exp(Eigen::Vector3d(0.3, -1.0, 2.0)), Eigen::Vector3d(1, 2, 3));
  PoseScene scene;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p_c = (2.0 + 18.0 * unit(rng)) * RandomUnit(rng);
    Eigen::Vector2d uv;
    kCamera.Project(p_c, &uv);
    uv += Eigen::Vector2d(noise(rng), noise(rng));
    if (unit(rng) < outliers) uv = Eigen::Vector2d(unit(rng) * 1280, unit(rng) * 640);
    uv.x() = kCamera.WrapU(uv.x());
    uv.y() = std::clamp(uv.y(), 0.5, 639.5);
    optimize::PoseObservation o;
    o.p_w = T_w_b * T_b_c * p_c;
    o.obs.uv = uv;
    o.obs.bearing_c = kCamera.Unproject(uv);
    o.obs.sigma = kCamera.DistortionWeight(uv.y(), 0, 1.2);
    scene.observations.push_back(o);
  }
  scene.T_w_b_start = core::SE3(T_w_b.so3() * core::SO3::Exp(0.0175 * RandomUnit(rng)),
                                T_w_b.translation() + 0.1 * RandomUnit(rng));
  return scene;
}

void BM_PoseOnly(benchmark::State& state, ResidualKind kind) {
  const PoseScene scene = MakePoseScene(static_cast<int>(state.range(0)), 0.2);
  optimize::PoseOnlyOptions options;
  options.residual = kind;
  int inliers = 0;
  for (auto _ : state) {
    const optimize::PoseOnlyResult r = optimize::OptimizePose(
        kCamera, TestMount(), scene.T_w_b_start, scene.observations, options);
    inliers = r.num_inliers;
    benchmark::DoNotOptimize(r.T_w_b);
  }
  state.counters["inliers"] = inliers;
}
BENCHMARK_CAPTURE(BM_PoseOnly, tangent, ResidualKind::kTangent)
    ->Arg(300)
    ->Arg(500)
    ->Arg(1000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_PoseOnly, pixel, ResidualKind::kPixel)
    ->Arg(300)
    ->Arg(1000)
    ->Unit(benchmark::kMicrosecond);

// The same four rounds of ten iterations, Huber in the first two, chi-square classification
// between rounds, each round a Ceres problem (DENSE_QR on the 6-dof block): the alternative
// OptimizePose was measured against.
core::SE3 OptimizePoseWithCeres(const PoseScene& scene, ResidualKind kind) {
  const core::SE3 T_b_c = TestMount();
  double pose[7];
  optimize::PoseToBlock(scene.T_w_b_start, pose);
  const std::size_t n = scene.observations.size();
  std::vector<bool> active(n, true);
  optimize::PoseManifold manifold;
  ceres::HuberLoss huber(std::sqrt(5.991));
  for (int round = 0; round < 4; ++round) {
    ceres::Problem::Options po;
    po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(po);
    problem.AddParameterBlock(pose, 7, &manifold);
    for (std::size_t i = 0; i < n; ++i) {
      if (!active[i]) continue;
      const optimize::PoseObservation& o = scene.observations[i];
      problem.AddResidualBlock(
          new optimize::PoseOnlyReprojectionCost(&kCamera, T_b_c, o.obs, kind, o.p_w),
          round < 2 ? &huber : nullptr, pose);
    }
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_QR;
    so.max_num_iterations = 10;
    so.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    const core::SE3 T_w_b = optimize::BlockToPose(pose);
    for (std::size_t i = 0; i < n; ++i) {
      const optimize::PoseObservation& o = scene.observations[i];
      const auto chi2 = optimize::ObservationChi2(kCamera, T_w_b, T_b_c, o.obs, kind, o.p_w);
      active[i] = chi2 && *chi2 <= 5.991;
    }
  }
  return optimize::BlockToPose(pose);
}

void BM_PoseOnlyCeres(benchmark::State& state) {
  const PoseScene scene = MakePoseScene(static_cast<int>(state.range(0)), 0.2);
  for (auto _ : state) {
    benchmark::DoNotOptimize(OptimizePoseWithCeres(scene, ResidualKind::kTangent));
  }
}
BENCHMARK(BM_PoseOnlyCeres)->Arg(300)->Arg(500)->Arg(1000)->Unit(benchmark::kMicrosecond);

// 10 keyframes 1 m apart seeing 3000 landmarks within 9 m, poses 5 cm / 0.5 deg and points
// 5 cm off: a local BA of the newest keyframe with all ten in the window (the first fixed).
optimize::testing::Scene MakeBAScene() {
  optimize::testing::SceneOptions options;
  options.visibility_radius = 9.0;
  options.seed = 5;
  optimize::testing::Scene scene =
      optimize::testing::MakeCorridorScene(kCamera, TestMount(), 10, 3000, options);
  std::mt19937_64 rng(6);
  std::vector<map::LandmarkId> ids;
  for (const auto& [id, lm] : scene.map->landmarks()) ids.push_back(id);
  for (const auto& [id, kf] : scene.map->keyframes()) {
    optimize::testing::PerturbKeyframe(*scene.map, id, 0.05, 0.5, rng);
  }
  optimize::testing::PerturbLandmarks(*scene.map, ids, 0.05, rng);
  return scene;
}

// The lock-free solve alone, with the linear solver forced, on a fresh copy of the problem.
void BM_LocalBASolve(benchmark::State& state, ceres::LinearSolverType solver) {
  const optimize::testing::Scene scene = MakeBAScene();
  const map::KeyframeId current = scene.map->last_keyframe();
  const optimize::LocalWindow window = optimize::SelectLocalWindow(*scene.map, current, 10);
  const optimize::BAProblem gathered =
      optimize::GatherBAProblem(*scene.map, window.keyframes, window.landmarks);
  optimize::BAProblemOptions options;
  options.linear_solver = solver;
  optimize::BAStats stats;
  for (auto _ : state) {
    optimize::BAProblem problem = gathered;
    optimize::SolveBAProblem(kCamera, TestMount(), options, &problem, &stats);
    benchmark::DoNotOptimize(problem.poses.data());
  }
  state.counters["keyframes"] = stats.keyframes;
  state.counters["landmarks"] = stats.landmarks;
  state.counters["residuals"] = stats.residuals;
}
BENCHMARK_CAPTURE(BM_LocalBASolve, dense_schur, ceres::DENSE_SCHUR)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LocalBASolve, sparse_schur, ceres::SPARSE_SCHUR)
    ->Unit(benchmark::kMillisecond);

// A corridor of n keyframes (every one free but the first) whose covisibility thins out along
// it, so the reduced camera matrix grows sparse; every keyframe and landmark in the problem.
optimize::BAProblem MakeGlobalBAProblem(int n) {
  optimize::testing::SceneOptions scene_options;
  scene_options.seed = 8;
  optimize::testing::Scene scene =
      optimize::testing::MakeCorridorScene(kCamera, TestMount(), n, 40 * (n + 11), scene_options);
  std::mt19937_64 rng(9);
  for (const auto& [id, kf] : scene.map->keyframes()) {
    if (id != scene.map->first_keyframe()) {
      optimize::testing::PerturbKeyframe(*scene.map, id, 0.02, 0.2, rng);
    }
  }
  std::vector<map::KeyframeId> keyframes;
  for (const auto& [id, kf] : scene.map->keyframes()) keyframes.push_back(id);
  std::vector<map::LandmarkId> landmarks;
  for (const auto& [id, lm] : scene.map->landmarks()) landmarks.push_back(id);
  return optimize::GatherBAProblem(*scene.map, keyframes, landmarks);
}

// Where DENSE_SCHUR stops paying: a global BA over MakeGlobalBAProblem's corridor. Sets
// kDenseSchurMaxPoses in ba_problem_solve.cc.
void BM_GlobalBASolve(benchmark::State& state, ceres::LinearSolverType solver) {
  const int n = static_cast<int>(state.range(0));
  const optimize::BAProblem gathered = MakeGlobalBAProblem(n);
  optimize::BAProblemOptions options;
  options.linear_solver = solver;
  options.max_iterations = 6;
  options.num_threads = static_cast<int>(state.range(1));
  optimize::BAStats stats;
  for (auto _ : state) {
    optimize::BAProblem problem = gathered;
    optimize::SolveBAProblem(kCamera, TestMount(), options, &problem, &stats);
    benchmark::DoNotOptimize(problem.poses.data());
  }
  state.counters["residuals"] = stats.residuals;
}

// Args: keyframes, threads (the refinements' BAs run on every core while tracking waits).
BENCHMARK_CAPTURE(BM_GlobalBASolve, dense_schur, ceres::DENSE_SCHUR)
    ->Args({40, 1})
    ->Args({160, 1})
    ->Args({320, 1})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_GlobalBASolve, sparse_schur, ceres::SPARSE_SCHUR)
    ->Args({40, 1})
    ->Args({160, 1})
    ->Args({160, 2})
    ->Args({320, 1})
    ->Unit(benchmark::kMillisecond);

// The whole call: gather under the shared lock, solve, outlier test and write-back under the
// unique lock (the map is rebuilt outside the timing).
void BM_LocalBundleAdjustment(benchmark::State& state) {
  optimize::BAStats stats;
  for (auto _ : state) {
    state.PauseTiming();
    optimize::testing::Scene scene = MakeBAScene();
    optimize::LocalBAOptions options;
    options.max_local_keyframes = 10;
    state.ResumeTiming();
    stats = optimize::LocalBundleAdjustment(*scene.map, scene.map->last_keyframe(), kCamera,
                                            TestMount(), options);
    state.PauseTiming();
    scene = {};
    state.ResumeTiming();
  }
  state.counters["solve_ms"] = stats.solve_ms;
  state.counters["residuals"] = stats.residuals;
}
BENCHMARK(BM_LocalBundleAdjustment)->Unit(benchmark::kMillisecond);

// The visual-inertial window: 11 keyframes 1 m (0.5 s) apart along ViTrajectory seeing 3000
// landmarks within 9 m, the newest 10 free (pose 5 cm / 0.5 deg, velocity 0.1 m/s, biases and
// points 5 cm off), the oldest fixed before the window.
optimize::testing::ViScene MakeViBAScene() {
  optimize::testing::SceneOptions options;
  options.visibility_radius = 9.0;
  options.seed = 5;
  optimize::testing::ViScene vi =
      optimize::testing::MakeViScene(kCamera, TestMount(), 11, 0.5, 3000, options);
  std::mt19937_64 rng(6);
  std::vector<map::LandmarkId> ids;
  for (const auto& [id, lm] : vi.scene.map->landmarks()) ids.push_back(id);
  for (std::size_t k = 1; k < vi.ids.size(); ++k) {
    optimize::testing::PerturbKeyframe(*vi.scene.map, vi.ids[k], 0.05, 0.5, rng);
    map::KeyframeInertial& inertial = *vi.scene.map->mutable_keyframe(vi.ids[k])->inertial;
    inertial.v_w += 0.1 * RandomUnit(rng);
    inertial.bias.gyro += 0.002 * RandomUnit(rng);
    inertial.bias.accel += 0.05 * RandomUnit(rng);
  }
  optimize::testing::PerturbLandmarks(*vi.scene.map, ids, 0.05, rng);
  return vi;
}

// Times SolveViBAProblem (the lock-free solve) on fresh copies of the problem gathered from
// vi's map around its newest keyframe; returns the last solve's statistics.
optimize::BAStats TimeViBASolve(benchmark::State& state, const optimize::testing::ViScene& vi,
                                const optimize::ViLocalBAOptions& options) {
  const optimize::ViBAProblem gathered =
      optimize::GatherViBAProblem(*vi.scene.map, vi.ids.back(), options);
  optimize::BAStats stats;
  for (auto _ : state) {
    optimize::ViBAProblem problem = gathered;
    optimize::SolveViBAProblem(kCamera, TestMount(), optimize::testing::kGravityW, options,
                               &problem, &stats);
    benchmark::DoNotOptimize(problem.visual.poses.data());
  }
  return stats;
}

// The lock-free solve alone (compare BM_LocalBASolve/dense_schur).
void BM_ViLocalBASolve(benchmark::State& state) {
  const optimize::testing::ViScene vi = MakeViBAScene();
  const optimize::BAStats stats = TimeViBASolve(state, vi, optimize::ViLocalBAOptions{});
  state.counters["keyframes"] = stats.keyframes;
  state.counters["landmarks"] = stats.landmarks;
  state.counters["residuals"] = stats.residuals;
}
BENCHMARK(BM_ViLocalBASolve)->Unit(benchmark::kMillisecond);

// The whole call: gather, solve, outlier test and write-back with the locks.
void BM_ViLocalBundleAdjustment(benchmark::State& state) {
  optimize::BAStats stats;
  for (auto _ : state) {
    state.PauseTiming();
    optimize::testing::ViScene vi = MakeViBAScene();
    state.ResumeTiming();
    stats = optimize::ViLocalBundleAdjustment(*vi.scene.map, vi.ids.back(), kCamera, TestMount(),
                                              optimize::testing::kGravityW, {});
    state.PauseTiming();
    vi = {};
    state.ResumeTiming();
  }
  state.counters["solve_ms"] = stats.solve_ms;
  state.counters["residuals"] = stats.residuals;
}
BENCHMARK(BM_ViLocalBundleAdjustment)->Unit(benchmark::kMillisecond);

// The VI BA over every keyframe at the end of a run (inertial.init.final_ba_iterations): n
// keyframes 0.5 s (1 m) apart along ViTrajectory, each seeing the landmarks within 15 m, so
// that a landmark is seen by ~30 keyframes as in the panoramic flights, where the Schur
// complement's cost grows with the square of that track length. Every keyframe but the first
// perturbed (2 cm, 0.2 deg, 0.05 m/s), gravity estimated. Args: keyframes, threads.
void BM_ViFullBASolve(benchmark::State& state, ceres::LinearSolverType solver) {
  const int n = static_cast<int>(state.range(0));
  optimize::testing::SceneOptions scene_options;
  scene_options.visibility_radius = 15.0;
  scene_options.seed = 11;
  optimize::testing::ViScene vi =
      optimize::testing::MakeViScene(kCamera, TestMount(), n, 0.5, 60 * n, scene_options);
  std::mt19937_64 rng(12);
  for (std::size_t k = 1; k < vi.ids.size(); ++k) {
    optimize::testing::PerturbKeyframe(*vi.scene.map, vi.ids[k], 0.02, 0.2, rng);
    vi.scene.map->mutable_keyframe(vi.ids[k])->inertial->v_w += 0.05 * RandomUnit(rng);
  }
  optimize::ViLocalBAOptions options;
  options.window = n;
  options.max_iterations = 6;
  options.estimate_gravity = true;
  options.linear_solver = solver;
  options.num_threads = static_cast<int>(state.range(1));
  const optimize::BAStats stats = TimeViBASolve(state, vi, options);
  state.counters["landmarks"] = stats.landmarks;
  state.counters["residuals"] = stats.residuals;
  state.counters["final_cost"] = stats.final_cost;
}
BENCHMARK_CAPTURE(BM_ViFullBASolve, sparse_schur, ceres::SPARSE_SCHUR)
    ->Args({100, 1})
    ->Args({300, 1})
    ->Args({300, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_ViFullBASolve, iterative_schur, ceres::ITERATIVE_SCHUR)
    ->Args({100, 1})
    ->Args({300, 1})
    ->Args({300, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Tracking against the last keyframe 50 ms before: n observations of MakePoseScene's kind
// (0.5 px noise, 20 % gross outliers) around the frame's true pose on ViTrajectory, the
// start 0.1 m / 1 deg and 0.2 m/s off (compare BM_PoseOnly/tangent).
void BM_PoseInertial(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const optimize::testing::ViTrajectory trajectory;
  const double t_i = 1.0, t_j = 1.05;
  const auto preintegrated = optimize::testing::Preintegrate(
      trajectory, t_i, t_j, optimize::testing::TrueBias(), optimize::testing::TrueBias());
  optimize::InertialState reference;
  reference.T_w_b = trajectory.T_w_b(t_i);
  reference.v_w = trajectory.v_w(t_i);
  reference.bias = optimize::testing::TrueBias();
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.5);
  const core::SE3 T_w_c = trajectory.T_w_b(t_j) * TestMount();
  std::vector<optimize::PoseObservation> observations;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p_c = (2.0 + 18.0 * unit(rng)) * RandomUnit(rng);
    Eigen::Vector2d uv;
    kCamera.Project(p_c, &uv);
    uv += Eigen::Vector2d(noise(rng), noise(rng));
    if (unit(rng) < 0.2) uv = Eigen::Vector2d(unit(rng) * 1280, unit(rng) * 640);
    uv.x() = kCamera.WrapU(uv.x());
    uv.y() = std::clamp(uv.y(), 0.5, 639.5);
    optimize::PoseObservation o;
    o.p_w = T_w_c * p_c;
    o.obs.uv = uv;
    o.obs.bearing_c = kCamera.Unproject(uv);
    o.obs.sigma = kCamera.DistortionWeight(uv.y(), 0, 1.2);
    observations.push_back(o);
  }
  optimize::InertialState initial = reference;
  initial.T_w_b = core::SE3(trajectory.R_w_b(t_j) * core::SO3::Exp(0.0175 * RandomUnit(rng)),
                            trajectory.p_w(t_j) + 0.1 * RandomUnit(rng));
  initial.v_w = trajectory.v_w(t_j) + 0.2 * RandomUnit(rng);
  optimize::PoseInertialResult result;
  for (auto _ : state) {
    result = optimize::OptimizePoseInertial(kCamera, TestMount(), optimize::testing::kGravityW,
                                            reference, preintegrated, initial, observations, {});
    benchmark::DoNotOptimize(result.state.T_w_b);
  }
  state.counters["inliers"] = result.num_inliers;
}
BENCHMARK(BM_PoseInertial)->Arg(300)->Arg(500)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
