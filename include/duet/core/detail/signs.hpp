#pragma once

// The sign convention of every eigenvector duet returns (Pca's components, Lle's and
// Isomap's embedding rows): the entry of largest magnitude is positive, the first such entry
// when several tie, so the same data always gives the same signs.

#include <duet/core/types.hpp>

#include <cmath>

namespace duet::detail {

/// Flips the vector expression `v` (a column, a row, a segment) so that its entry of largest
/// magnitude (the first, among equals) is positive.
template <class V>
void fix_sign(V&& v) {
  Index largest = 0;
  for (Index i = 1; i < v.size(); ++i)
    if (std::abs(v[i]) > std::abs(v[largest])) largest = i;
  if (v[largest] < 0.0) v *= -1.0;
}

}  // namespace duet::detail
