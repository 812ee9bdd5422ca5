#include "optimize/vi_local_ba.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <set>

#include "optimize/pose_manifold.h"
#include "vi_test_scene.h"

namespace panoair::optimize {
namespace {

using namespace panoair::optimize::testing;

constexpr int kKeyframes = 14;
constexpr double kKeyframePeriod = 0.5;  // s: 1 m apart at 2 m/s

struct StateErrors {
  double position_m = 0.0;  // means over the given keyframes
  double rotation_deg = 0.0;
  double velocity_mps = 0.0;
  double gyro_bias = 0.0;   // rad/s
  double accel_bias = 0.0;  // m/s^2
  double point_m = 0.0;     // mean over the given landmarks
};

StateErrors ErrorsOf(const ViScene& vi, const std::vector<map::KeyframeId>& keyframes,
                     const std::vector<map::LandmarkId>& landmarks) {
  StateErrors e;
  const map::Map& map = *vi.scene.map;
  const double n = static_cast<double>(keyframes.size());
  for (map::KeyframeId id : keyframes) {
    const map::Keyframe* kf = map.keyframe(id);
    e.position_m += TranslationError(kf->T_w_b, vi.scene.T_w_b_true.at(id)) / n;
    e.rotation_deg += RotationErrorDeg(kf->T_w_b, vi.scene.T_w_b_true.at(id)) / n;
    e.velocity_mps += (kf->inertial->v_w - vi.v_w_true.at(id)).norm() / n;
    e.gyro_bias += (kf->inertial->bias.gyro - vi.bias_true.gyro).norm() / n;
    e.accel_bias += (kf->inertial->bias.accel - vi.bias_true.accel).norm() / n;
  }
  int m = 0;
  for (map::LandmarkId id : landmarks) {
    if (const map::Landmark* lm = map.landmark(id)) {
      e.point_m += (lm->p_w - vi.scene.p_w_true.at(id)).norm();
      ++m;
    }
  }
  e.point_m /= std::max(m, 1);
  return e;
}

void Record(const char* prefix, const StateErrors& e) {
  const std::string p(prefix);
  ::testing::Test::RecordProperty(p + "_position_m", std::to_string(e.position_m));
  ::testing::Test::RecordProperty(p + "_rotation_deg", std::to_string(e.rotation_deg));
  ::testing::Test::RecordProperty(p + "_velocity_mps", std::to_string(e.velocity_mps));
  ::testing::Test::RecordProperty(p + "_gyro_bias", std::to_string(e.gyro_bias));
  ::testing::Test::RecordProperty(p + "_accel_bias", std::to_string(e.accel_bias));
  ::testing::Test::RecordProperty(p + "_point_m", std::to_string(e.point_m));
}

// Perturbs the pose, velocity and biases of `keyframes` and the landmarks they see.
std::vector<map::LandmarkId> Perturb(ViScene& vi, const std::vector<map::KeyframeId>& keyframes,
                                     std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  map::Map& map = *vi.scene.map;
  std::set<map::LandmarkId> seen;
  for (map::KeyframeId id : keyframes) {
    PerturbKeyframe(map, id, 0.15, 1.5, rng);
    map::KeyframeInertial& inertial = *map.mutable_keyframe(id)->inertial;
    inertial.v_w += 0.2 * Eigen::Vector3d(n(rng), n(rng), n(rng));
    inertial.bias.gyro += 0.003 * Eigen::Vector3d(n(rng), n(rng), n(rng));
    inertial.bias.accel += 0.05 * Eigen::Vector3d(n(rng), n(rng), n(rng));
    for (map::LandmarkId lm : map.LandmarksOf(id)) seen.insert(lm);
  }
  const std::vector<map::LandmarkId> landmarks(seen.begin(), seen.end());
  PerturbLandmarks(map, landmarks, 0.1, rng);
  return landmarks;
}

struct Snapshot {
  std::vector<double> values;  // every keyframe's pose, velocity and biases, then every point
};

Snapshot Take(const map::Map& map) {
  Snapshot s;
  for (const auto& [id, kf] : map.keyframes()) {
    double block[7];
    PoseToBlock(kf->T_w_b, block);
    s.values.insert(s.values.end(), block, block + 7);
    for (const Eigen::Vector3d* v :
         {&kf->inertial->v_w, &kf->inertial->bias.gyro, &kf->inertial->bias.accel}) {
      s.values.insert(s.values.end(), v->data(), v->data() + 3);
    }
  }
  for (const auto& [id, lm] : map.landmarks()) {
    s.values.insert(s.values.end(), lm->p_w.data(), lm->p_w.data() + 3);
  }
  return s;
}

bool BitIdentical(const Snapshot& a, const Snapshot& b) {
  return a.values.size() == b.values.size() &&
         std::memcmp(a.values.data(), b.values.data(), a.values.size() * sizeof(double)) == 0;
}

class ViLocalBATest : public ::testing::Test {
 protected:
  const camera::Equirectangular camera_{1280, 640};
  const core::SE3 T_b_c_ = TestMount();

  ViScene Make(const SceneOptions& options, int keyframes = kKeyframes, int points = 1500) {
    return MakeViScene(camera_, T_b_c_, keyframes, kKeyframePeriod, points, options);
  }
  // The last 10 keyframes: the default window ending at the newest.
  static std::vector<map::KeyframeId> Window(const ViScene& vi) {
    return {vi.ids.end() - 10, vi.ids.end()};
  }
  // The default VI local BA of that window, with the velocity and biases of the keyframe
  // before it held (fix_edge) or free.
  BAStats SolveWindow(ViScene& vi, bool fix_edge) const {
    ViLocalBAOptions options;
    options.fix_edge_state = fix_edge;
    return ViLocalBundleAdjustment(*vi.scene.map, vi.ids.back(), camera_, T_b_c_, kGravityW,
                                   options);
  }
  static void RecordByEdge(bool fix_edge, const StateErrors& before, const StateErrors& after) {
    Record(fix_edge ? "fixed_edge_before" : "free_edge_before", before);
    Record(fix_edge ? "fixed_edge_after" : "free_edge_after", after);
  }
};

TEST_F(ViLocalBATest, GatherTakesTheTimeWindowAndFixesTheKeyframeBefore) {
  ViScene vi = Make({});
  ViLocalBAOptions options;
  options.max_fixed_keyframes = 2;
  const ViBAProblem problem = GatherViBAProblem(*vi.scene.map, vi.ids.back(), options);
  ASSERT_EQ(problem.states.size(), 11u);
  ASSERT_EQ(problem.inertial_edges.size(), 10u);
  // By default only the pose of the keyframe before the window is fixed; fix_edge_state holds
  // its velocity and biases too (ORB-SLAM3).
  EXPECT_FALSE(problem.states[0].fixed);
  options.fix_edge_state = true;
  EXPECT_TRUE(GatherViBAProblem(*vi.scene.map, vi.ids.back(), options).states[0].fixed);
  EXPECT_EQ(problem.visual.poses[problem.states[0].pose].id, vi.ids[kKeyframes - 11]);
  for (std::size_t k = 1; k < problem.states.size(); ++k) {
    EXPECT_FALSE(problem.states[k].fixed);
    EXPECT_EQ(problem.visual.poses[problem.states[k].pose].id, vi.ids[kKeyframes - 11 + k]);
    EXPECT_FALSE(problem.visual.poses[problem.states[k].pose].fixed);
  }
  // Window (10) + the keyframe before + 2 covisible (capped), the older ones first by count.
  EXPECT_EQ(problem.visual.poses.size(), 13u);
  std::set<map::KeyframeId> fixed;
  for (const auto& pose : problem.visual.poses) {
    if (pose.fixed) fixed.insert(pose.id);
  }
  EXPECT_EQ(fixed, (std::set<map::KeyframeId>{vi.ids[1], vi.ids[2], vi.ids[3]}));
}

// edge_bias_prior_s: the free edge state's biases get a prior at their estimate with the
// bias random walk's sigma over that time; it holds them where a window would move them.
TEST_F(ViLocalBATest, EdgeBiasPriorHoldsTheBiasesOfTheKeyframeBeforeTheWindow) {
  SceneOptions scene_options;
  scene_options.noise_px = 0.0;
  ViScene vi = Make(scene_options);
  const map::KeyframeId edge = vi.ids[kKeyframes - 11];
  // The edge keyframe's accelerometer bias off by 0.07 m/s^2: the window's noise-free
  // inertial residuals pull it back to the truth unless a prior holds it.
  const Eigen::Vector3d accel_offset(0.05, -0.03, 0.04);
  vi.scene.map->mutable_keyframe(edge)->inertial->bias.accel += accel_offset;
  const imu::ImuBias held = vi.scene.map->keyframe(edge)->inertial->bias;

  ViLocalBAOptions options;
  options.edge_bias_prior_s = 4.0;
  const ViBAProblem problem = GatherViBAProblem(*vi.scene.map, vi.ids.back(), options);
  ASSERT_FALSE(problem.states.empty());
  EXPECT_FALSE(problem.states[0].fixed);
  const imu::NoiseParams& noise = problem.inertial_edges.front().preintegrated->noise();
  EXPECT_DOUBLE_EQ(problem.edge_bias_prior_sigma_gyro, 2.0 * noise.gyroscope_random_walk);
  EXPECT_DOUBLE_EQ(problem.edge_bias_prior_sigma_accel, 2.0 * noise.accelerometer_random_walk);
  EXPECT_EQ(problem.edge_bias_prior.accel, held.accel);
  EXPECT_EQ(problem.edge_bias_prior.gyro, held.gyro);
  // Off by default, and never on a held edge state.
  EXPECT_EQ(GatherViBAProblem(*vi.scene.map, vi.ids.back(), {}).edge_bias_prior_sigma_accel, 0.0);
  options.fix_edge_state = true;
  EXPECT_EQ(GatherViBAProblem(*vi.scene.map, vi.ids.back(), options).edge_bias_prior_sigma_accel,
            0.0);

  for (const double prior_s : {0.0, 1e-4}) {
    SCOPED_TRACE(prior_s);
    ViScene copy = Make(scene_options);
    copy.scene.map->mutable_keyframe(edge)->inertial->bias.accel += accel_offset;
    ViLocalBAOptions solve_options;
    solve_options.edge_bias_prior_s = prior_s;
    ViLocalBundleAdjustment(*copy.scene.map, copy.ids.back(), camera_, T_b_c_, kGravityW,
                            solve_options);
    const Eigen::Vector3d accel = copy.scene.map->keyframe(edge)->inertial->bias.accel;
    if (prior_s == 0.0) {
      // Free: most of the offset is gone.
      EXPECT_LT((accel - copy.bias_true.accel).norm(), 0.3 * accel_offset.norm());
    } else {
      // Held (sigma 1.8e-6 m/s^2): within a percent of the offset.
      EXPECT_LT((accel - held.accel).norm(), 0.01 * accel_offset.norm());
    }
  }
}

TEST_F(ViLocalBATest, RecoversPerturbedStatesAndKeepsFixedOnesNoiseFree) {
  for (const bool fix_edge : {true, false}) {
    SCOPED_TRACE(fix_edge ? "edge state fixed" : "edge state free");
    SceneOptions scene_options;
    scene_options.noise_px = 0.0;
    ViScene vi = Make(scene_options);
    const std::vector<map::KeyframeId> window = Window(vi);
    const std::vector<map::LandmarkId> landmarks = Perturb(vi, window, 5);
    const Snapshot before_snapshot = Take(*vi.scene.map);
    const StateErrors before = ErrorsOf(vi, window, landmarks);
    const BAStats stats = SolveWindow(vi, fix_edge);
    const StateErrors after = ErrorsOf(vi, window, landmarks);
    RecordByEdge(fix_edge, before, after);
    EXPECT_EQ(stats.keyframes, 10);
    EXPECT_GE(stats.fixed_keyframes, 1);
    EXPECT_GT(before.position_m, 0.1);
    EXPECT_GT(before.velocity_mps, 0.2);
    // Noise-free pixels and IMU: the truth is the minimum.
    // Measured: ~1e-5 m, 2e-5 deg, 1e-5 m/s, 1e-8 rad/s, 2e-6 m/s^2, 2e-5 m.
    EXPECT_LT(after.position_m, 1e-4);
    EXPECT_LT(after.rotation_deg, 1e-3);
    EXPECT_LT(after.velocity_mps, 1e-4);
    EXPECT_LT(after.gyro_bias, 1e-5);
    EXPECT_LT(after.accel_bias, 1e-4);
    EXPECT_LT(after.point_m, 1e-4);
    EXPECT_EQ(stats.outliers_removed, 0);
    // The keyframes outside the window did not move: the poses of all of them (the one before
    // the window included), and the velocities and biases of all but that one, whose are free
    // unless fix_edge_state.
    const Snapshot after_snapshot = Take(*vi.scene.map);
    const int per_keyframe = 16, pose_values = 7;
    const int edge = kKeyframes - 11;
    for (int k = 0; k < kKeyframes - 10; ++k) {
      const int held = (k == edge && !fix_edge) ? pose_values : per_keyframe;
      for (int a = 0; a < held; ++a) {
        EXPECT_EQ(after_snapshot.values[k * per_keyframe + a],
                  before_snapshot.values[k * per_keyframe + a])
            << "keyframe " << k;
      }
    }
  }
}

// The keyframe before the window carries the velocity of an older solve, 3 % too fast, as
// when the map has since been rescaled or its scale has drifted. Held fixed (ORB-SLAM3), that
// velocity drags the window along through the interval into it; left free, the window and
// the IMU correct it, and the window stays on the truth the noise-free scene defines.
TEST_F(ViLocalBATest, AFreeEdgeStateLetsTheWindowLeaveAnOlderVelocity) {
  SceneOptions scene_options;
  scene_options.noise_px = 0.0;
  StateErrors fixed_edge, free_edge;
  double edge_velocity_error_free = 0.0;
  for (const bool fix : {true, false}) {
    ViScene vi = Make(scene_options);
    const std::vector<map::KeyframeId> window = Window(vi);
    const map::KeyframeId edge = vi.ids[kKeyframes - 11];
    map::KeyframeInertial& inertial = *vi.scene.map->mutable_keyframe(edge)->inertial;
    inertial.v_w = 1.03 * vi.v_w_true.at(edge);
    const std::vector<map::LandmarkId> landmarks = Perturb(vi, window, 5);
    SolveWindow(vi, fix);
    (fix ? fixed_edge : free_edge) = ErrorsOf(vi, window, landmarks);
    if (!fix) {
      edge_velocity_error_free =
          (vi.scene.map->keyframe(edge)->inertial->v_w - vi.v_w_true.at(edge)).norm();
    }
  }
  Record("fixed_edge", fixed_edge);
  Record("free_edge", free_edge);
  RecordProperty("edge_velocity_error_free_mps", std::to_string(edge_velocity_error_free));
  // The edge velocity is 0.06 m/s off (2 m/s). Measured: fixed 0.14 m, 0.05 m/s; free 6e-5 m,
  // 2e-5 m/s, edge 2e-5 m/s.
  EXPECT_GT(fixed_edge.velocity_mps, 0.005);
  EXPECT_LT(free_edge.velocity_mps, 1e-3);
  EXPECT_LT(free_edge.position_m, 1e-3);
  EXPECT_LT(free_edge.velocity_mps, 0.1 * fixed_edge.velocity_mps);
  EXPECT_LT(edge_velocity_error_free, 1e-3);
}

TEST_F(ViLocalBATest, RecoversStatesWithPixelNoise) {
  for (const bool fix_edge : {true, false}) {
    SCOPED_TRACE(fix_edge ? "edge state fixed" : "edge state free");
    ViScene vi = Make({});
    const std::vector<map::KeyframeId> window = Window(vi);
    const std::vector<map::LandmarkId> landmarks = Perturb(vi, window, 7);
    const StateErrors before = ErrorsOf(vi, window, landmarks);
    const BAStats stats = SolveWindow(vi, fix_edge);
    const StateErrors after = ErrorsOf(vi, window, landmarks);
    RecordByEdge(fix_edge, before, after);
    EXPECT_EQ(stats.keyframes, 10);
    EXPECT_LT(stats.final_cost, stats.initial_cost);
    EXPECT_LT(after.point_m, 0.3 * before.point_m);
    if (fix_edge) {
      // 0.5 px noise; the true state before the window anchors the biases. Measured: 5e-4 m,
      // 2e-3 deg, 3e-4 m/s, 2e-5 rad/s, 5e-5 m/s^2, 0.023 m.
      EXPECT_LT(after.position_m, 0.005);
      EXPECT_LT(after.rotation_deg, 0.01);
      EXPECT_LT(after.velocity_mps, 0.003);
      EXPECT_LT(after.gyro_bias, 2e-4);
      EXPECT_LT(after.accel_bias, 1e-3);
    } else {
      // Only the window's 5 s observe the biases. Measured: 1e-3 m, 0.0098 deg, 7e-4 m/s,
      // 7e-5 rad/s, 1.6e-3 m/s^2, 0.023 m.
      EXPECT_LT(after.position_m, 0.005);
      EXPECT_LT(after.rotation_deg, 0.03);
      EXPECT_LT(after.velocity_mps, 0.003);
      EXPECT_LT(after.gyro_bias, 3e-4);
      EXPECT_LT(after.accel_bias, 5e-3);
    }
  }
}

// The scene's IMU is exact and its pixels carry 2 px of noise: the less the visual residuals
// are trusted (visual_noise_px), the closer the window comes to the truth the IMU knows.
TEST_F(ViLocalBATest, VisualNoiseWeighsThePixelsAgainstTheImu) {
  SceneOptions noisy;
  noisy.noise_px = 2.0;
  const auto position_error_with = [&](double visual_noise_px) {
    ViScene vi = Make(noisy);
    const std::vector<map::KeyframeId> window = Window(vi);
    const std::vector<map::LandmarkId> landmarks = Perturb(vi, window, 7);
    ViLocalBAOptions options;
    options.visual_noise_px = visual_noise_px;
    options.remove_outliers = false;  // the same observations at every weight
    options.fix_edge_state = true;    // the true state before the window: the IMU's anchor
    ViLocalBundleAdjustment(*vi.scene.map, vi.ids.back(), camera_, T_b_c_, kGravityW, options);
    return ErrorsOf(vi, window, landmarks).position_m;
  };
  const double trusted = position_error_with(0.1), doubted = position_error_with(10.0);
  RecordProperty("trusted_position_m", std::to_string(trusted));
  RecordProperty("doubted_position_m", std::to_string(doubted));
  EXPECT_LT(doubted, 0.5 * trusted);
}

TEST_F(ViLocalBATest, RemovesOutliers) {
  SceneOptions scene_options;
  scene_options.outlier_ratio = 0.03;
  ViScene vi = Make(scene_options);
  const std::vector<map::KeyframeId> window = Window(vi);
  const std::vector<map::LandmarkId> landmarks = Perturb(vi, window, 9);
  const std::set<map::KeyframeId> in_window(window.begin(), window.end());
  int planted = 0;
  for (const auto& [kf, lm] : vi.scene.outliers) planted += in_window.count(kf);
  ASSERT_GT(planted, 20);
  const BAStats stats = ViLocalBundleAdjustment(*vi.scene.map, vi.ids.back(), camera_, T_b_c_,
                                                kGravityW, ViLocalBAOptions{});
  int kept = 0;
  for (const auto& [kf, lm] : vi.scene.outliers) {
    if (in_window.count(kf) > 0 && Observes(*vi.scene.map, kf, lm)) ++kept;
  }
  EXPECT_EQ(kept, 0);
  EXPECT_GE(stats.outliers_removed, planted);
  // The chi-square test at 95 % also cuts ~5 % of the inliers at most.
  EXPECT_LE(stats.outliers_removed, planted + stats.residuals / 20);
  const StateErrors after = ErrorsOf(vi, window, landmarks);
  Record("after", after);
  EXPECT_LT(after.position_m, 0.005);
  EXPECT_LT(after.velocity_mps, 0.003);
}

TEST_F(ViLocalBATest, ShortChainFixesItsOldestKeyframe) {
  ViScene vi = Make({}, 5, 800);
  std::vector<map::KeyframeId> free(vi.ids.begin() + 1, vi.ids.end());
  const std::vector<map::LandmarkId> landmarks = Perturb(vi, free, 13);
  const core::SE3 first = vi.scene.map->keyframe(vi.ids[0])->T_w_b;
  const BAStats stats = ViLocalBundleAdjustment(*vi.scene.map, vi.ids.back(), camera_, T_b_c_,
                                                kGravityW, ViLocalBAOptions{});
  EXPECT_EQ(stats.keyframes, 4);
  EXPECT_EQ(stats.fixed_keyframes, 1);
  EXPECT_EQ(vi.scene.map->keyframe(vi.ids[0])->T_w_b.translation(), first.translation());
  const StateErrors after = ErrorsOf(vi, free, landmarks);
  Record("after", after);
  EXPECT_LT(after.position_m, 0.01);
  EXPECT_LT(after.velocity_mps, 0.01);
}

TEST_F(ViLocalBATest, FullBAWithGravityRecoversATiltedWorld) {
  // The scene's IMU saw gravity along -z; the BA is told a gravity tilted by ~1 deg, as after
  // an inertial-only estimate that got the tilt wrong, and starts from perturbed states.
  const core::SO3 tilt = core::SO3::Exp(Eigen::Vector3d(0.012, -0.012, 0.0));  // ~0.97 deg
  const Eigen::Vector3d g_told = tilt * kGravityW;
  StateErrors with_gravity, without_gravity;
  for (const bool estimate : {true, false}) {
    ViScene vi = Make({}, 10, 1200);
    std::vector<map::KeyframeId> free(vi.ids.begin() + 1, vi.ids.end());
    const std::vector<map::LandmarkId> landmarks = Perturb(vi, free, 17);
    ViLocalBAOptions options;
    options.window = 50;
    options.max_iterations = 30;
    options.estimate_gravity = estimate;
    core::SO3 R_new_old;
    ViLocalBundleAdjustment(*vi.scene.map, vi.ids.back(), camera_, T_b_c_, g_told, options,
                            &R_new_old);
    if (estimate) {
      // The map was rotated so that the estimated gravity is g_told: the rotation it took is
      // the tilt (its axis is horizontal, so the minimal rotation is the tilt itself).
      const Eigen::Vector3d estimated_down = R_new_old.Inverse() * g_told.normalized();
      const double error_deg =
          std::acos(std::min(1.0, estimated_down.dot(kGravityW.normalized()))) * 180.0 / M_PI;
      RecordProperty("gravity_error_deg", std::to_string(error_deg));
      EXPECT_LT(error_deg, 0.1);  // of the 0.97 deg told
      EXPECT_LT((R_new_old.Inverse() * tilt).Log().norm() * 180.0 / M_PI, 0.1);
      // Undone, the rotation gives the states in the truth's world.
      vi.scene.map->ApplyScaledRotation(R_new_old.Inverse(), 1.0);
    }
    (estimate ? with_gravity : without_gravity) = ErrorsOf(vi, free, landmarks);
  }
  Record("with_gravity", with_gravity);
  Record("without_gravity", without_gravity);
  // From 0.15 m, 0.2 m/s and 0.05 m/s^2 of perturbation: the noise-free scene leaves a weakly
  // observed direction (scale against the free oldest velocity and biases) of a few cm.
  EXPECT_LT(with_gravity.position_m, 0.05);
  EXPECT_LT(with_gravity.velocity_mps, 0.02);
  EXPECT_LT(with_gravity.accel_bias, 0.02);
  // With the tilt frozen in, the same BA turns the whole trajectory by it (0.3 m, 0.9 deg).
  EXPECT_GT(without_gravity.position_m, 5 * with_gravity.position_m);
  EXPECT_GT(without_gravity.rotation_deg, 0.5);
}

TEST_F(ViLocalBATest, StartBiasPriorHoldsTheChainStartInTheFullBAWithGravity) {
  SceneOptions scene_options;
  scene_options.noise_px = 0.0;
  ViLocalBAOptions options;
  options.window = 50;  // reaches the chain's start: its oldest keyframe holds the gauge
  options.estimate_gravity = true;
  options.start_bias_prior.accel = Eigen::Vector3d(0.05, -0.03, 0.04);
  options.start_bias_prior_sigma_gyro = 1e-5;
  options.start_bias_prior_sigma_accel = 1e-5;
  {
    ViScene vi = Make(scene_options, 8, 900);
    const ViBAProblem problem = GatherViBAProblem(*vi.scene.map, vi.ids.back(), options);
    ASSERT_FALSE(problem.states.empty());
    EXPECT_FALSE(problem.states[0].fixed);
    EXPECT_EQ(problem.edge_bias_prior.accel, options.start_bias_prior.accel);
    EXPECT_EQ(problem.edge_bias_prior_sigma_accel, 1e-5);
    // Only where the chain's start is free: a local window there holds its state instead.
    ViLocalBAOptions local = options;
    local.estimate_gravity = false;
    EXPECT_EQ(GatherViBAProblem(*vi.scene.map, vi.ids.back(), local).edge_bias_prior_sigma_accel,
              0.0);
  }
  for (const bool with_prior : {false, true}) {
    SCOPED_TRACE(with_prior);
    ViScene vi = Make(scene_options, 8, 900);
    ViLocalBAOptions solve = options;
    if (!with_prior) solve.start_bias_prior_sigma_gyro = solve.start_bias_prior_sigma_accel = 0.0;
    solve.max_iterations = 30;
    ViLocalBundleAdjustment(*vi.scene.map, vi.ids.back(), camera_, T_b_c_, kGravityW, solve);
    const Eigen::Vector3d accel = vi.scene.map->keyframe(vi.ids.front())->inertial->bias.accel;
    const double offset = (options.start_bias_prior.accel - vi.bias_true.accel).norm();
    if (with_prior) {
      // The prior (0.07 m/s^2 from the truth, sigma 1e-5) wins over the noise-free IMU.
      EXPECT_LT((accel - options.start_bias_prior.accel).norm(), 0.01 * offset);
    } else {
      // Free, the scene's true bias stays.
      EXPECT_LT((accel - vi.bias_true.accel).norm(), 0.01 * offset);
    }
  }
}

TEST_F(ViLocalBATest, GravityStaysFixedWithoutTheOption) {
  ViScene vi = Make({}, 6, 600);
  core::SO3 R_new_old = core::SO3::Exp(Eigen::Vector3d(0.1, 0, 0));
  ViLocalBundleAdjustment(*vi.scene.map, vi.ids.back(), camera_, T_b_c_, kGravityW,
                          ViLocalBAOptions{}, &R_new_old);
  EXPECT_EQ(R_new_old.Log().norm(), 0.0);
}

TEST_F(ViLocalBATest, NothingToDoWithoutInertialState) {
  ViScene vi = Make({}, 3, 300);
  vi.scene.map->mutable_keyframe(vi.ids.back())->inertial.reset();
  const BAStats stats = ViLocalBundleAdjustment(*vi.scene.map, vi.ids.back(), camera_, T_b_c_,
                                                kGravityW, ViLocalBAOptions{});
  EXPECT_EQ(stats.keyframes, 0);
  EXPECT_EQ(stats.residuals, 0);
}

TEST_F(ViLocalBATest, WriteBackSkipsKeyframesErasedSinceTheGather) {
  ViScene vi = Make({});
  const std::vector<map::KeyframeId> window = Window(vi);
  Perturb(vi, window, 17);
  const ViLocalBAOptions options;
  ViBAProblem problem = GatherViBAProblem(*vi.scene.map, vi.ids.back(), options);
  BAStats stats;
  SolveViBAProblem(camera_, T_b_c_, kGravityW, options, &problem, &stats);
  ASSERT_TRUE(problem.visual.solved);
  // Another thread culls a window keyframe while the solve runs.
  const map::KeyframeId erased = window[4];
  vi.scene.map->EraseKeyframe(erased);
  ApplyViBAProblem(camera_, T_b_c_, options, problem, vi.scene.map.get(), &stats);
  EXPECT_EQ(vi.scene.map->keyframe(erased), nullptr);
  std::vector<map::KeyframeId> kept;
  for (map::KeyframeId id : window) {
    if (id != erased) kept.push_back(id);
  }
  const StateErrors after = ErrorsOf(vi, kept, {});
  EXPECT_LT(after.position_m, 0.005);
  EXPECT_LT(after.velocity_mps, 0.003);
}

TEST_F(ViLocalBATest, AbortFlagStopsTheSolveAndKeepsTheMapConsistent) {
  ViScene vi = Make({});
  const std::vector<map::KeyframeId> window = Window(vi);
  const std::vector<map::LandmarkId> landmarks = Perturb(vi, window, 19);
  const StateErrors before = ErrorsOf(vi, window, landmarks);
  std::atomic<bool> abort{true};
  ViLocalBAOptions options;
  options.abort = &abort;
  ViLocalBundleAdjustment(*vi.scene.map, vi.ids.back(), camera_, T_b_c_, kGravityW, options);
  const StateErrors after = ErrorsOf(vi, window, landmarks);
  // One iteration at most was taken: it may improve the states, never corrupt them.
  EXPECT_TRUE(std::isfinite(after.position_m));
  EXPECT_LE(after.position_m, before.position_m);
  EXPECT_GT(after.position_m, 1e-3);  // far from the converged 5e-4
}

TEST_F(ViLocalBATest, APassedDeadlineStopsTheSolveAfterOneIteration) {
  for (const bool limited : {false, true}) {
    ViScene vi = Make({});
    const std::vector<map::KeyframeId> window = Window(vi);
    const std::vector<map::LandmarkId> landmarks = Perturb(vi, window, 19);
    const StateErrors before = ErrorsOf(vi, window, landmarks);
    ViLocalBAOptions options;
    if (limited) options.deadline = std::chrono::steady_clock::now();
    const BAStats stats =
        ViLocalBundleAdjustment(*vi.scene.map, vi.ids.back(), camera_, T_b_c_, kGravityW, options);
    const StateErrors after = ErrorsOf(vi, window, landmarks);
    EXPECT_TRUE(std::isfinite(after.position_m));
    EXPECT_LE(after.position_m, before.position_m);
    if (limited) {
      // Ceres checks the time once per iteration, and the second stage is skipped.
      EXPECT_LE(stats.iterations, 1);
      EXPECT_GT(after.position_m, 1e-3);  // far from the converged 5e-4
    } else {
      EXPECT_GT(stats.iterations, 2);
      EXPECT_LT(after.position_m, 1e-3);
    }
  }
}

// Scales the map about its first keyframe (poses, velocities, landmarks), which the full BA
// holds fixed: a visual map whose scale is off by `scale`, with the truth still the optimum.
void ScaleAboutFirstKeyframe(map::Map& map, double scale) {
  const Eigen::Vector3d p0 = map.keyframe(map.first_keyframe())->T_w_b.translation();
  for (const auto& [id, kf] : map.keyframes()) {
    map::Keyframe* k = map.mutable_keyframe(id);
    k->T_w_b = core::SE3(k->T_w_b.so3(), p0 + scale * (k->T_w_b.translation() - p0));
    if (k->inertial) k->inertial->v_w *= scale;
  }
  for (const auto& [id, lm] : map.landmarks()) {
    map.mutable_landmark(id)->p_w = p0 + scale * (lm->p_w - p0);
  }
}

// The final VI BA's second stage (after the outliers leave) either restarts Ceres' trust
// region or keeps the one the first stage ended with. The map starts 3 % too large, the
// weak mode that only the IMU's accelerations move; restarted, the second stage damps its
// first steps as for a cold start again. Measured (first stage 4 iterations): converged in 9
// steps kept against 11 restarted, to the same cost; with 2 steps left, kept is at the
// converged cost and restarted 0.9 above it.
TEST_F(ViLocalBATest, SecondStageKeepsTheTrustRegion) {
  struct Result {
    BAStats stats;
    StateErrors errors;
  };
  auto solve = [&](bool keep, int max_iterations) {
    SceneOptions scene_options;
    scene_options.outlier_ratio = 0.03;  // so that the second stage runs
    ViScene vi = Make(scene_options);
    const std::vector<map::KeyframeId> free(vi.ids.begin() + 1, vi.ids.end());
    std::vector<map::LandmarkId> landmarks;
    for (const auto& [id, lm] : vi.scene.map->landmarks()) landmarks.push_back(id);
    ScaleAboutFirstKeyframe(*vi.scene.map, 1.03);
    ViLocalBAOptions options;
    options.window = 50;  // every keyframe, the first one's state held: the final BA's shape
    options.max_iterations = max_iterations;
    options.first_stage_iterations = 4;
    options.second_stage_keeps_trust_region = keep;
    Result r;
    r.stats =
        ViLocalBundleAdjustment(*vi.scene.map, vi.ids.back(), camera_, T_b_c_, kGravityW, options);
    r.errors = ErrorsOf(vi, free, landmarks);
    return r;
  };
  const Result restarted = solve(false, 40), kept = solve(true, 40);
  RecordProperty("restarted_iterations", restarted.stats.iterations);
  RecordProperty("kept_iterations", kept.stats.iterations);
  ASSERT_GT(restarted.stats.outliers_removed, 0) << "no second stage: no test";
  // Both converge (well inside the 40), to the same minimum...
  EXPECT_LT(restarted.stats.iterations, 40);
  EXPECT_NEAR(kept.stats.final_cost, restarted.stats.final_cost, 1e-6 * restarted.stats.final_cost);
  EXPECT_NEAR(kept.errors.position_m, restarted.errors.position_m, 1e-3);
  EXPECT_NEAR(kept.errors.velocity_mps, restarted.errors.velocity_mps, 1e-3);
  // ...the kept trust region in fewer steps,
  EXPECT_LT(kept.stats.iterations, restarted.stats.iterations);
  // and on a budget two steps into the second stage it is already there.
  const Result restarted_short = solve(false, 6), kept_short = solve(true, 6);
  EXPECT_NEAR(kept_short.stats.final_cost, kept.stats.final_cost, 1e-4 * kept.stats.final_cost);
  EXPECT_GT(restarted_short.stats.final_cost - kept.stats.final_cost, 1e-4 * kept.stats.final_cost);
}

TEST_F(ViLocalBATest, RunsAreBitIdentical) {
  SceneOptions scene_options;
  scene_options.outlier_ratio = 0.02;
  constexpr int kRuns = 3;
  Snapshot results[kRuns], starts[kRuns];
  std::vector<std::unique_ptr<char[]>> ballast;
  for (int run = 0; run < kRuns; ++run) {
    // Each run meets a different heap layout: the solve must not depend on addresses (Ceres
    // orders the blocks of an elimination group by address).
    ballast.push_back(std::make_unique<char[]>(1000 + 4321 * run));
    ViScene vi = Make(scene_options);
    Perturb(vi, Window(vi), 21);
    starts[run] = Take(*vi.scene.map);
    ViLocalBundleAdjustment(*vi.scene.map, vi.ids.back(), camera_, T_b_c_, kGravityW,
                            ViLocalBAOptions{});
    results[run] = Take(*vi.scene.map);
  }
  for (int run = 1; run < kRuns; ++run) {
    ASSERT_TRUE(BitIdentical(starts[0], starts[run]));
    EXPECT_TRUE(BitIdentical(results[0], results[run])) << "run " << run;
  }
}

}  // namespace
}  // namespace panoair::optimize
