// Micro-benchmarks of feature/: ORB extraction on a 1280x640 panorama, brute-force matching of
// two ~2000-keypoint sets, and projection-guided search.
//
//   build-feature/bin/feature_bench --benchmark_repetitions=10 --benchmark_report_aggregates_only

#include <benchmark/benchmark.h>

#include <cstdint>
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <random>
#include <vector>

#include "camera/equirectangular.h"
#include "feature/feature_grid.h"
#include "feature/matcher.h"
#include "feature/matcher_projection.h"
#include "feature/orb_extractor.h"

namespace {

using panoair::camera::Equirectangular;
namespace feature = panoair::feature;

constexpr int kW = 1280, kH = 640;
constexpr int kYawShift = 211;  // columns between the two "frames"

// A panorama of random-gray patches on a longitude x latitude grid at three sizes (periodic in
// longitude): a texture on the sphere drawn straight in ERP pixels.
cv::Mat TexturedPanorama(int width, int height, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> gray(0, 255);
  cv::Mat acc(height, width, CV_32F, cv::Scalar(0));
  const int sizes[] = {170, 58, 22};
  const float weights[] = {0.5f, 0.3f, 0.2f};
  for (int k = 0; k < 3; ++k) {
    const int n_lon = sizes[k], n_lat = n_lon / 2;
    std::vector<float> value(n_lon * n_lat);
    for (float& v : value) v = static_cast<float>(gray(rng));
    for (int r = 0; r < height; ++r) {
      const int j = std::min(n_lat - 1, (2 * r + 1) * n_lat / (2 * height));
      float* row = acc.ptr<float>(r);
      for (int c = 0; c < width; ++c) {
        row[c] += weights[k] * value[j * n_lon + (2 * c + 1) * n_lon / (2 * width)];
      }
    }
  }
  cv::Mat image;
  acc.convertTo(image, CV_8U);
  return image;
}

cv::Mat Roll(const cv::Mat& image, int k) {
  cv::Mat out(image.size(), image.type());
  image.colRange(image.cols - k, image.cols).copyTo(out.colRange(0, k));
  image.colRange(0, image.cols - k).copyTo(out.colRange(k, image.cols));
  return out;
}

struct Frames {
  Equirectangular camera{kW, kH};
  cv::Mat image_a = TexturedPanorama(kW, kH, 3);
  cv::Mat image_b = Roll(image_a, kYawShift);
  feature::OrbExtractor extractor{camera, feature::OrbExtractorOptions{}};
  feature::FeatureSet a = extractor.Extract(image_a);
  feature::FeatureSet b = extractor.Extract(image_b);
};

const Frames& SharedFrames() {
  static const Frames frames;
  return frames;
}

// Argument: OpenCV's thread count. In the SLAM pipeline tracking and mapping share the two cores,
// so the single-threaded figure is the one that counts; OpenCV parallelises resize and blur.
void BM_OrbExtract1280x640(benchmark::State& state) {
  const Frames& f = SharedFrames();
  const int threads_before = cv::getNumThreads();
  cv::setNumThreads(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    feature::FeatureSet set = f.extractor.Extract(f.image_a);
    benchmark::DoNotOptimize(set.keypoints.data());
  }
  cv::setNumThreads(threads_before);
  state.counters["keypoints"] = f.a.size();
}
BENCHMARK(BM_OrbExtract1280x640)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

// Argument: OrbExtractorOptions::subpixel_radius (0 = off), one OpenCV thread: what the
// sub-pixel refinement of the corners adds to an extraction.
void BM_OrbExtractSubpixel(benchmark::State& state) {
  const Frames& f = SharedFrames();
  feature::OrbExtractorOptions options;
  options.subpixel_radius = static_cast<int>(state.range(0));
  const feature::OrbExtractor extractor(f.camera, options);
  const int threads_before = cv::getNumThreads();
  cv::setNumThreads(1);
  for (auto _ : state) {
    feature::FeatureSet set = extractor.Extract(f.image_a);
    benchmark::DoNotOptimize(set.keypoints.data());
  }
  cv::setNumThreads(threads_before);
}
BENCHMARK(BM_OrbExtractSubpixel)->Arg(0)->Arg(2)->Arg(3)->Unit(benchmark::kMillisecond);

void BM_MatchBruteForce(benchmark::State& state) {
  const Frames& f = SharedFrames();
  std::size_t matches = 0;
  for (auto _ : state) {
    const auto m = feature::MatchBruteForce(f.a, f.b);
    matches = m.size();
    benchmark::DoNotOptimize(m.data());
  }
  state.counters["query"] = f.a.size();
  state.counters["train"] = f.b.size();
  state.counters["matches"] = static_cast<double>(matches);
}
BENCHMARK(BM_MatchBruteForce)->Unit(benchmark::kMillisecond);

void BM_FeatureGridBuild(benchmark::State& state) {
  const Frames& f = SharedFrames();
  for (auto _ : state) {
    feature::FeatureGrid grid(f.camera, f.b.keypoints);
    benchmark::DoNotOptimize(grid.size());
  }
}
BENCHMARK(BM_FeatureGridBuild)->Unit(benchmark::kMicrosecond);

void BM_SearchByProjection(benchmark::State& state) {
  const Frames& f = SharedFrames();
  // Predictions as a tracker would make them: every keypoint of a, moved by the known turn.
  std::vector<feature::ProjectionQuery> queries;
  for (const feature::Keypoint& kp : f.a.keypoints) {
    feature::ProjectionQuery q;
    q.uv = Eigen::Vector2d(f.camera.WrapU(kp.uv.x() + kYawShift), kp.uv.y());
    q.level = kp.level;
    q.angle_deg = kp.angle_deg;
    queries.push_back(q);
  }
  const feature::FeatureGrid grid(f.camera, f.b.keypoints);
  std::size_t matches = 0;
  for (auto _ : state) {
    const auto m = feature::SearchByProjection(queries, f.a.descriptors, f.b, grid);
    matches = m.size();
    benchmark::DoNotOptimize(m.data());
  }
  state.counters["queries"] = static_cast<double>(queries.size());
  state.counters["matches"] = static_cast<double>(matches);
}
BENCHMARK(BM_SearchByProjection)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
