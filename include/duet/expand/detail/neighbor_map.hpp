#pragma once

/// @file
/// @brief The machinery shared by duet::KnnExpander and duet::NeighborProjector.

#include <duet/core/detail/archive.hpp>
#include <duet/core/detail/kd_tree.hpp>
#include <duet/core/detail/neighbor_cache.hpp>
#include <duet/core/detail/reconstruction_weights.hpp>
#include <duet/core/error.hpp>
#include <duet/core/recording.hpp>

#include <cmath>
#include <memory>
#include <string>
#include <utility>

namespace duet::detail {

/// Settings of a NeighborMap; the public classes' Params carry the same fields.
struct NeighborMapSettings {
  Index k;
  Scalar regularization;
  int refinements;
  Index cache;
};

/// Checks the settings and throws InvalidArgument naming `owner`'s field.
inline void validate_settings(const NeighborMapSettings& s, const char* owner) {
  const std::string where = message(owner, "::", owner);
  require(s.k >= 1, where.c_str(), "Params::k is ", s.k, " (expected at least 1)");
  require(std::isfinite(s.regularization) && s.regularization > 0.0, where.c_str(),
          "Params::regularization is ", s.regularization, " (expected a positive number)");
  require(s.refinements >= 0 && s.refinements <= 16, where.c_str(),
          "Params::refinements is ", s.refinements, " (expected 0 to 16)");
  require(s.cache >= 0, where.c_str(), "Params::cache is ", s.cache,
          " (expected 0 to disable it, or a candidate count)");
}

/// A learned map from "source" points to "target" frames by k nearest source neighbours and
/// their reconstruction weights: target = Σ wⱼ·targetⱼ. Immutable after fit; copies share
/// the learned index.
class NeighborMap {
 public:
  /// Per-stream state: the warm-started search and the weight scratch.
  struct State {
    NeighborCache cache;    ///< neighbours of the last query
    WeightScratch scratch;  ///< reconstruction weight workspace
    Vector weights;         ///< the last query's k weights
  };

  /// Learns from matching columns of `source` (s×N) and `target` (t×N).
  void fit(FramesIn source, FramesIn target, const NeighborMapSettings& settings,
           const char* owner, const char* source_name, const char* target_name) {
    const std::string where = message(owner, "::fit");
    require_frames(source, where.c_str(), source_name);
    require_frames(target, where.c_str(), target_name);
    require(source.cols() == target.cols(), where.c_str(), source_name, " has ", source.cols(),
            " points and ", target_name, " ", target.cols(),
            " (expected the same number of columns)");
    require(settings.k <= source.cols(), where.c_str(), "Params::k is ", settings.k,
            " but there are only ", source.cols(), " training points (expected k <= ",
            source.cols(), ")");
    auto data = std::make_shared<Data>(Matrix(source), Matrix(target));
    kernel_ = kernel_for(source.rows(), std::make_integer_sequence<int, max_tree_dimension>{});
    data_ = std::move(data);
    settings_ = settings;
  }

  /// @return whether fit() has run.
  [[nodiscard]] bool fitted() const noexcept { return data_ != nullptr; }
  /// @return the source dimension (0 before fit).
  [[nodiscard]] Index source_dimension() const noexcept {
    return data_ ? data_->index.dimension() : 0;
  }
  /// @return the target dimension (0 before fit).
  [[nodiscard]] Index target_dimension() const noexcept {
    return data_ ? data_->target.rows() : 0;
  }
  /// @return the number of training points (0 before fit).
  [[nodiscard]] Index size() const noexcept { return data_ ? data_->index.size() : 0; }
  /// @return the source points, one per column.
  [[nodiscard]] const Matrix& source() const noexcept { return data_->index.points(); }
  /// @return the target frames, one per column.
  [[nodiscard]] const Matrix& target() const noexcept { return data_->target; }
  /// @return whether queries search a kd-tree (false: brute-force scan).
  [[nodiscard]] bool uses_tree() const noexcept { return data_ && data_->index.uses_tree(); }

  /// Makes a state sized for this map (allocates).
  [[nodiscard]] State initial_state() const {
    const Index d = source_dimension();
    const Index k = settings_.k;
    const Index capacity = settings_.cache > 0 ? std::max(settings_.cache, k) : k;
    return State{NeighborCache(d, k, capacity), WeightScratch(d, k), Vector::Zero(k)};
  }

  /// Forgets the previous query.
  void reset(State& state) const noexcept { state.cache.clear(); }

  /// Writes the target frame for the source point `query`.
  /// @rtsafe
  void map(State& state, FrameIn query, FrameOut out) const noexcept {
    kernel_(*this, state, query, out);
  }

  /// Writes or reads the training points; reading rebuilds the search index from them, in
  /// the same order, so the loaded map finds the same neighbours bit for bit.
  template <class Archive>
  void serialize(Archive& ar, const NeighborMapSettings& settings, const char* owner) {
    bool has = fitted();
    ar(has);
    if constexpr (Archive::loading) {
      data_.reset();
      settings_ = settings;
      kernel_ = &map_with<0>;
      if (!has) return;
      Matrix source, target;
      ar(source, target);
      ar.check(source.rows() > 0 && target.rows() > 0 && source.cols() == target.cols() &&
                   settings.k <= source.cols(),
               owner, " holds ", source.rows(), "×", source.cols(), " points and ",
               target.rows(), "×", target.cols(), " targets with Params::k = ", settings.k,
               " (expected as many columns of each, at least k)");
      ar.check(settings.cache <= (Index{1} << 24), owner, "'s Params::cache is ",
               settings.cache, " (expected at most 2^24 in a model file)");
      ar.validate([&] { fit(source, target, settings, owner, "points", "targets"); });
    } else {
      if (has) ar(source(), target());
    }
  }

 private:
  using Kernel = void (*)(const NeighborMap&, State&, FrameIn, FrameOut) noexcept;

  // The query path with the source dimension fixed at compile time (0: read at run time),
  // so the distance and Gram loops over it unroll.
  template <int Dim>
  static void map_with(const NeighborMap& self, State& state, FrameIn query,
                       FrameOut out) noexcept {
    const Index k = self.settings_.k;
    if (self.settings_.cache == 0) state.cache.clear();
    search_near<Dim>(self.data_->index, query.data(), k, state.cache);
    reconstruction_weights<Dim>(self.data_->index.points(), state.cache.best.data(),
                                state.cache.best_squared.data(), k, query.data(),
                                self.settings_.regularization, self.settings_.refinements,
                                state.scratch, state.weights.data());
    out.setZero();
    for (Index j = 0; j < k; ++j)
      out.noalias() += state.weights[j] * self.data_->target.col(state.cache.best[j]);
  }

  template <int... Dims>
  static Kernel kernel_for(Index dimension, std::integer_sequence<int, Dims...>) noexcept {
    Kernel chosen = &map_with<0>;
    ((dimension == Dims + 1 ? (chosen = &map_with<Dims + 1>, 0) : 0), ...);
    return chosen;
  }

  struct Data {
    Data(Matrix source, Matrix t) : index(std::move(source)), target(std::move(t)) {}
    KnnIndex index;
    Matrix target;
  };
  std::shared_ptr<const Data> data_;
  NeighborMapSettings settings_{};
  Kernel kernel_ = &map_with<0>;
};

}  // namespace duet::detail
