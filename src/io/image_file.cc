#include "io/image_file.h"

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "core/error.h"
#include "io/png_decoder.h"

namespace panoair::io {

cv::Mat LoadGrayImage(const std::filesystem::path& file, int width, int height) {
  if (!std::filesystem::is_regular_file(file)) {
    throw core::InputError(file, 0, "image file not found");
  }
  std::ifstream in(file, std::ios::binary | std::ios::ate);
  std::vector<std::uint8_t> bytes(in ? static_cast<std::size_t>(in.tellg()) : 0);
  in.seekg(0);
  if (!in ||
      !in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()))) {
    throw core::InputError(file, 0, "cannot read image file");
  }
  cv::Mat image;
  if (HasPngSignature(bytes.data(), bytes.size())) {
    PngDecodeResult png = DecodeSimplePng(bytes.data(), bytes.size());
    if (png.status == PngDecodeStatus::kCorrupt) {
      throw core::InputError(file, 0, "cannot decode image: " + png.reason);
    }
    image = png.image;
  }
  if (image.empty()) {
    // UNCHANGED: let a 16-bit or 4-channel file be reported, not silently converted.
    try {
      image = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
    } catch (const cv::Exception& e) {
      throw core::InputError(file, 0, std::string("cannot decode image: ") + e.what());
    }
  }
  if (image.empty()) throw core::InputError(file, 0, "cannot decode image");
  const std::string expected_size = std::to_string(width) + "x" + std::to_string(height);
  if (image.cols != width || image.rows != height) {
    throw core::InputError(file, 0,
                           "expected a " + expected_size +
                               " image (W x H of cam0/sensor.yaml), found " +
                               std::to_string(image.cols) + "x" + std::to_string(image.rows));
  }
  if (image.type() == CV_8UC1) return image;
  if (image.type() == CV_8UC3) {
    cv::Mat gray;
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
    return gray;
  }
  throw core::InputError(file, 0,
                         "expected an 8-bit gray or BGR image, found " +
                             std::to_string(image.channels()) + " channel(s) of depth " +
                             std::to_string(image.elemSize1() * 8) + " bits");
}

}  // namespace panoair::io
