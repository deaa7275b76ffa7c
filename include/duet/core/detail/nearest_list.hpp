#pragma once

/// @file
/// @brief detail::insert_nearest: the sorted list of the k nearest candidates so far, kept in
/// caller-owned buffers (no allocation), shared by the kd-tree, the neighbour cache and
/// duet::PhaseMapper's nearest-neighbour blend.

#include <duet/core/types.hpp>

namespace duet::detail {

/// Offers a candidate to a sorted list of the `k` nearest so far (`count` of them filled):
/// inserts it in ascending order of squared distance, dropping the farthest when full.
/// Equal distances keep the earlier candidate first. Returns the new count.
inline Index insert_nearest(Index candidate, Scalar squared_distance, Index k, Index count,
                            Index* indices, Scalar* squared) noexcept {
  if (count == k && !(squared_distance < squared[k - 1])) return count;
  Index j = count < k ? count++ : k - 1;
  for (; j > 0 && squared[j - 1] > squared_distance; --j) {
    squared[j] = squared[j - 1];
    indices[j] = indices[j - 1];
  }
  squared[j] = squared_distance;
  indices[j] = candidate;
  return count;
}

}  // namespace duet::detail
