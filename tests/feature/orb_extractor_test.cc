#include "feature/orb_extractor.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>

#include "feature/sphere_grid.h"
#include "synthetic_panorama.h"

namespace panoair::feature {
namespace {

constexpr int kW = 1280, kH = 640;
constexpr double kPi = 3.14159265358979323846;

const cv::Mat& Panorama() { return testing::StandardPanorama(); }

const camera::Equirectangular& Camera() {
  static const camera::Equirectangular camera(kW, kH);
  return camera;
}

// Share of the sphere between latitudes phi1 < phi2: (sin phi2 - sin phi1) / 2.
double SphereShare(double phi1, double phi2) { return 0.5 * (std::sin(phi2) - std::sin(phi1)); }

TEST(OrbExtractor, MeetsTargetWithConsistentKeypoints) {
  const OrbExtractor extractor(Camera(), OrbExtractorOptions{});
  const FeatureSet set = extractor.Extract(Panorama());
  EXPECT_EQ(set.type, DescriptorType::kOrb);
  EXPECT_GE(set.size(), 1900);
  EXPECT_LE(set.size(), 2000);
  ASSERT_EQ(set.descriptors.rows, set.size());
  EXPECT_EQ(set.descriptors.cols, 32);
  EXPECT_EQ(set.descriptors.type(), CV_8U);
  std::map<int, int> per_level;
  for (const Keypoint& kp : set.keypoints) {
    ++per_level[kp.level];
    EXPECT_GE(kp.uv.x(), 0.0);
    EXPECT_LT(kp.uv.x(), kW);
    EXPECT_GE(kp.uv.y(), 0.0);
    EXPECT_LT(kp.uv.y(), kH);
    EXPECT_NEAR((kp.bearing_c - Camera().Unproject(kp.uv)).norm(), 0.0, 1e-12);
    EXPECT_NEAR(kp.bearing_c.norm(), 1.0, 1e-12);
    EXPECT_DOUBLE_EQ(kp.scale, std::pow(1.2, kp.level));
    // Paper Eq. 3, written out independently of the camera's DistortionWeight.
    const double sigma = std::cos((kp.uv.y() / kH - 0.5) * kPi) / std::pow(1.2, kp.level);
    EXPECT_NEAR(kp.sigma, sigma, 1e-12);
    EXPECT_GE(kp.angle_deg, 0.f);
    EXPECT_LT(kp.angle_deg, 360.f);
    EXPECT_GE(kp.response, 7.f);
  }
  // Every level contributes, the finest the most (ORB-SLAM's geometric split).
  ASSERT_EQ(per_level.size(), 8u);
  for (int l = 0; l < 8; ++l) {
    EXPECT_NEAR(per_level[l], extractor.LevelTarget(l), 0.1 * extractor.LevelTarget(l) + 2)
        << "level " << l;
  }
}

// latitude_weight: false keeps the same keypoints and weighs them by their level alone.
TEST(OrbExtractor, WithoutTheLatitudeWeightSigmaIsTheLevelsAlone) {
  OrbExtractorOptions options;
  const FeatureSet weighted = OrbExtractor(Camera(), options).Extract(Panorama());
  options.latitude_weight = false;
  const FeatureSet level_only = OrbExtractor(Camera(), options).Extract(Panorama());
  ASSERT_EQ(level_only.size(), weighted.size());
  int off_equator = 0;
  for (int i = 0; i < level_only.size(); ++i) {
    const Keypoint& kp = level_only.keypoints[i];
    EXPECT_EQ(kp.uv, weighted.keypoints[i].uv);
    EXPECT_NEAR(kp.sigma, 1.0 / std::pow(1.2, kp.level), 1e-12);
    const double cos_lat = std::cos((kp.uv.y() / kH - 0.5) * kPi);
    EXPECT_NEAR(weighted.keypoints[i].sigma, cos_lat * kp.sigma, 1e-12);
    off_equator += cos_lat < 0.9 ? 1 : 0;
  }
  EXPECT_GT(off_equator, 100);  // the two weights differ on many keypoints
}

TEST(OrbExtractor, SpreadsKeypointsEvenlyOverTheSphere) {
  const FeatureSet set = OrbExtractor(Camera(), OrbExtractorOptions{}).Extract(Panorama());
  // An independent partition into 72 cells of exactly equal solid angle: 6 latitude bands of
  // equal area (sin phi evenly spaced) times 12 longitude sectors.
  constexpr int kBands = 6, kSectors = 12;
  std::vector<int> count(kBands * kSectors, 0);
  for (const Keypoint& kp : set.keypoints) {
    const double sin_lat = kp.bearing_c.y();
    const int band = std::min(kBands - 1, static_cast<int>((sin_lat + 1.0) / 2.0 * kBands));
    const int sector = std::min(kSectors - 1, static_cast<int>(kp.uv.x() / kW * kSectors));
    ++count[band * kSectors + sector];
  }
  const double mean = static_cast<double>(set.size()) / count.size();
  double var = 0.0;
  for (int c : count) {
    EXPECT_GT(c, 0.4 * mean);
    EXPECT_LT(c, 1.7 * mean);
    var += (c - mean) * (c - mean);
  }
  // About what independent placement gives (sqrt(mean) / mean = 0.19); a per-pixel spread
  // would put 1.6 times the mean into each polar band.
  EXPECT_LT(std::sqrt(var / count.size()) / mean, 0.25);
  for (int band = 0; band < kBands; ++band) {
    int total = 0;
    for (int sector = 0; sector < kSectors; ++sector) total += count[band * kSectors + sector];
    EXPECT_NEAR(total, mean * kSectors, 0.12 * mean * kSectors) << "band " << band;
  }

  // The top and bottom 10 % of rows: 20 % of the pixels but under 5 % of the sphere.
  int polar = 0;
  for (const Keypoint& kp : set.keypoints) {
    if (kp.uv.y() < 0.1 * kH || kp.uv.y() >= 0.9 * kH) ++polar;
  }
  const double polar_share = static_cast<double>(polar) / set.size();
  const double area_share = 2.0 * SphereShare(0.4 * kPi, 0.5 * kPi);
  EXPECT_NEAR(area_share, 0.0489, 1e-3);
  EXPECT_GT(polar_share, 0.5 * area_share);
  EXPECT_LT(polar_share, 1.6 * area_share);
  EXPECT_LT(polar_share, 0.2 / 2.5);  // far below the pixel share
}

// Fraction of `a`'s keypoints that `b` has at the same place after a k-column turn, within
// tol pixels, and the same for those within 20 px of the seam in `a`.
struct Refound {
  double all = 0.0, seam = 0.0;
  int seam_count = 0;
};
Refound RefoundAfterRoll(const FeatureSet& a, const FeatureSet& b, int k, double tol) {
  Refound r;
  int found = 0, seam_found = 0;
  for (const Keypoint& ka : a.keypoints) {
    const Eigen::Vector2d expected(ka.uv.x() + k, ka.uv.y());
    bool hit = false;
    for (const Keypoint& kb : b.keypoints) {
      if (kb.level == ka.level && Camera().PixelDifference(kb.uv, expected).norm() <= tol) {
        hit = true;
        break;
      }
    }
    const bool near_seam = ka.uv.x() < 20.0 || ka.uv.x() >= kW - 20.0;
    found += hit;
    if (near_seam) {
      ++r.seam_count;
      seam_found += hit;
    }
  }
  r.all = static_cast<double>(found) / a.size();
  r.seam = r.seam_count ? static_cast<double>(seam_found) / r.seam_count : 0.0;
  return r;
}

TEST(OrbExtractor, HalfTurnMovesKeypointsAcrossTheSeamUnchanged) {
  // A half turn maps every sphere cell onto a cell and every pyramid level onto itself, so the
  // keypoints must move with the image; those at the seam land in the middle, where no seam is.
  const OrbExtractor extractor(Camera(), OrbExtractorOptions{});
  const FeatureSet a = extractor.Extract(Panorama());
  const FeatureSet b = extractor.Extract(testing::RollColumns(Panorama(), kW / 2));
  const Refound r = RefoundAfterRoll(a, b, kW / 2, 1.0);
  EXPECT_GE(r.all, 0.9);
  EXPECT_GE(r.seam_count, 20);
  EXPECT_GE(r.seam, 0.9);
}

// Any other turn resamples the coarser levels at a different phase and moves the content across
// cell borders, so fewer keypoints come back (about 85 % on level 0, 60 % above on this
// texture; DetectFastOnErp's own test shows the detector itself is exactly shift-equivariant).
// What must hold for every turn: the seam is no worse than anywhere else, and no dead band.
TEST(OrbExtractor, AnyTurnTreatsTheSeamLikeTheRestOfTheImage) {
  const OrbExtractor extractor(Camera(), OrbExtractorOptions{});
  const FeatureSet a = extractor.Extract(Panorama());
  for (int k : {1, 37, 333}) {
    const FeatureSet b = extractor.Extract(testing::RollColumns(Panorama(), k));
    // Tolerance: one pixel of the keypoint's level (plus rounding), in level-0 pixels.
    Refound r;
    int found = 0, seam_found = 0;
    for (const Keypoint& ka : a.keypoints) {
      const Eigen::Vector2d expected(ka.uv.x() + k, ka.uv.y());
      bool hit = false;
      for (const Keypoint& kb : b.keypoints) {
        hit = std::abs(kb.level - ka.level) <= 0 &&
              Camera().PixelDifference(kb.uv, expected).norm() <= 1.5 * ka.scale;
        if (hit) break;
      }
      found += hit;
      if (ka.uv.x() < 20.0 || ka.uv.x() >= kW - 20.0) {
        ++r.seam_count;
        seam_found += hit;
      }
    }
    r.all = static_cast<double>(found) / a.size();
    r.seam = static_cast<double>(seam_found) / r.seam_count;
    EXPECT_GT(r.all, 0.55) << "k = " << k;
    EXPECT_GT(r.seam, r.all - 0.15) << "k = " << k;
    // Keypoints within 20 px of the seam: 40 of 1280 columns' share, in both images.
    for (const FeatureSet* set : {&a, &b}) {
      int strip = 0;
      for (const Keypoint& kp : set->keypoints) strip += kp.uv.x() < 20.0 || kp.uv.x() >= kW - 20.0;
      const double expected = set->size() * 40.0 / kW;
      EXPECT_GT(strip, 0.6 * expected) << "k = " << k;
      EXPECT_LT(strip, 1.6 * expected) << "k = " << k;
    }
  }
}

TEST(OrbExtractor, RowBandMaskRemovesKeypointsAndMovesTheirQuota) {
  OrbExtractorOptions options;
  options.masked_row_bands = {{0.9, 1.0}};  // the drone's body below the camera
  const OrbExtractor extractor(Camera(), options);
  const FeatureSet set = extractor.Extract(Panorama());
  EXPECT_GE(set.size(), 1900);  // the quota of the masked rows went elsewhere
  for (const Keypoint& kp : set.keypoints) EXPECT_LT(kp.uv.y(), 0.9 * kH);
}

TEST(OrbExtractor, ImageMaskWithMarginKeepsKeypointsOffTheMaskedRegion) {
  // A masked block that straddles the seam: columns [1200, 1280) and [0, 80), rows [200, 400).
  cv::Mat mask(kH, kW, CV_8UC1, cv::Scalar(255));
  mask(cv::Rect(1200, 200, 80, 200)).setTo(0);
  mask(cv::Rect(0, 200, 80, 200)).setTo(0);
  OrbExtractorOptions options;
  options.mask_margin_px = 5;
  const OrbExtractor extractor(Camera(), options, mask);
  const FeatureSet set = extractor.Extract(Panorama());
  EXPECT_GE(set.size(), 1900);
  int near_block = 0;
  for (const Keypoint& kp : set.keypoints) {
    const double du = std::abs(Camera().PixelDifference(kp.uv, Eigen::Vector2d(0.0, 0.0)).x());
    const bool inside_grown =
        du < 80.0 + 5.0 - 0.5 && kp.uv.y() > 200.0 - 5.0 + 0.5 && kp.uv.y() < 399.0 + 5.0 - 0.5;
    EXPECT_FALSE(inside_grown) << kp.uv.transpose();
    near_block += du < 100.0 && kp.uv.y() > 180.0 && kp.uv.y() < 420.0;
  }
  EXPECT_GT(near_block, 0);  // only the block itself is empty
}

TEST(OrbExtractor, AcceptsBgrAndRejectsBadInput) {
  const OrbExtractor extractor(Camera(), OrbExtractorOptions{});
  cv::Mat bgr;
  cv::merge(std::vector<cv::Mat>{Panorama(), Panorama(), Panorama()}, bgr);
  const FeatureSet from_bgr = extractor.Extract(bgr);
  const FeatureSet from_gray = extractor.Extract(Panorama());
  ASSERT_EQ(from_bgr.size(), from_gray.size());
  EXPECT_EQ(cv::norm(from_bgr.descriptors, from_gray.descriptors, cv::NORM_HAMMING), 0.0);
  EXPECT_THROW(extractor.Extract(cv::Mat(320, 640, CV_8UC1, cv::Scalar(0))), std::invalid_argument);
  EXPECT_THROW(extractor.Extract(cv::Mat(kH, kW, CV_32F, cv::Scalar(0))), std::invalid_argument);
  EXPECT_THROW(OrbExtractor(Camera(), {}, cv::Mat(10, 10, CV_8UC1)), std::invalid_argument);
}

TEST(OrbExtractorOptions, CheckNamesTheBadOption) {
  EXPECT_NO_THROW(OrbExtractorOptions{}.Check());
  auto fails = [](auto mutate, const char* name) {
    OrbExtractorOptions o;
    mutate(o);
    try {
      o.Check();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what()).find(name) != std::string::npos;
    }
    return false;
  };
  EXPECT_TRUE(fails([](auto& o) { o.num_features = 0; }, "num_features"));
  EXPECT_TRUE(fails([](auto& o) { o.num_levels = 0; }, "num_levels"));
  EXPECT_TRUE(fails([](auto& o) { o.scale_factor = 1.0; }, "scale_factor"));
  EXPECT_TRUE(fails([](auto& o) { o.min_fast_threshold = 30; }, "min_fast_threshold"));
  EXPECT_TRUE(fails([](auto& o) { o.features_per_cell = 0.5; }, "features_per_cell"));
  EXPECT_TRUE(fails([](auto& o) { o.masked_row_bands = {{0.5, 0.4}}; }, "masked_row_bands"));
  EXPECT_TRUE(fails([](auto& o) { o.mask_margin_px = -1; }, "mask_margin_px"));
  EXPECT_TRUE(fails([](auto& o) { o.subpixel_radius = 9; }, "subpixel_radius"));
  EXPECT_TRUE(fails([](auto& o) { o.corner_apex_shift = 3.5; }, "corner_apex_shift"));
  EXPECT_TRUE(fails(
      [](auto& o) {
        o.subpixel_radius = 2;
        o.corner_apex_shift = 1.0;
      },
      "exclude each other"));
}

TEST(OrbExtractor, FillsQuotaFromWeakCornersWhereTextureIsFaint) {
  // The lower half at a fifth of the contrast: few corners pass FAST 20 there, so its cells
  // relax to the minimum threshold instead of leaving the lower hemisphere empty.
  cv::Mat image = Panorama().clone();
  cv::Mat lower = image.rowRange(kH / 2, kH);
  lower.convertTo(lower, CV_8U, 0.2, 100);
  const FeatureSet set = OrbExtractor(Camera(), OrbExtractorOptions{}).Extract(image);
  int below = 0, weak = 0;
  for (const Keypoint& kp : set.keypoints) {
    below += kp.uv.y() >= kH / 2;
    weak += kp.response < 20.f;
  }
  EXPECT_GE(set.size(), 1900);
  EXPECT_GT(below, 0.4 * set.size());
  EXPECT_GT(weak, 0);
}

// Bright rectangles whose corners sit at known sub-pixel places, box-filtered exactly (each
// pixel holds the rectangle's share of its area), on the equator band where the ERP image is
// barely stretched. Returns the image and the corners (level-0 pixels, centres at integers).
cv::Mat RectanglesAtSubpixelCorners(std::vector<Eigen::Vector2d>* corners) {
  cv::Mat image(kH, kW, CV_8UC1, cv::Scalar(40));
  auto overlap = [](double a0, double a1, double b0, double b1) {
    return std::max(0.0, std::min(a1, b1) - std::max(a0, b0));
  };
  for (int i = 0; i < 24; ++i) {
    // Fractional parts spread over [0, 1) so no phase is favoured.
    const double x0 = 30.0 + 52.0 * i + std::fmod(0.37 * i, 1.0);
    const double y0 = 280.0 + 7.0 * (i % 3) + std::fmod(0.61 * i + 0.2, 1.0);
    const double x1 = x0 + 23.3 + std::fmod(0.29 * i, 1.0), y1 = y0 + 17.7;
    for (int v = static_cast<int>(y0) - 1; v <= static_cast<int>(y1) + 1; ++v) {
      for (int u = static_cast<int>(x0) - 1; u <= static_cast<int>(x1) + 1; ++u) {
        const double a = overlap(u - 0.5, u + 0.5, x0, x1) * overlap(v - 0.5, v + 0.5, y0, y1);
        image.at<uchar>(v, u) = cv::saturate_cast<uchar>(40.0 + 180.0 * a);
      }
    }
    // The box [x0, x1] x [y0, y1] is in the continuous coordinates in which pixel u spans
    // [u - 1/2, u + 1/2] (centres at integers, sequence-format.md): its corners are the truth.
    for (const Eigen::Vector2d& c : {Eigen::Vector2d(x0, y0), Eigen::Vector2d(x1, y0),
                                     Eigen::Vector2d(x0, y1), Eigen::Vector2d(x1, y1)}) {
      corners->push_back(c);
    }
  }
  return image;
}

// Median distance from level-0 keypoints to the
// nearest true corner (keypoints within 2 pixels of one), and how many there were.
std::pair<double, int> MedianCornerError(const FeatureSet& set,
                                         const std::vector<Eigen::Vector2d>& corners) {
  std::vector<double> errors;
  for (const Keypoint& kp : set.keypoints) {
    if (kp.level != 0) continue;
    double best = 1e9;
    for (const Eigen::Vector2d& c : corners) best = std::min(best, (kp.uv - c).norm());
    if (best <= 2.0) errors.push_back(best);
  }
  if (errors.empty()) return {1e9, 0};
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  return {errors[errors.size() / 2], static_cast<int>(errors.size())};
}

// Median corner error of the rectangles' level-0 keypoints with one level and `mutate` applied
// to the default options, and how many keypoints it covers.
template <typename Mutate>
std::pair<double, int> CornerErrorWith(Mutate mutate) {
  std::vector<Eigen::Vector2d> corners;
  const cv::Mat image = RectanglesAtSubpixelCorners(&corners);
  OrbExtractorOptions options;
  options.num_levels = 1;
  mutate(options);
  return MedianCornerError(OrbExtractor(Camera(), options).Extract(image), corners);
}

TEST(OrbExtractor, SubpixelRefinementPutsKeypointsOnTheCorners) {
  const auto [integer_error, integer_count] = CornerErrorWith([](auto&) {});
  const auto [refined_error, refined_count] =
      CornerErrorWith([](auto& o) { o.subpixel_radius = 3; });
  std::cout << "median corner error: FAST pixel " << integer_error << " px (" << integer_count
            << "), refined " << refined_error << " px (" << refined_count << ")\n";
  ASSERT_GE(refined_count, 60);  // most of the 96 corners are found
  // Measured: 1.47 px (FAST keeps a pixel inside the corner, about one diagonal step from the
  // apex) and 0.21 px (the Foerstner point of a box-filtered corner sits slightly inside too).
  EXPECT_GE(integer_error, 1.0);
  EXPECT_LE(refined_error, 0.3);
}

TEST(OrbExtractor, ApexShiftMovesKeypointsTowardsTheCorners) {
  const auto [integer_error, integer_count] = CornerErrorWith([](auto&) {});
  const auto [shifted_error, shifted_count] =
      CornerErrorWith([](auto& o) { o.corner_apex_shift = 1.3; });
  std::cout << "median corner error: FAST pixel " << integer_error << " px (" << integer_count
            << "), shifted 1.3 px towards the apex " << shifted_error << " px (" << shifted_count
            << ")\n";
  ASSERT_GE(shifted_count, 60);
  // Measured: 1.47 px -> 0.49 px (shifts of 0.6-1.4 px: 0.91, 0.77, 0.61, 0.50, 0.48 px); what
  // is left is mostly the integer pixel's quantisation. A shift the wrong way would give ~2.8.
  EXPECT_GE(integer_error, 1.0);
  EXPECT_LE(shifted_error, 0.6);
}

}  // namespace
}  // namespace panoair::feature
