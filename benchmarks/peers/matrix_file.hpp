#pragma once

// The matrix files the peer tools share with their Python scripts: two little-endian int64
// (rows, columns) and then the values as little-endian float64, column after column
// (numpy: np.fromfile then reshape in 'F' order).

#include <duet/core/error.hpp>
#include <duet/core/types.hpp>

#include <sys/resource.h>

#include <cstdint>
#include <fstream>
#include <string>

namespace peers {

inline void write_matrix(const std::string& path, const duet::Matrix& m) {
  std::ofstream out(path, std::ios::binary);
  const std::int64_t shape[2] = {m.rows(), m.cols()};
  out.write(reinterpret_cast<const char*>(shape), sizeof shape);
  out.write(reinterpret_cast<const char*>(m.data()),
            static_cast<std::streamsize>(sizeof(double) * static_cast<std::size_t>(m.size())));
  if (!out) throw duet::Error("cannot write " + path);
}

inline duet::Matrix read_matrix(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::int64_t shape[2] = {0, 0};
  in.read(reinterpret_cast<char*>(shape), sizeof shape);
  if (!in || shape[0] <= 0 || shape[1] <= 0 || shape[0] > (1 << 20) || shape[1] > (1 << 26))
    throw duet::FormatError(path + ": not a matrix file (bad header)");
  duet::Matrix m(shape[0], shape[1]);
  in.read(reinterpret_cast<char*>(m.data()),
          static_cast<std::streamsize>(sizeof(double) * static_cast<std::size_t>(m.size())));
  if (!in) throw duet::FormatError(path + ": truncated");
  return m;
}

/// Peak resident memory of this process in MiB.
inline double peak_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // Linux reports KiB
}

}  // namespace peers
