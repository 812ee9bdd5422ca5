#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "camera/equirectangular.h"
#include "feature/keypoint.h"
#include "feature/sphere_grid.h"

namespace panoair::feature {

/// Rows [v_begin * H, v_end * H) of the ERP image where no keypoint may lie (fractions of the
/// image height, 0 = top row), e.g. {0.9, 1.0} for a drone body seen below the camera.
struct RowBand {
  double v_begin = 0.0;
  double v_end = 0.0;
};

/// Options of OrbExtractor. Defaults follow ORB-SLAM (Mur-Artal et al. 2015) at 1280x640.
struct OrbExtractorOptions {
  int num_features = 2000;     ///< target keypoints per frame, over all levels
  int num_levels = 8;          ///< scale pyramid levels
  double scale_factor = 1.2;   ///< eta, scale between consecutive levels
  int fast_threshold = 20;     ///< FAST threshold of a cell with enough corners
  int min_fast_threshold = 7;  ///< relaxed threshold where a cell has too few
  /// Size of the equal-solid-angle cells: each level's sphere grid has about
  /// (level target / features_per_cell) cells.
  double features_per_cell = 5.0;
  /// Minimum angular spacing inside a cell, in units of sqrt(cell solid angle / quota); see
  /// SphereSelectionOptions. 0 takes the strongest corners regardless of clustering.
  double spacing_factor = 0.5;
  std::vector<RowBand> masked_row_bands;  ///< rows that never hold keypoints
  /// Keypoints stay this many level-0 pixels away from any masked pixel (the edge of a masked
  /// body is a corner that moves with the camera, not with the world).
  int mask_margin_px = 0;
  /// > 0: each FAST corner is refined to sub-pixel precision on its level (cv::cornerSubPix,
  /// Foerstner's point where the patch's gradients are orthogonal to the lines joining it,
  /// over a (2 r + 1)^2 window of radius r = subpixel_radius level pixels). FAST keeps the
  /// pixel of the highest score, about 1.4 level pixels inside the corner, and a level pixel is
  /// eta^level level-0 pixels wide: the same corner seen on two levels moves by up to 5 pixels.
  /// On the seq02 flights r = 3 takes out the map's bend, but it adds noise and made the night
  /// flight worse (docs/BENCHMARKS.md, session 12), so 0, integer FAST positions, is the default.
  int subpixel_radius = 0;
  /// > 0: each FAST corner moves this many level pixels towards its apex, the direction the
  /// ring's intensity differences point to (the ring FAST tested), to undo FAST's offset of
  /// about one diagonal step inside the corner on every level alike. Excludes subpixel_radius.
  double corner_apex_shift = 0.0;
  /// Each keypoint's residual weight (its residuals carry information sigma^2 I): true gives the
  /// paper's distortion-aware sigma = cos(latitude) / eta^level (Eq. 3), false 1 / eta^level.
  /// panoair's default residual (ResidualKind::kTangent) is already an angle on the sphere, so
  /// the cosine down-weights both directions of a high-latitude keypoint, its latitude too,
  /// which the projection does not stretch. Without it, single sequential visual-inertial runs
  /// gave sizes nearer the truth on four of five flights, but threaded sets of 3-5 runs did not
  /// differ from the default (docs/BENCHMARKS.md, session 24).
  bool latitude_weight = true;

  /// Throws std::invalid_argument naming the first option out of range.
  void Check() const;
};

/// ORB features on an equirectangular image (Rublee et al. 2011; bookkeeping after ORB-SLAM):
/// oFAST corners on a scale pyramid, orientation by intensity centroid, rBRIEF descriptors
/// (OpenCV's learned 256-bit pattern, patch size 31), all computed on ERP levels whose borders
/// continue the sphere across the seam and the poles (ErpLevel), so the seam has no dead band:
/// left and right of the seam they read the other side's columns; above the first and below the
/// last row they read the rows reflected across the pole, turned by half a revolution.
/// Keypoints are spread evenly over the sphere: each level's quota goes to cells of equal solid
/// angle (SphereCellGrid) in proportion to their unmasked area, not to image pixels, so the
/// stretched polar rows get only their share of the sphere.
///
/// Thread-safe: Extract is const and keeps no state between calls.
class OrbExtractor {
 public:
  /// `mask`, if given, is a W x H 8-bit image of the camera's resolution: nonzero where
  /// keypoints are allowed. It combines with options.masked_row_bands.
  OrbExtractor(const camera::Equirectangular& camera, const OrbExtractorOptions& options,
               const cv::Mat& mask = cv::Mat());

  /// Extracts ORB features from an 8-bit gray or BGR image of the camera's size. Keypoints
  /// come grouped by level, then by sphere cell.
  FeatureSet Extract(const cv::Mat& image) const;

  const OrbExtractorOptions& options() const { return options_; }
  /// Keypoints wanted on a level (ORB-SLAM's geometric split: n_l proportional to eta^-l).
  int LevelTarget(int level) const { return levels_[level].target; }
  const SphereCellGrid& LevelGrid(int level) const { return levels_[level].grid; }
  /// W x H, 255 where keypoints are allowed (mask, row bands and margin combined).
  const cv::Mat& keep_mask() const { return keep_mask_; }

 private:
  // Everything about a pyramid level that does not depend on the image, computed once.
  struct LevelPlan {
    int width = 0, height = 0;  // level size
    int target = 0;             // keypoints wanted
    SphereCellGrid grid{8};
    std::vector<double> cell_weight;  // usable solid angle per cell
    std::vector<int> share;           // area-proportional quota per cell
    // Trigonometry of the pixel centres' longitude (per column) and latitude (per row).
    std::vector<double> sin_lon, cos_lon, sin_lat, cos_lat;
    std::vector<int> band_of_row;
    // Per band and column: the cell, and the column's position inside it in [0, 1).
    std::vector<std::vector<int>> cell_of_column;
    std::vector<std::vector<float>> offset_in_cell;
    cv::Mat keep;  // level pixels allowed to hold a keypoint; empty when nothing is masked
  };

  bool Keeps(const Eigen::Vector2d& uv) const;
  LevelPlan PlanLevel(int level, int target, bool any_masked) const;

  camera::Equirectangular camera_;
  OrbExtractorOptions options_;
  cv::Mat keep_mask_;
  std::vector<LevelPlan> levels_;
};

}  // namespace panoair::feature
