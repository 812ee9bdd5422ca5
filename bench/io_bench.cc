// Reading one 1280x640 ERP image from disk: io::LoadGrayImage (8-bit PNG inflated whole by
// libdeflate, io/png_decoder.h) against cv::imread (libpng, row by row through zlib), on a
// rendered city frame written as the simulator writes it (cv::imwrite's defaults).
//
//   build/bin/io_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// Reports CPU time per image; the file stays in the page cache, so no disk time is included.

#include <benchmark/benchmark.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "io/image_file.h"
#include "sim/renderer.h"
#include "sim/world.h"

namespace panoair {
namespace {

namespace fs = std::filesystem;

// A level camera 40 m above a generated city, looking along +x (z_c forward, y_c down).
fs::path RenderedImageFile(const std::string& lighting) {
  const fs::path file = fs::temp_directory_path() / ("panoair_io_bench_" + lighting + ".png");
  static const sim::World world = [] {
    std::vector<Eigen::Vector3d> path;
    for (double x = -100.0; x <= 100.0; x += 5.0) path.emplace_back(x, 27.0, 40.0);
    return sim::World::Generate(sim::WorldOptions(), 7, path, 8.0);
  }();
  sim::RenderOptions options;
  options.lighting = lighting;
  const sim::Renderer renderer(world, options);
  Eigen::Matrix3d R_w_c;
  R_w_c << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  const Eigen::Vector3d p_w(0.0, 27.0, world.TerrainHeight(0.0, 27.0) + 40.0);
  const core::SE3 T_w_c(core::SO3::FromMatrix(R_w_c), p_w);
  const cv::Mat image = renderer.Render([&](double) { return T_w_c; }, 1.0, 1);
  cv::imwrite(file.string(), image);
  return file;
}

void BM_LoadGrayImage(benchmark::State& state, const std::string& lighting) {
  const fs::path file = RenderedImageFile(lighting);
  for (auto _ : state) {
    cv::Mat image = io::LoadGrayImage(file, 1280, 640);
    benchmark::DoNotOptimize(image.data);
  }
  state.counters["file_kB"] = static_cast<double>(fs::file_size(file)) / 1000.0;
  fs::remove(file);
}

void BM_CvImread(benchmark::State& state, const std::string& lighting) {
  const fs::path file = RenderedImageFile(lighting);
  for (auto _ : state) {
    cv::Mat image = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
    benchmark::DoNotOptimize(image.data);
  }
  fs::remove(file);
}

BENCHMARK_CAPTURE(BM_LoadGrayImage, cloudy, "cloudy")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CvImread, cloudy, "cloudy")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LoadGrayImage, night, "night")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CvImread, night, "night")->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace panoair

BENCHMARK_MAIN();
