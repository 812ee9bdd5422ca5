#include "io/png_decoder.h"

#include <libdeflate.h>

#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

namespace panoair::io {
namespace {

constexpr std::uint8_t kSignature[8] = {137, 80, 78, 71, 13, 10, 26, 10};

std::uint32_t ReadBigEndian32(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         std::uint32_t{p[3]};
}

PngDecodeResult Unsupported(std::string reason) {
  return {PngDecodeStatus::kUnsupported, cv::Mat(), std::move(reason)};
}

PngDecodeResult Corrupt(std::string reason) {
  return {PngDecodeStatus::kCorrupt, cv::Mat(), std::move(reason)};
}

// The Paeth predictor of PNG section 9.4: of left, up and upper-left, the one nearest to
// left + up - upper-left, ties in that order.
std::uint8_t PaethPredictor(int left, int up, int upper_left) {
  const int p = left + up - upper_left;
  const int to_left = std::abs(p - left), to_up = std::abs(p - up);
  const int to_upper_left = std::abs(p - upper_left);
  if (to_left <= to_up && to_left <= to_upper_left) return static_cast<std::uint8_t>(left);
  if (to_up <= to_upper_left) return static_cast<std::uint8_t>(up);
  return static_cast<std::uint8_t>(upper_left);
}

// Reverses one row's filter (PNG section 9.2): out = in + the filter's prediction from the
// reconstructed row so far (out) and the reconstructed row above (prior, zeros for the first);
// bpp is the bytes per pixel. False for an unknown filter type.
bool Unfilter(int type, const std::uint8_t* in, const std::uint8_t* prior, int length, int bpp,
              std::uint8_t* out) {
  switch (type) {
    case 0:
      std::memcpy(out, in, length);
      return true;
    case 1:
      for (int i = 0; i < bpp; ++i) out[i] = in[i];
      for (int i = bpp; i < length; ++i) out[i] = static_cast<std::uint8_t>(in[i] + out[i - bpp]);
      return true;
    case 2:
      for (int i = 0; i < length; ++i) out[i] = static_cast<std::uint8_t>(in[i] + prior[i]);
      return true;
    case 3:
      for (int i = 0; i < length; ++i) {
        const int left = i >= bpp ? out[i - bpp] : 0;
        out[i] = static_cast<std::uint8_t>(in[i] + ((left + prior[i]) >> 1));
      }
      return true;
    case 4:
      for (int i = 0; i < length; ++i) {
        const int left = i >= bpp ? out[i - bpp] : 0;
        const int upper_left = i >= bpp ? prior[i - bpp] : 0;
        out[i] = static_cast<std::uint8_t>(in[i] + PaethPredictor(left, prior[i], upper_left));
      }
      return true;
    default:
      return false;
  }
}

struct DecompressorDeleter {
  void operator()(libdeflate_decompressor* d) const { libdeflate_free_decompressor(d); }
};

// One per thread: the decompressor holds its tables, ~30 KB, and is not thread-safe.
libdeflate_decompressor* ThreadDecompressor() {
  thread_local std::unique_ptr<libdeflate_decompressor, DecompressorDeleter> decompressor(
      libdeflate_alloc_decompressor());
  return decompressor.get();
}

}  // namespace

bool HasPngSignature(const std::uint8_t* data, std::size_t size) {
  return size >= sizeof(kSignature) && std::memcmp(data, kSignature, sizeof(kSignature)) == 0;
}

PngDecodeResult DecodeSimplePng(const std::uint8_t* data, std::size_t size) {
  if (!HasPngSignature(data, size)) return Corrupt("no PNG signature");
  std::size_t pos = sizeof(kSignature);
  int width = 0, height = 0, channels = 0;
  bool have_header = false, have_end = false;
  std::vector<std::uint8_t> stream;  // the IDAT chunks' data, concatenated
  while (pos < size) {
    if (size - pos < 12) return Corrupt("file ends inside a chunk header");
    const std::uint32_t length = ReadBigEndian32(data + pos);
    const std::uint8_t* type = data + pos + 4;
    if (length > 0x7fffffffu || size - pos - 12 < length) {
      return Corrupt("file ends inside a chunk of " + std::to_string(length) + " bytes");
    }
    const std::uint8_t* body = data + pos + 8;
    const std::string name(reinterpret_cast<const char*>(type), 4);
    // Bit 5 of the first letter clear: a critical chunk (PNG section 5.4).
    const bool critical = (type[0] & 0x20) == 0;
    if (critical) {
      const std::uint32_t crc = libdeflate_crc32(0, type, length + 4);
      if (crc != ReadBigEndian32(body + length)) return Corrupt("CRC mismatch in chunk " + name);
    }
    pos += 12 + std::size_t{length};
    if (!have_header) {
      if (name != "IHDR" || length != 13) return Corrupt("first chunk is not IHDR");
      have_header = true;
      const std::uint32_t w = ReadBigEndian32(body), h = ReadBigEndian32(body + 4);
      const int bit_depth = body[8], color_type = body[9];
      if (w == 0 || h == 0 || w > 0x7fffffffu || h > 0x7fffffffu) {
        return Corrupt("image size " + std::to_string(w) + "x" + std::to_string(h));
      }
      if (body[10] != 0 || body[11] != 0) return Corrupt("unknown compression or filter method");
      if (body[12] > 1) return Corrupt("unknown interlace method");
      if (bit_depth != 8) return Unsupported("bit depth " + std::to_string(bit_depth));
      if (color_type != 0 && color_type != 2) {
        return Unsupported("color type " + std::to_string(color_type));
      }
      if (body[12] != 0) return Unsupported("interlaced");
      if (std::uint64_t{w} * h > (std::uint64_t{1} << 28)) return Unsupported("a large image");
      width = static_cast<int>(w);
      height = static_cast<int>(h);
      channels = color_type == 0 ? 1 : 3;
      continue;
    }
    if (name == "IDAT") {
      stream.insert(stream.end(), body, body + length);
    } else if (name == "IEND") {
      have_end = true;
      break;
    } else if (critical || name == "tRNS") {
      // A palette (even a suggested one) or transparency: cv::imread's business.
      return Unsupported("chunk " + name);
    }
    // Other ancillary chunks (text, time, gamma, colour space) do not change the pixels that
    // cv::imread returns either.
  }
  if (!have_header) return Corrupt("no IHDR chunk");
  if (!have_end) return Corrupt("file ends before IEND");
  if (stream.empty()) return Corrupt("no image data (IDAT)");

  const std::size_t row_bytes = static_cast<std::size_t>(width) * channels;
  const std::size_t expected = static_cast<std::size_t>(height) * (row_bytes + 1);
  std::vector<std::uint8_t> raw(expected);  // filter byte + filtered row, for every row
  std::size_t produced = 0;
  const libdeflate_result inflated = libdeflate_zlib_decompress(
      ThreadDecompressor(), stream.data(), stream.size(), raw.data(), raw.size(), &produced);
  if (inflated == LIBDEFLATE_INSUFFICIENT_SPACE) {
    return Corrupt("more image data than " + std::to_string(width) + "x" + std::to_string(height) +
                   " pixels");
  }
  if (inflated != LIBDEFLATE_SUCCESS) return Corrupt("image data do not inflate");
  if (produced != expected) {
    return Corrupt("image data end after " + std::to_string(produced) + " of " +
                   std::to_string(expected) + " bytes");
  }

  cv::Mat image(height, width, channels == 1 ? CV_8UC1 : CV_8UC3);
  // Gray rows are reconstructed straight into the image; RGB rows into two alternating rows,
  // the one above staying RGB for the prediction, then swapped to BGR into the image.
  const std::vector<std::uint8_t> zeros(row_bytes, 0);
  std::vector<std::uint8_t> rgb_rows(channels == 3 ? 2 * row_bytes : 0);
  const std::uint8_t* prior = zeros.data();
  for (int v = 0; v < height; ++v) {
    const std::uint8_t* filtered = raw.data() + static_cast<std::size_t>(v) * (row_bytes + 1);
    std::uint8_t* out =
        channels == 1 ? image.ptr<std::uint8_t>(v) : rgb_rows.data() + (v % 2) * row_bytes;
    if (!Unfilter(filtered[0], filtered + 1, prior, static_cast<int>(row_bytes), channels, out)) {
      return Corrupt("row " + std::to_string(v) + " has filter type " +
                     std::to_string(filtered[0]));
    }
    if (channels == 3) {
      std::uint8_t* bgr = image.ptr<std::uint8_t>(v);
      for (int u = 0; u < width; ++u) {
        bgr[3 * u] = out[3 * u + 2];
        bgr[3 * u + 1] = out[3 * u + 1];
        bgr[3 * u + 2] = out[3 * u];
      }
    }
    prior = out;
  }
  return {PngDecodeStatus::kDecoded, image, ""};
}

}  // namespace panoair::io
