#pragma once

#include <Eigen/Core>
#include <functional>
#include <map>
#include <random>

#include "camera/equirectangular.h"
#include "core/se3.h"
#include "core/sim3.h"
#include "core/time.h"
#include "map/map.h"
#include "sim/simulator.h"

namespace panoair::app {

/// The true camera pose at an image time (world frame of the ground truth).
using TrueCameraPose = std::function<core::SE3(core::TimestampNs t_ns)>;

/// The similarity S (truth = S * estimate) that fits the map's keyframe camera centres to the
/// true ones (Umeyama, with scale). T_b_c is the mount the map was built with.
core::Sim3 AlignMapToTruth(const map::Map& map, const core::SE3& T_b_c,
                           const TrueCameraPose& truth);

/// Puts every keyframe at its true pose, carried into the map's frame by S^-1 (so a monocular
/// map keeps its own scale): the camera T_w_c = S^-1 T_true_c, the body T_w_c T_b_c^-1.
void SetKeyframesToTruth(map::Map* map, const core::SE3& T_b_c, const TrueCameraPose& truth,
                         const core::Sim3& S);

/// Re-triangulates every landmark from its observations at the keyframes' current poses
/// (geometry::TriangulateMultiView); returns how many moved.
int RetriangulateLandmarks(map::Map* map, const core::SE3& T_b_c);

/// Each landmark's true world point: the first observer's measured bearing cast from its true
/// camera pose into the simulator's world. Landmarks whose ray hits nothing are left out.
std::map<map::LandmarkId, Eigen::Vector3d> CastLandmarksIntoWorld(const map::Map& map,
                                                                  const sim::Simulator& simulator,
                                                                  const TrueCameraPose& truth);

/// Which keypoint coordinate the synthetic observations replace.
enum class SyntheticPart { kBoth, kU, kV };

/// Replaces observations by exact projections of the true points (CastLandmarksIntoWorld) from
/// the true poses, plus Gaussian noise of noise_px x the keypoint's scale: part kU keeps each
/// keypoint's measured v, kV its measured u. Landmarks without a true point are erased, and
/// those with one are put there (carried into the map's frame by S^-1). Returns the number of
/// observations replaced.
int ReplaceWithSyntheticObservations(map::Map* map, const camera::Equirectangular& camera,
                                     const std::map<map::LandmarkId, Eigen::Vector3d>& points,
                                     const TrueCameraPose& truth, const core::Sim3& S,
                                     SyntheticPart part, double noise_px, std::mt19937* rng);

}  // namespace panoair::app
