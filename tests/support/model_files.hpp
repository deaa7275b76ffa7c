#pragma once

// What the model-file tests share: bit-for-bit comparison, a checked round trip, and
// patching a file's bytes (with its checksum repaired, so the patched field's own check is the
// one that fires).

#include <duet/core/detail/archive.hpp>
#include <duet/core/types.hpp>
#include <duet/model/serialization.hpp>

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

namespace support {

using Bytes = std::vector<std::uint8_t>;

/// Bit-for-bit equality of two matrices (EXPECT_EQ on Eigen compares values; memcmp also
/// tells -0.0 from 0.0 and one NaN payload from another).
inline ::testing::AssertionResult same_bits(const duet::Matrix& a, const duet::Matrix& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols())
    return ::testing::AssertionFailure() << a.rows() << "×" << a.cols() << " vs " << b.rows()
                                         << "×" << b.cols();
  if (a.size() > 0 &&
      std::memcmp(a.data(), b.data(), static_cast<std::size_t>(a.size()) * sizeof(double)) != 0)
    return ::testing::AssertionFailure() << "the bits differ";
  return ::testing::AssertionSuccess();
}

/// Writes, reads back, and checks that the reloaded object writes the same bytes.
template <class T>
T round_trip(const T& x) {
  const Bytes bytes = duet::to_bytes(x);
  T loaded = duet::from_bytes<T>(bytes);
  EXPECT_EQ(duet::to_bytes(loaded), bytes) << duet::detail::signature<T>();
  return loaded;
}

/// Writes `v` as 8 little-endian bytes at `at`.
inline void put_u64(Bytes& bytes, std::size_t at, std::uint64_t v) {
  for (int i = 0; i < 8; ++i)
    bytes[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v >> (8 * i));
}

/// The 8 little-endian bytes at `at`.
inline std::uint64_t get_u64(const Bytes& bytes, std::size_t at) {
  std::uint64_t w = 0;
  for (int i = 0; i < 8; ++i)
    w |= static_cast<std::uint64_t>(bytes[at + static_cast<std::size_t>(i)]) << (8 * i);
  return w;
}

/// Offset of the first 8 bytes spelling `v` (little-endian), or npos.
inline std::size_t find_u64(const Bytes& bytes, std::uint64_t v) {
  for (std::size_t at = 0; at + 8 <= bytes.size(); ++at)
    if (get_u64(bytes, at) == v) return at;
  return std::string::npos;
}

/// The checksum over everything before it, recomputed after a test patches a field.
inline void rechecksum(Bytes& bytes) {
  put_u64(bytes, bytes.size() - 8,
          duet::detail::fnv1a64(std::span<const std::uint8_t>(bytes).first(bytes.size() - 8)));
}

}  // namespace support
