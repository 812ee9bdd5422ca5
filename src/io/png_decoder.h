#pragma once

#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>

namespace panoair::io {

/// What DecodeSimplePng made of a file's bytes.
enum class PngDecodeStatus {
  kDecoded,      ///< image holds the pixels (CV_8UC1, or CV_8UC3 in BGR order as cv::imread)
  kUnsupported,  ///< a valid-looking PNG outside the fast path: decode it another way
  kCorrupt,      ///< a PNG that cannot be right (reason says why): report it
};

struct PngDecodeResult {
  PngDecodeStatus status = PngDecodeStatus::kUnsupported;
  cv::Mat image;
  std::string reason;  ///< for kUnsupported and kCorrupt
};

/// True when the bytes start with the 8-byte PNG signature.
bool HasPngSignature(const std::uint8_t* data, std::size_t size);

/// Decodes the PNG files sequences are made of, 8-bit gray or RGB, not interlaced, 2.5-3x
/// faster than cv::imread: libdeflate inflates the whole image stream at once, where libpng
/// inflates row by row through zlib, and reading an image was 13-19 % of a run's CPU
/// (docs/BENCHMARKS.md, session 27). Anything else (16 bits, palette, alpha, transparency,
/// Adam7 interlacing) is kUnsupported, for cv::imread to decode. Critical chunks' CRCs are
/// checked. The pixels equal cv::imread(IMREAD_UNCHANGED)'s, byte for byte (tests/io).
/// Layout of the format: PNG specification, 2nd edition (W3C, 2003), sections 5, 9, 11.
PngDecodeResult DecodeSimplePng(const std::uint8_t* data, std::size_t size);

}  // namespace panoair::io
