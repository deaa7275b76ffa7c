#pragma once

// Test-only: a duet::Reducer without its own out-of-sample map (Pca with `project`
// hidden), so an InteractionModel over it projects user frames through NeighborProjector.

#include <duet/reduce/pca.hpp>

namespace support {

class ProjectionFreePca {
 public:
  void fit(duet::FramesIn frames) { pca_.fit(frames); }
  [[nodiscard]] const duet::Matrix& embedding() const { return pca_.embedding(); }
  [[nodiscard]] duet::Index dimension() const noexcept { return pca_.dimension(); }
  [[nodiscard]] duet::Index input_dimension() const noexcept { return pca_.input_dimension(); }

 private:
  duet::Pca pca_;
};
static_assert(duet::Reducer<ProjectionFreePca> && !duet::OutOfSampleReducer<ProjectionFreePca>);

}  // namespace support
