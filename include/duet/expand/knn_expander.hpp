#pragma once

/// @file
/// @brief duet::KnnExpander: from a low-dimensional posture point back to a full frame.

#include <duet/core/detail/archive.hpp>
#include <duet/core/concepts.hpp>
#include <duet/expand/detail/neighbor_map.hpp>

namespace duet {

/// @defgroup expanders Expanders
/// @brief From low-dimensional posture points back to full frames (duet::Expander).

/// @brief Expands a low-dimensional point to a full frame by its k nearest training points.
///
/// `fit(low, high)` keeps the responder's training points in a kd-tree over their
/// low-dimensional coordinates. `expand(state, y, x)` finds the k nearest training points
/// to `y`, computes reconstruction weights that sum to one and reproduce `y` from those
/// neighbours as closely as the regulariser allows (the regularised local Gram system of
/// LLE), and writes x = Σ wⱼ·highⱼ, the same weights applied to the neighbours' frames
/// (thesis 3.3). A query equal to a training point returns that point's frame.
///
/// @par The regulariser and refinement
/// The weights solve (C + r·I)·u = 1, w = u / Σu, with C the neighbours' local Gram matrix
/// and r = `regularization`·trace(C): scikit-learn's and Roweis & Saul's choice, with the same
/// default 1e-3. The regulariser biases the reconstruction of y by O(r), so even points of a
/// flat manifold come back only to about 1e-3 of the neighbourhood's size. `refinements`
/// iterated-Tikhonov steps remove that bias where the neighbourhood spans the query (five
/// steps reconstruct a noiseless linear manifold to about 1e-11). They are off by default
/// because posture trajectories are noisy curves: a live query off the curve would be
/// chased through the neighbourhood's noise directions. In duet's test of that case
/// (tests/unit/expand/knn_expander_test.cpp) five refinements raise the worst expansion error
/// by more than half.
///
/// The search is exact and warm-started: the state caches the `Params::cache` nearest points
/// to an earlier query and answers from them whenever a distance bound proves that no other
/// point can be nearer; a query that moves along a trajectory rarely needs the tree.
///
/// @par Real-time notes
/// Dimensions 1–16 are searched by a fixed-dimension nanoflann kd-tree, which allocates
/// nothing; above 16 the search is an exact, allocation-free brute-force scan (O(N·d) per
/// query). `expand` and `reset` allocate nothing and throw nothing.
///
/// @par Complexity
/// fit: O(N log N). expand: O(C·d + k²·(d + k)) when the cache answers, plus a tree search
/// (about O(log N + C)) when it does not.
///
/// @par References
/// Roweis & Saul, "Nonlinear dimensionality reduction by locally linear embedding",
/// Science 290, 2000 (reconstruction weights); the thesis, chapter 3.3 (posture expansion).
/// @ingroup expanders
class KnnExpander {
 public:
  /// @brief Settings; all fields have valid defaults.
  struct Params {
    Index k = 8;                  ///< neighbours per query, ≥ 1 and ≤ the training points
    Scalar regularization = 1e-3; ///< r = regularization·trace(C) added to the Gram diagonal, > 0
    int refinements = 0;          ///< iterated-Tikhonov steps that remove the regulariser's bias, 0–16
    Index cache = 32;             ///< candidates kept around the last query; 0 searches the tree every time
  };

  /// @brief Per-stream search state and scratch; make it with initial_state().
  using State = detail::NeighborMap::State;

  KnnExpander() = default;
  /// @brief Validates and keeps the settings.
  /// @param params the settings
  /// @throws duet::InvalidArgument naming the bad field
  explicit KnnExpander(const Params& params) : params_(params) {
    detail::validate_settings(settings(), "KnnExpander");
  }

  /// @brief Learns from matching columns of low-dimensional points and frames.
  /// @param low d×N low-dimensional training points
  /// @param high D×N frames, column j belonging to point j
  /// @throws duet::InvalidArgument for empty, non-finite or mismatched input, or k > N
  void fit(FramesIn low, FramesIn high) {
    map_.fit(low, high, settings(), "KnnExpander", "low-dimensional points", "frames");
  }

  /// @return a state for one stream (allocates).
  [[nodiscard]] State initial_state() const { return map_.initial_state(); }
  /// @brief Forgets the previous query of a stream.
  /// @param state the stream's state
  /// @rtsafe
  void reset(State& state) const noexcept { map_.reset(state); }

  /// @brief Writes the frame for a low-dimensional point.
  /// @param state the stream's state, from initial_state()
  /// @param y the low-dimensional point (input_dimension() values)
  /// @param x the frame to write (output_dimension() values)
  /// @pre fitted; `y.size() == input_dimension()`, `x.size() == output_dimension()`
  /// @rtsafe
  void expand(State& state, FrameIn y, FrameOut x) const noexcept { map_.map(state, y, x); }

  /// @return the low-dimensional input size d (0 before fit).
  [[nodiscard]] Index input_dimension() const noexcept { return map_.source_dimension(); }
  /// @return the frame size D (0 before fit).
  [[nodiscard]] Index output_dimension() const noexcept { return map_.target_dimension(); }
  /// @return the number of training points (0 before fit).
  [[nodiscard]] Index size() const noexcept { return map_.size(); }
  /// @return the settings.
  [[nodiscard]] const Params& params() const noexcept { return params_; }

  /// @cond internal
  static constexpr std::string_view serial_name = "KnnExpander";  // @ref page_model_files
  template <class Archive>
  void serialize(Archive& ar) {
    ar(params_.k, params_.regularization, params_.refinements, params_.cache);
    ar.validate([&] { KnnExpander check(params_); });
    map_.serialize(ar, settings(), "KnnExpander");
  }
  /// @endcond

 private:
  [[nodiscard]] detail::NeighborMapSettings settings() const noexcept {
    return {params_.k, params_.regularization, params_.refinements, params_.cache};
  }
  Params params_{};
  detail::NeighborMap map_;
};

static_assert(Expander<KnnExpander>);

}  // namespace duet
