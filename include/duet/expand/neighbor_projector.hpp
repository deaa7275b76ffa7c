#pragma once

/// @file
/// @brief duet::NeighborProjector: projects unseen frames into a learned embedding.

#include <duet/core/detail/archive.hpp>
#include <duet/core/types.hpp>
#include <duet/expand/detail/neighbor_map.hpp>

namespace duet {

/// @brief Projects frames into a learned low-dimensional embedding by their k nearest
/// training frames.
///
/// For reducers without their own out-of-sample map (LLE, Isomap, Manifold Sculpting), the
/// thesis (4.5) projects a new frame with the expander's method run from high to low
/// dimension: the k nearest training frames, reconstruction weights from the regularised
/// local Gram system, and y = Σ wⱼ·embeddingⱼ. duet::InteractionModel uses it automatically
/// for a reducer that is not a duet::OutOfSampleReducer.
///
/// Frames of up to 16 channels are searched by a fixed-dimension kd-tree; wider frames by an
/// exact, allocation-free brute-force scan, O(N·D) per query. The default does no weight
/// refinement: a frame rarely lies in its neighbours' affine hull, and refining would only
/// weaken the regulariser (see duet::KnnExpander::Params).
/// @ingroup expanders
class NeighborProjector {
 public:
  /// @brief Settings; all fields have valid defaults.
  struct Params {
    Index k = 8;                  ///< neighbours per query, ≥ 1 and ≤ the training frames
    Scalar regularization = 1e-3; ///< r = regularization·trace(C) added to the Gram diagonal, > 0
    int refinements = 0;          ///< iterated-Tikhonov steps, 0–16
    Index cache = 32;             ///< candidates kept around the last query; 0 disables
  };

  /// @brief Per-stream search state and scratch; make it with initial_state().
  using State = detail::NeighborMap::State;

  NeighborProjector() = default;
  /// @brief Validates and keeps the settings.
  /// @param params the settings
  /// @throws duet::InvalidArgument naming the bad field
  explicit NeighborProjector(const Params& params) : params_(params) {
    detail::validate_settings(settings(), "NeighborProjector");
  }

  /// @brief Learns from training frames and their embedding.
  /// @param frames D×N training frames
  /// @param embedding d×N low-dimensional points, column j belonging to frame j
  /// @throws duet::InvalidArgument for empty, non-finite or mismatched input, or k > N
  void fit(FramesIn frames, FramesIn embedding) {
    map_.fit(frames, embedding, settings(), "NeighborProjector", "frames", "embedding");
  }

  /// @return a state for one stream (allocates).
  [[nodiscard]] State initial_state() const { return map_.initial_state(); }
  /// @brief Forgets the previous query of a stream.
  /// @param state the stream's state
  /// @rtsafe
  void reset(State& state) const noexcept { map_.reset(state); }

  /// @brief Writes the low-dimensional point of a frame.
  /// @param state the stream's state, from initial_state()
  /// @param x the frame (input_dimension() values)
  /// @param y the point to write (dimension() values)
  /// @rtsafe
  void project(State& state, FrameIn x, FrameOut y) const noexcept { map_.map(state, x, y); }

  /// @return the frame size D (0 before fit).
  [[nodiscard]] Index input_dimension() const noexcept { return map_.source_dimension(); }
  /// @return the embedding dimension d (0 before fit).
  [[nodiscard]] Index dimension() const noexcept { return map_.target_dimension(); }
  /// @return the settings.
  [[nodiscard]] const Params& params() const noexcept { return params_; }

  /// @cond internal
  static constexpr std::string_view serial_name = "NeighborProjector";  // @ref page_model_files
  template <class Archive>
  void serialize(Archive& ar) {
    ar(params_.k, params_.regularization, params_.refinements, params_.cache);
    ar.validate([&] { NeighborProjector check(params_); });
    map_.serialize(ar, settings(), "NeighborProjector");
  }
  /// @endcond

 private:
  [[nodiscard]] detail::NeighborMapSettings settings() const noexcept {
    return {params_.k, params_.regularization, params_.refinements, params_.cache};
  }
  Params params_{};
  detail::NeighborMap map_;
};

}  // namespace duet
