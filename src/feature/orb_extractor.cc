#include "feature/orb_extractor.h"

#include <algorithm>
#include <cmath>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

#include "feature/erp_fast.h"
#include "feature/erp_pyramid.h"
#include "feature/orientation.h"
#include "feature/sphere_selection.h"

namespace panoair::feature {
namespace {

// rBRIEF samples a 31x31 patch rotated by the keypoint angle: up to 15 sqrt(2) < 22 pixels from
// the keypoint, read from an image cv::ORB blurs with a 7x7 kernel. 26 pixels of sphere-continuing
// border keep every one of those reads on real image for every core pixel.
constexpr int kPad = 26;
constexpr int kPatchSize = 31;
constexpr int kOrientationRadius = kPatchSize / 2;
// FAST keeps a pixel inside the corner, about 1.4 pixels (one diagonal step) from its apex
// (OrbExtractor.SubpixelRefinementPutsKeypointsOnTheCorners): a refinement may move that far
// and more, but not out of its window.
constexpr double kMaxSubpixelShift = 2.5;
// cv::ORB drops provided keypoints closer than this to its input's border; with kPad of real
// border around every core pixel the filter never fires.
constexpr int kOrbEdgeThreshold = 19;

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("OrbExtractorOptions: " + what);
}

std::vector<int> SplitOverLevels(int total, int levels, double scale_factor) {
  // ORB-SLAM's split: a geometric series of ratio 1 / eta, the last level takes the rest.
  const double f = 1.0 / scale_factor;
  const double first = total * (1.0 - f) / (1.0 - std::pow(f, levels));
  std::vector<int> target(levels, 0);
  int sum = 0;
  for (int l = 0; l + 1 < levels; ++l) {
    target[l] = static_cast<int>(std::lround(first * std::pow(f, l)));
    sum += target[l];
  }
  target[levels - 1] = std::max(0, total - sum);
  return target;
}

// Level pixels covering a sphere cell (one pixel of slack on each side; the caller keeps only
// the corners whose bearing falls in the cell).
cv::Rect CellRegion(const SphereCellGrid& grid, int cell, const ErpLevel& level) {
  constexpr double kPi = 3.14159265358979323846;
  double lon0, lon1, lat0, lat1;
  grid.CellBounds(cell, &lon0, &lon1, &lat0, &lat1);
  const double w0 = level.width * level.scale, h0 = level.height * level.scale;
  auto to_level = [&](double p0) { return (p0 + 0.5) / level.scale - 0.5; };
  const int u_begin = static_cast<int>(std::floor(to_level((lon0 + kPi) / (2 * kPi) * w0))) - 1;
  const int u_end = static_cast<int>(std::ceil(to_level((lon1 + kPi) / (2 * kPi) * w0))) + 1;
  const int v_begin = static_cast<int>(std::floor(to_level((lat0 / kPi + 0.5) * h0))) - 1;
  const int v_end = static_cast<int>(std::ceil(to_level((lat1 / kPi + 0.5) * h0))) + 1;
  return cv::Rect(u_begin, v_begin, u_end - u_begin + 1, v_end - v_begin + 1);
}

// Sub-pixel corner positions (OrbExtractorOptions::subpixel_radius) as offsets from the FAST
// pixels, in level pixels. cv::cornerSubPix solves for the point q with sum_p g_p g_p^T (q - p)
// = 0 over the window's gradients g_p (Foerstner and Guelch 1987): the apex of a corner, the
// centre of a blob. Along a straight edge that system is near singular and q slides along the
// edge, so an offset over kMaxSubpixelShift on either axis (or off the level's rows) keeps the
// FAST pixel. (Also keeping it where the window's structure tensor is ill-conditioned or weak,
// or refining on level 0 instead, measured worse: docs/BENCHMARKS.md, session 12.) The window
// reads the padded level, so corners at the seam or a pole see the sphere.
std::vector<Eigen::Vector2d> SubpixelOffsets(const ErpLevel& level,
                                             const std::vector<cv::KeyPoint>& keypoints,
                                             int radius) {
  std::vector<Eigen::Vector2d> offsets(keypoints.size(), Eigen::Vector2d::Zero());
  if (radius <= 0 || keypoints.empty()) return offsets;
  std::vector<cv::Point2f> points;
  points.reserve(keypoints.size());
  for (const cv::KeyPoint& kp : keypoints) points.push_back(kp.pt);
  cv::cornerSubPix(level.padded, points, cv::Size(radius, radius), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 10, 0.01));
  for (std::size_t k = 0; k < keypoints.size(); ++k) {
    const Eigen::Vector2d d(points[k].x - keypoints[k].pt.x, points[k].y - keypoints[k].pt.y);
    const double v = keypoints[k].pt.y - level.pad + d.y();
    if (d.allFinite() && d.cwiseAbs().maxCoeff() <= kMaxSubpixelShift && v >= 0.0 &&
        v <= level.height - 1) {
      offsets[k] = d;
    }
  }
  return offsets;
}

// FAST apex offsets (OrbExtractorOptions::corner_apex_shift), in level pixels. FAST-9 passes a
// pixel whose ring of 16 (radius 3) holds 9 or more contiguous pixels all brighter or all
// darker than it; non-maximum suppression then keeps the pixel of the highest score, which for
// a corner lies about one diagonal step inside it. Seen from there, the ring pixels that differ
// from the centre lie towards the apex: the first moment m = sum_k (I_p - I_k) u_k of the
// differences over the ring's unit directions u_k points to the apex of a bright-centred corner
// and away from that of a dark-centred one, whose differences sum S = sum_k (I_p - I_k) has the
// other sign, so sign(S) m points to the apex either way. The keypoint moves `shift` level
// pixels along it. A ring whose differences have no clear direction (|m| under a fifth of
// sum_k |I_p - I_k|: a blob, a dot) keeps its FAST pixel, as does a move off the level's rows.
std::vector<Eigen::Vector2d> ApexOffsets(const ErpLevel& level,
                                         const std::vector<cv::KeyPoint>& keypoints, double shift) {
  static constexpr int kRing[16][2] = {{0, 3},  {1, 3},  {2, 2},  {3, 1},   {3, 0},   {3, -1},
                                       {2, -2}, {1, -3}, {0, -3}, {-1, -3}, {-2, -2}, {-3, -1},
                                       {-3, 0}, {-3, 1}, {-2, 2}, {-1, 3}};
  constexpr double kMinDirectedness = 0.2;
  std::vector<Eigen::Vector2d> offsets(keypoints.size(), Eigen::Vector2d::Zero());
  if (shift <= 0.0) return offsets;
  for (std::size_t k = 0; k < keypoints.size(); ++k) {
    const int x = static_cast<int>(keypoints[k].pt.x), y = static_cast<int>(keypoints[k].pt.y);
    const double centre = level.padded.at<uchar>(y, x);
    Eigen::Vector2d moment = Eigen::Vector2d::Zero();
    double sum = 0.0, sum_abs = 0.0;
    for (const auto& d : kRing) {
      const double diff = centre - level.padded.at<uchar>(y + d[1], x + d[0]);
      moment += diff * Eigen::Vector2d(d[0], d[1]).normalized();
      sum += diff;
      sum_abs += std::abs(diff);
    }
    if (sum_abs <= 0.0 || moment.norm() < kMinDirectedness * sum_abs) continue;
    const Eigen::Vector2d offset = (sum >= 0.0 ? 1.0 : -1.0) * shift * moment.normalized();
    const double v = y - level.pad + offset.y();
    if (v >= 0.0 && v <= level.height - 1) offsets[k] = offset;
  }
  return offsets;
}

}  // namespace

void OrbExtractorOptions::Check() const {
  Require(num_features >= 1, "num_features must be >= 1");
  Require(num_levels >= 1 && num_levels <= 16, "num_levels must be in [1, 16]");
  Require(scale_factor > 1.0 && scale_factor <= 2.0, "scale_factor must be in (1, 2]");
  Require(fast_threshold >= 1 && fast_threshold <= 254, "fast_threshold must be in [1, 254]");
  Require(min_fast_threshold >= 1 && min_fast_threshold <= fast_threshold,
          "min_fast_threshold must be in [1, fast_threshold]");
  Require(features_per_cell >= 1.0, "features_per_cell must be >= 1");
  Require(spacing_factor >= 0.0 && spacing_factor <= 2.0, "spacing_factor must be in [0, 2]");
  Require(mask_margin_px >= 0 && mask_margin_px <= 64, "mask_margin_px must be in [0, 64]");
  Require(subpixel_radius >= 0 && subpixel_radius <= 8, "subpixel_radius must be in [0, 8]");
  Require(corner_apex_shift >= 0.0 && corner_apex_shift <= 3.0,
          "corner_apex_shift must be in [0, 3]");
  Require(subpixel_radius == 0 || corner_apex_shift == 0.0,
          "subpixel_radius and corner_apex_shift exclude each other");
  for (const RowBand& band : masked_row_bands) {
    Require(band.v_begin >= 0.0 && band.v_begin < band.v_end && band.v_end <= 1.0,
            "masked_row_bands needs 0 <= v_begin < v_end <= 1 (fractions of the height)");
  }
}

OrbExtractor::OrbExtractor(const camera::Equirectangular& camera,
                           const OrbExtractorOptions& options, const cv::Mat& mask)
    : camera_(camera), options_(options) {
  options_.Check();
  const int w = camera_.width(), h = camera_.height();
  // The coarsest level must still hold the pad and the orientation patch.
  if (ErpLevelWidth(w, options_.num_levels - 1, options_.scale_factor) / 2 < 2 * kPad) {
    throw std::invalid_argument("OrbExtractor: " + std::to_string(w) + "x" + std::to_string(h) +
                                " is too small for " + std::to_string(options_.num_levels) +
                                " pyramid levels");
  }
  if (mask.empty()) {
    keep_mask_ = cv::Mat(h, w, CV_8UC1, cv::Scalar(255));
  } else {
    if (mask.type() != CV_8UC1 || mask.cols != w || mask.rows != h) {
      throw std::invalid_argument("OrbExtractor: mask must be 8-bit gray " + std::to_string(w) +
                                  "x" + std::to_string(h));
    }
    keep_mask_ = (mask != 0);
  }
  for (const RowBand& band : options_.masked_row_bands) {
    for (int r = 0; r < h; ++r) {
      if (r >= band.v_begin * h && r < band.v_end * h) keep_mask_.row(r).setTo(0);
    }
  }
  const bool any_masked = cv::countNonZero(keep_mask_) < w * h;
  if (any_masked && options_.mask_margin_px > 0) {
    // Erode across the seam too; the top and bottom edges are not masked by themselves.
    const int m = options_.mask_margin_px;
    cv::Mat wrapped;
    cv::copyMakeBorder(keep_mask_, wrapped, 0, 0, m, m, cv::BORDER_WRAP);
    const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * m + 1, 2 * m + 1});
    cv::erode(wrapped, wrapped, kernel, {-1, -1}, 1, cv::BORDER_CONSTANT, cv::Scalar(255));
    keep_mask_ = wrapped(cv::Rect(m, 0, w, h)).clone();
  }

  const std::vector<int> targets =
      SplitOverLevels(options_.num_features, options_.num_levels, options_.scale_factor);
  for (int l = 0; l < options_.num_levels; ++l) {
    levels_.push_back(PlanLevel(l, targets[l], any_masked));
  }
}

OrbExtractor::LevelPlan OrbExtractor::PlanLevel(int l, int target, bool any_masked) const {
  LevelPlan plan;
  plan.target = target;
  const int w = camera_.width(), h = camera_.height();
  plan.width = ErpLevelWidth(w, l, options_.scale_factor);
  plan.height = plan.width / 2;
  const double scale = static_cast<double>(w) / plan.width;
  auto to_level0 = [&](int i) { return (i + 0.5) * scale - 0.5; };  // as ErpLevel::ToLevel0

  plan.grid = SphereCellGrid(
      std::max(8, static_cast<int>(std::lround(target / options_.features_per_cell))));
  const SphereCellGrid& grid = plan.grid;
  plan.cell_weight.assign(grid.num_cells(), 0.0);
  if (!any_masked) {
    for (int c = 0; c < grid.num_cells(); ++c) plan.cell_weight[c] = grid.CellSolidAngle(c);
  } else {
    // Unmasked solid angle: each pixel counts cos(latitude) (ERP pixels shrink towards the
    // poles); the constant pixel size drops out of the quotas.
    for (int r = 0; r < h; ++r) {
      const double lat = camera_.Latitude(r);
      const double row_weight = std::cos(lat);
      const uchar* keep = keep_mask_.ptr<uchar>(r);
      for (int u = 0; u < w; ++u) {
        if (keep[u]) plan.cell_weight[grid.CellOf(camera_.Longitude(u), lat)] += row_weight;
      }
    }
  }
  // The area share of each cell, before knowing how many corners it has: below it, a cell
  // relaxes its FAST threshold.
  plan.share =
      AllocateCellQuotas(plan.cell_weight, std::vector<int>(grid.num_cells(), target), target);

  for (int u = 0; u < plan.width; ++u) {
    const double lon = camera_.Longitude(to_level0(u));
    plan.sin_lon.push_back(std::sin(lon));
    plan.cos_lon.push_back(std::cos(lon));
  }
  for (int v = 0; v < plan.height; ++v) {
    const double lat = camera_.Latitude(to_level0(v));
    plan.sin_lat.push_back(std::sin(lat));
    plan.cos_lat.push_back(std::cos(lat));
    plan.band_of_row.push_back(grid.BandOf(lat));
  }
  plan.cell_of_column.resize(grid.num_bands());
  plan.offset_in_cell.resize(grid.num_bands());
  for (int b = 0; b < grid.num_bands(); ++b) {
    const int n = grid.CellsInBand(b);
    for (int u = 0; u < plan.width; ++u) {
      // Cells start at the seam: column position u0 / W in turns, times the band's cells.
      const double x = to_level0(u) / w * n;
      const int i = std::clamp(static_cast<int>(std::floor(x)), 0, n - 1);
      plan.cell_of_column[b].push_back(grid.FirstCellOfBand(b) + i);
      plan.offset_in_cell[b].push_back(static_cast<float>(x - i));
    }
  }
  if (any_masked) {
    plan.keep = cv::Mat(plan.height, plan.width, CV_8UC1);
    for (int v = 0; v < plan.height; ++v) {
      for (int u = 0; u < plan.width; ++u) {
        plan.keep.at<uchar>(v, u) = Keeps({to_level0(u), to_level0(v)}) ? 255 : 0;
      }
    }
  }
  return plan;
}

bool OrbExtractor::Keeps(const Eigen::Vector2d& uv) const {
  const double h = camera_.height();
  for (const RowBand& band : options_.masked_row_bands) {
    if (uv.y() >= band.v_begin * h && uv.y() < band.v_end * h) return false;
  }
  const int row = std::clamp(static_cast<int>(std::lround(uv.y())), 0, camera_.height() - 1);
  const int col = static_cast<int>(std::lround(uv.x())) % camera_.width();
  return keep_mask_.at<uchar>(row, col) != 0;
}

FeatureSet OrbExtractor::Extract(const cv::Mat& image) const {
  cv::Mat gray;
  if (image.type() == CV_8UC1) {
    gray = image;
  } else if (image.type() == CV_8UC3) {
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  } else {
    throw std::invalid_argument("OrbExtractor::Extract: need an 8-bit gray or BGR image");
  }
  if (gray.cols != camera_.width() || gray.rows != camera_.height()) {
    throw std::invalid_argument("OrbExtractor::Extract: image is " + std::to_string(gray.cols) +
                                "x" + std::to_string(gray.rows) + ", camera is " +
                                std::to_string(camera_.width()) + "x" +
                                std::to_string(camera_.height()));
  }
  const std::vector<ErpLevel> levels =
      BuildErpPyramid(gray, options_.num_levels, options_.scale_factor, kPad);
  const IntensityCentroid centroid(kOrientationRadius);
  // Only the descriptor stage of cv::ORB is used: one level, our keypoints and angles.
  cv::Ptr<cv::ORB> orb = cv::ORB::create(options_.num_features, 1.2f, 1, kOrbEdgeThreshold, 0, 2,
                                         cv::ORB::HARRIS_SCORE, kPatchSize);

  FeatureSet out;
  out.type = DescriptorType::kOrb;
  std::vector<cv::Mat> level_descriptors;
  for (int l = 0; l < options_.num_levels; ++l) {
    const ErpLevel& level = levels[l];
    const LevelPlan& plan = levels_[l];
    const SphereCellGrid& grid = plan.grid;
    // ORB-SLAM's two thresholds: FAST at the normal threshold everywhere, then again at the
    // relaxed one only inside the sphere cells too poor to fill their share (sky, blur, night).
    std::vector<LevelCorner> corners;
    std::vector<SphereCandidate> candidates;
    auto offer = [&](const LevelCorner& corner, int only_cell) {
      if (!plan.keep.empty() && !plan.keep.at<uchar>(corner.v, corner.u)) return;
      const int band = plan.band_of_row[corner.v];
      SphereCandidate cand;
      cand.cell = plan.cell_of_column[band][corner.u];
      if (only_cell >= 0 && cand.cell != only_cell) return;
      // Row first, then the offset inside the cell: invariant under whole-cell yaw shifts.
      cand.tie_key = corner.v + 0.999 * plan.offset_in_cell[band][corner.u];
      cand.response = corner.response;
      const double c = plan.cos_lat[corner.v];
      cand.bearing_c = Eigen::Vector3d(c * plan.sin_lon[corner.u], plan.sin_lat[corner.v],
                                       c * plan.cos_lon[corner.u]);
      candidates.push_back(cand);
      corners.push_back(corner);
    };
    for (const LevelCorner& corner : DetectFastOnErp(level, options_.fast_threshold)) {
      offer(corner, -1);
    }
    std::vector<int> strong_count(grid.num_cells(), 0);
    for (const SphereCandidate& cand : candidates) ++strong_count[cand.cell];
    std::vector<char> relaxed(grid.num_cells(), 0);
    for (int c = 0; c < grid.num_cells(); ++c) relaxed[c] = strong_count[c] < plan.share[c];
    if (std::find(relaxed.begin(), relaxed.end(), 1) != relaxed.end()) {
      // The relaxed detections of a cell include its strong ones: replace them.
      size_t kept = 0;
      for (size_t i = 0; i < candidates.size(); ++i) {
        if (relaxed[candidates[i].cell]) continue;
        candidates[kept] = candidates[i];
        corners[kept] = corners[i];
        ++kept;
      }
      candidates.resize(kept);
      corners.resize(kept);
      for (int c = 0; c < grid.num_cells(); ++c) {
        if (!relaxed[c]) continue;
        for (const LevelCorner& corner :
             DetectFastOnErp(level, options_.min_fast_threshold, CellRegion(grid, c, level))) {
          offer(corner, c);
        }
      }
    }
    SphereSelectionOptions selection;
    selection.target = plan.target;
    selection.strong_response = static_cast<float>(options_.fast_threshold);
    selection.spacing_factor = options_.spacing_factor;
    const std::vector<int> chosen = SelectOnSphere(candidates, grid, plan.cell_weight, selection);

    std::vector<cv::KeyPoint> cv_keypoints;
    cv_keypoints.reserve(chosen.size());
    for (int j = 0; j < static_cast<int>(chosen.size()); ++j) {
      const LevelCorner& corner = corners[chosen[j]];
      const int x = corner.u + level.pad, y = corner.v + level.pad;
      cv_keypoints.emplace_back(cv::Point2f(static_cast<float>(x), static_cast<float>(y)),
                                static_cast<float>(kPatchSize),
                                centroid.AngleDeg(level.padded, x, y), corner.response,
                                /*octave=*/0, /*class_id=*/j);
    }
    cv::Mat descriptors;
    orb->compute(level.padded, cv_keypoints, descriptors);
    if (descriptors.rows != static_cast<int>(cv_keypoints.size())) {
      throw std::logic_error("OrbExtractor: descriptor rows do not match keypoints");
    }
    const std::vector<Eigen::Vector2d> offsets =
        options_.corner_apex_shift > 0.0
            ? ApexOffsets(level, cv_keypoints, options_.corner_apex_shift)
            : SubpixelOffsets(level, cv_keypoints, options_.subpixel_radius);
    for (std::size_t k = 0; k < cv_keypoints.size(); ++k) {
      const cv::KeyPoint& kp = cv_keypoints[k];
      const LevelCorner& corner = corners[chosen[kp.class_id]];
      Keypoint keypoint;
      const Eigen::Vector2d uv0 =
          level.ToLevel0(corner.u + offsets[k].x(), corner.v + offsets[k].y());
      keypoint.uv = Eigen::Vector2d(camera_.WrapU(uv0.x()), uv0.y());
      keypoint.bearing_c = camera_.Unproject(keypoint.uv);
      keypoint.level = l;
      keypoint.scale = level.nominal_scale;
      keypoint.angle_deg = kp.angle;
      keypoint.response = corner.response;
      keypoint.sigma = options_.latitude_weight
                           ? camera_.DistortionWeight(keypoint.uv.y(), l, options_.scale_factor)
                           : 1.0 / level.nominal_scale;
      out.keypoints.push_back(keypoint);
    }
    if (!descriptors.empty()) level_descriptors.push_back(descriptors);
  }
  if (!level_descriptors.empty()) {
    cv::vconcat(level_descriptors, out.descriptors);
  } else {
    out.descriptors = cv::Mat(0, LayoutOf(DescriptorType::kOrb).cols, CV_8U);
  }
  out.CheckConsistent();
  return out;
}

}  // namespace panoair::feature
