#include "feature/descriptor_distance.h"

#include <bit>
#include <cmath>
#include <cstring>

namespace panoair::feature {

namespace {

inline int Hamming256(const std::uint8_t* a, const std::uint8_t* b) {
  int distance = 0;
  for (int k = 0; k < 4; ++k) {
    std::uint64_t x, y;
    std::memcpy(&x, a + 8 * k, 8);
    std::memcpy(&y, b + 8 * k, 8);
    distance += std::popcount(x ^ y);
  }
  return distance;
}

}  // namespace

// Built twice, the hardware-popcount clone chosen at load time where the CPU has it: the
// portable bit-trick popcount is several times slower and dominates brute-force matching.
__attribute__((target_clones("popcnt", "default"))) int HammingDistance256(const std::uint8_t* a,
                                                                           const std::uint8_t* b) {
  return Hamming256(a, b);
}

// Here the loop sits inside the cloned function so the dispatch is paid once per row, not per
// pair.
__attribute__((target_clones("popcnt", "default"))) void HammingDistances256(
    const std::uint8_t* query, const std::uint8_t* train, std::size_t stride, int n, float* out) {
  for (int j = 0; j < n; ++j) out[j] = static_cast<float>(Hamming256(query, train + j * stride));
}

float L2Distance(const float* a, const float* b, int dims) {
  float sum = 0.f;
  for (int k = 0; k < dims; ++k) {
    const float d = a[k] - b[k];
    sum += d * d;
  }
  return std::sqrt(sum);
}

// Cloned as well: projection search and landmark upkeep call this once per pair. ORB is
// tested first, without LayoutOf's out-of-line switch, as it is the common case.
__attribute__((target_clones("popcnt", "default"))) float DescriptorDistance(
    const cv::Mat& a, int i, const cv::Mat& b, int j, DescriptorType type) {
  if (type == DescriptorType::kOrb || LayoutOf(type).binary) {
    return static_cast<float>(Hamming256(a.ptr<std::uint8_t>(i), b.ptr<std::uint8_t>(j)));
  }
  return L2Distance(a.ptr<float>(i), b.ptr<float>(j), LayoutOf(type).cols);
}

}  // namespace panoair::feature
