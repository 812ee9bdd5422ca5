// The fast PNG path must give exactly what cv::imread gives, and hand everything else back.

#include "io/png_decoder.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <libdeflate.h>

#include <cstdint>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <string>
#include <vector>

namespace panoair::io {
namespace {

using Bytes = std::vector<std::uint8_t>;
using ::testing::HasSubstr;

PngDecodeResult Decode(const Bytes& png) { return DecodeSimplePng(png.data(), png.size()); }

// Noise over a gradient: every filter the writer picks has work to do.
cv::Mat TestImage(int rows, int cols, int type, unsigned seed) {
  cv::Mat image(rows, cols, type);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> noise(-20, 20);
  for (int v = 0; v < rows; ++v) {
    auto* row = image.ptr<std::uint8_t>(v);
    for (int i = 0; i < cols * image.channels(); ++i) {
      row[i] = cv::saturate_cast<std::uint8_t>((v * 3 + i * 2) % 256 + noise(rng));
    }
  }
  return image;
}

bool SameBytes(const cv::Mat& a, const cv::Mat& b) {
  return a.type() == b.type() && a.size() == b.size() && cv::norm(a, b, cv::NORM_INF) == 0;
}

void AppendBigEndian32(Bytes* out, std::uint32_t value) {
  for (int shift = 24; shift >= 0; shift -= 8) out->push_back((value >> shift) & 0xff);
}

void AppendChunk(Bytes* png, const std::string& type, const Bytes& body) {
  AppendBigEndian32(png, static_cast<std::uint32_t>(body.size()));
  Bytes typed(type.begin(), type.end());
  typed.insert(typed.end(), body.begin(), body.end());
  png->insert(png->end(), typed.begin(), typed.end());
  AppendBigEndian32(png, libdeflate_crc32(0, typed.data(), typed.size()));
}

// The test's own forward filter (PNG section 9.2), so that the decoder is checked against the
// specification and not only against libpng.
std::uint8_t Predict(int type, int left, int up, int upper_left) {
  switch (type) {
    case 1:
      return static_cast<std::uint8_t>(left);
    case 2:
      return static_cast<std::uint8_t>(up);
    case 3:
      return static_cast<std::uint8_t>((left + up) / 2);
    case 4: {
      const int p = left + up - upper_left;
      const int pa = std::abs(p - left), pb = std::abs(p - up), pc = std::abs(p - upper_left);
      return static_cast<std::uint8_t>(pa <= pb && pa <= pc ? left : (pb <= pc ? up : upper_left));
    }
    default:
      return 0;
  }
}

// A PNG of `image` (8-bit gray or BGR) whose row v uses filter filter_of_row(v); extra chunks
// go between IHDR and IDAT; the image stream is split over two IDAT chunks.
template <typename FilterOfRow>
Bytes HandMadePng(const cv::Mat& image, FilterOfRow filter_of_row, const Bytes& extra = {}) {
  const int bpp = image.channels();
  const int length = image.cols * bpp;
  Bytes raw;
  std::vector<std::uint8_t> rgb_prior(length, 0), rgb(length);
  for (int v = 0; v < image.rows; ++v) {
    const auto* src = image.ptr<std::uint8_t>(v);
    for (int u = 0; u < image.cols; ++u) {
      for (int c = 0; c < bpp; ++c) rgb[u * bpp + c] = src[u * bpp + (bpp == 3 ? 2 - c : c)];
    }
    const int type = filter_of_row(v);
    raw.push_back(static_cast<std::uint8_t>(type));
    for (int i = 0; i < length; ++i) {
      const int left = i >= bpp ? rgb[i - bpp] : 0;
      const int upper_left = i >= bpp ? rgb_prior[i - bpp] : 0;
      raw.push_back(
          static_cast<std::uint8_t>(rgb[i] - Predict(type, left, rgb_prior[i], upper_left)));
    }
    rgb_prior = rgb;
  }
  libdeflate_compressor* compressor = libdeflate_alloc_compressor(6);
  Bytes z(libdeflate_zlib_compress_bound(compressor, raw.size()));
  z.resize(libdeflate_zlib_compress(compressor, raw.data(), raw.size(), z.data(), z.size()));
  libdeflate_free_compressor(compressor);

  Bytes png = {137, 80, 78, 71, 13, 10, 26, 10};
  Bytes header;
  AppendBigEndian32(&header, image.cols);
  AppendBigEndian32(&header, image.rows);
  header.insert(header.end(), {8, static_cast<std::uint8_t>(bpp == 1 ? 0 : 2), 0, 0, 0});
  AppendChunk(&png, "IHDR", header);
  png.insert(png.end(), extra.begin(), extra.end());
  const std::size_t half = z.size() / 2;
  AppendChunk(&png, "IDAT", Bytes(z.begin(), z.begin() + half));
  AppendChunk(&png, "IDAT", Bytes(z.begin() + half, z.end()));
  AppendChunk(&png, "IEND", {});
  return png;
}

TEST(PngDecoderTest, GivesCvImreadsPixelsForEveryWayOpenCvWritesGrayAndBgr) {
  for (const int type : {CV_8UC1, CV_8UC3}) {
    const cv::Mat image = TestImage(23, 37, type, 7);
    for (const int level : {0, 1, 3, 9}) {
      for (const int strategy : {cv::IMWRITE_PNG_STRATEGY_DEFAULT, cv::IMWRITE_PNG_STRATEGY_RLE,
                                 cv::IMWRITE_PNG_STRATEGY_FILTERED}) {
        Bytes png;
        ASSERT_TRUE(
            cv::imencode(".png", image, png,
                         {cv::IMWRITE_PNG_COMPRESSION, level, cv::IMWRITE_PNG_STRATEGY, strategy}));
        const PngDecodeResult result = Decode(png);
        ASSERT_EQ(result.status, PngDecodeStatus::kDecoded) << result.reason;
        EXPECT_TRUE(SameBytes(result.image, cv::imdecode(png, cv::IMREAD_UNCHANGED)))
            << "type " << type << " level " << level << " strategy " << strategy;
        EXPECT_TRUE(SameBytes(result.image, image));
      }
    }
  }
}

TEST(PngDecoderTest, ReversesEachOfTheFiveFiltersAsTheSpecificationAndLibpngDo) {
  for (const int type : {CV_8UC1, CV_8UC3}) {
    const cv::Mat image = TestImage(31, 29, type, 11);
    for (int filter = 0; filter <= 4; ++filter) {
      const Bytes png = HandMadePng(image, [&](int) { return filter; });
      const PngDecodeResult result = Decode(png);
      ASSERT_EQ(result.status, PngDecodeStatus::kDecoded) << result.reason;
      EXPECT_TRUE(SameBytes(result.image, image)) << "filter " << filter << " type " << type;
      EXPECT_TRUE(SameBytes(cv::imdecode(png, cv::IMREAD_UNCHANGED), image));
    }
    const Bytes mixed = HandMadePng(image, [](int v) { return (v * 3) % 5; });
    EXPECT_TRUE(SameBytes(Decode(mixed).image, image));
  }
}

TEST(PngDecoderTest, SkipsTextAndGammaChunks) {
  const cv::Mat image = TestImage(8, 9, CV_8UC1, 3);
  Bytes extra;
  AppendChunk(&extra, "tEXt", {'k', 0, 'v'});
  AppendChunk(&extra, "gAMA", {0, 0, 0xb1, 0x8f});
  const PngDecodeResult result = Decode(HandMadePng(
      image, [](int) { return 1; }, extra));
  ASSERT_EQ(result.status, PngDecodeStatus::kDecoded) << result.reason;
  EXPECT_TRUE(SameBytes(result.image, image));
}

TEST(PngDecoderTest, LeavesSixteenBitsAlphaPaletteAndTransparencyToOpenCv) {
  Bytes png;
  ASSERT_TRUE(cv::imencode(".png", cv::Mat(4, 5, CV_16UC1, cv::Scalar(1000)), png));
  EXPECT_EQ(Decode(png).status, PngDecodeStatus::kUnsupported);
  EXPECT_THAT(Decode(png).reason, HasSubstr("bit depth 16"));
  ASSERT_TRUE(cv::imencode(".png", cv::Mat(4, 5, CV_8UC4, cv::Scalar(1, 2, 3, 4)), png));
  EXPECT_THAT(Decode(png).reason, HasSubstr("color type 6"));
  const cv::Mat image = TestImage(4, 5, CV_8UC3, 1);
  Bytes palette, transparency;
  AppendChunk(&palette, "PLTE", {1, 2, 3});
  AppendChunk(&transparency, "tRNS", {0, 1, 0, 2, 0, 3});
  EXPECT_EQ(Decode(HandMadePng(
                       image, [](int) { return 0; }, palette))
                .status,
            PngDecodeStatus::kUnsupported);
  EXPECT_EQ(Decode(HandMadePng(
                       image, [](int) { return 0; }, transparency))
                .status,
            PngDecodeStatus::kUnsupported);
}

TEST(PngDecoderTest, ReportsDamageInsteadOfReturningWrongPixels) {
  const cv::Mat image = TestImage(16, 20, CV_8UC1, 5);
  const Bytes good = HandMadePng(image, [](int v) { return v % 5; });
  ASSERT_EQ(Decode(good).status, PngDecodeStatus::kDecoded);

  Bytes flipped = good;
  flipped[good.size() - 30] ^= 0x10;  // inside the second IDAT
  EXPECT_EQ(Decode(flipped).status, PngDecodeStatus::kCorrupt);
  EXPECT_THAT(Decode(flipped).reason, HasSubstr("CRC mismatch in chunk IDAT"));

  for (const std::size_t keep : {std::size_t{4}, std::size_t{40}, good.size() - 12}) {
    const PngDecodeResult cut = Decode(Bytes(good.begin(), good.begin() + keep));
    EXPECT_EQ(cut.status, PngDecodeStatus::kCorrupt) << keep << " bytes kept";
  }
  const Bytes bad_filter = HandMadePng(image, [](int v) { return v == 9 ? 7 : 0; });
  EXPECT_THAT(Decode(bad_filter).reason, HasSubstr("row 9 has filter type 7"));

  // An IHDR that promises fewer rows than the stream holds.
  Bytes short_header = HandMadePng(image.rowRange(0, 15), [](int) { return 0; });
  const Bytes longer = HandMadePng(image, [](int) { return 0; });
  Bytes header_only(short_header.begin(), short_header.begin() + 33);  // signature + IHDR
  header_only.insert(header_only.end(), longer.begin() + 33, longer.end());
  EXPECT_THAT(Decode(header_only).reason, HasSubstr("more image data than 20x15 pixels"));
}

}  // namespace
}  // namespace panoair::io
