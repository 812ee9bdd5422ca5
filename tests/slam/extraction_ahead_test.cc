// Extraction ahead of tracking: the features of each image are those of extracting it inline,
// an image is not extracted before it arrives, errors reach the caller, and a stop does not
// wait for images still to come.

#include "slam/extraction_ahead.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <future>
#include <random>
#include <stdexcept>
#include <vector>

#include "io/sensor_config.h"
#include "slam/config.h"
#include "slam/system.h"

namespace panoair::slam {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

constexpr int kW = 640, kH = 320;

// Random gray blocks of three sizes: plenty of corners on every pyramid level.
cv::Mat BlockPanorama(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> gray(0, 255);
  cv::Mat acc(kH, kW, CV_32F, cv::Scalar(0));
  for (const int size : {40, 16, 6}) {
    for (int r = 0; r < kH; r += size) {
      for (int c = 0; c < kW; c += size) {
        acc(cv::Rect(c, r, std::min(size, kW - c), std::min(size, kH - r))) +=
            cv::Scalar(gray(rng) / 3.0);
      }
    }
  }
  cv::Mat image;
  acc.convertTo(image, CV_8U);
  return image;
}

io::CameraConfig SmallCamera() {
  io::CameraConfig camera;
  camera.width = kW;
  camera.height = kH;
  return camera;
}

void ExpectSameFeatures(const ExtractedImage& a, const ExtractedImage& b) {
  ASSERT_EQ(a.features.sets.size(), 1u);
  ASSERT_EQ(b.features.sets.size(), 1u);
  const feature::FeatureSet& fa = a.features.sets[0];
  const feature::FeatureSet& fb = b.features.sets[0];
  ASSERT_EQ(fa.keypoints.size(), fb.keypoints.size());
  ASSERT_GT(fa.keypoints.size(), 100u);
  for (std::size_t i = 0; i < fa.keypoints.size(); ++i) {
    EXPECT_EQ(fa.keypoints[i].uv, fb.keypoints[i].uv) << i;
    EXPECT_EQ(fa.keypoints[i].level, fb.keypoints[i].level) << i;
    EXPECT_EQ(fa.keypoints[i].angle_deg, fb.keypoints[i].angle_deg) << i;
  }
  ASSERT_EQ(fa.descriptors.size(), fb.descriptors.size());
  EXPECT_EQ(cv::norm(fa.descriptors, fb.descriptors, cv::NORM_L1), 0.0);
  ASSERT_EQ(a.grids.size(), 1u);
  ASSERT_NE(a.grids[0], nullptr);
}

class ExtractionAheadTest : public ::testing::Test {
 protected:
  ExtractionAheadTest() : system_(SmallCamera(), SystemOptions{}) {}
  System system_;
};

TEST_F(ExtractionAheadTest, GivesTheFeaturesOfExtractingInlineInSubmissionOrder) {
  std::vector<cv::Mat> images;
  for (std::uint32_t seed = 1; seed <= 4; ++seed) images.push_back(BlockPanorama(seed));
  ExtractionAhead ahead(system_);
  std::vector<std::future<ExtractedImage>> futures;
  for (const cv::Mat& image : images) futures.push_back(ahead.Submit(image));
  for (std::size_t k = 0; k < images.size(); ++k) {
    SCOPED_TRACE(k);
    ExpectSameFeatures(futures[k].get(), system_.Extract(images[k]));
  }
}

TEST_F(ExtractionAheadTest, DoesNotExtractAnImageBeforeItArrives) {
  ExtractionAhead ahead(system_);
  const Clock::time_point arrival = Clock::now() + milliseconds(300);
  std::future<ExtractedImage> future = ahead.Submit(BlockPanorama(7), arrival);
  EXPECT_EQ(future.wait_until(arrival - milliseconds(20)), std::future_status::timeout);
  const ExtractedImage extracted = future.get();
  EXPECT_GE(Clock::now(), arrival);
  EXPECT_GT(extracted.features.sets.at(0).keypoints.size(), 100u);
}

TEST_F(ExtractionAheadTest, AFailedImageThrowsFromItsFutureAndTheNextOnesStillCome) {
  ExtractionAhead ahead(system_);
  std::future<ExtractedImage> wrong_size = ahead.Submit(cv::Mat(100, 200, CV_8UC1, 0.0));
  std::future<ExtractedImage> good = ahead.Submit(BlockPanorama(3));
  EXPECT_THROW(wrong_size.get(), std::invalid_argument);
  EXPECT_GT(good.get().features.sets.at(0).keypoints.size(), 100u);
}

TEST_F(ExtractionAheadTest, StoppingDoesNotWaitForImagesStillToArrive) {
  std::future<ExtractedImage> late;
  const Clock::time_point start = Clock::now();
  {
    ExtractionAhead ahead(system_);
    late = ahead.Submit(BlockPanorama(5), start + std::chrono::seconds(60));
  }
  EXPECT_LT(Clock::now() - start, std::chrono::seconds(10));
  EXPECT_THROW(late.get(), std::logic_error);
}

}  // namespace
}  // namespace panoair::slam
