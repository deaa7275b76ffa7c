#pragma once

/// @file
/// @brief Causal smoothing frame filters: duet::MovingMean and the 1€ filter duet::OneEuro.

#include <duet/core/detail/archive.hpp>
#include <duet/core/error.hpp>
#include <duet/core/types.hpp>
#include <duet/filter/filter.hpp>

#include <cmath>
#include <numbers>

namespace duet {

/// @brief The mean of the last `window` frames, per channel (a causal frame filter).
///
/// Frame t becomes (x[t−n+1] + … + x[t]) / n with n = min(window, frames seen since reset()),
/// so at the start of a take the mean covers the frames seen so far. The sum runs from the
/// oldest frame to the newest, so the result equals the direct mean computed in that order,
/// bit for bit. It is the filter behind duet::SessionParams::smoothing (the thesis used a
/// window of 16 frames on the user's input, 7.1), here usable anywhere a frame filter goes.
///
/// @par Complexity
/// apply: O(D·window) for D channels; no allocation. Memory: D×window values.
/// @ingroup filters
class MovingMean : public Pipeable {
 public:
  /// @brief Settings; all fields have valid defaults.
  struct Params {
    Index window = 5;  ///< frames averaged, ≥ 1 (1 = identity)
  };

  /// @brief A mean over 5 frames.
  MovingMean() = default;

  /// @brief Validates and keeps the settings.
  /// @param params the settings
  /// @throws duet::InvalidArgument naming the bad field
  explicit MovingMean(const Params& params) : params_(params) {
    detail::require(params.window >= 1, "MovingMean::MovingMean", "Params::window is ",
                    params.window, " (expected at least 1)");
  }

  /// @brief Sizes the history for frames of `dim` values and starts a new take.
  /// @param dim the frame size, ≥ 1
  /// @throws duet::InvalidArgument if `dim` is below 1
  void prepare(Index dim) {
    detail::require(dim >= 1, "MovingMean::prepare", "frame size is ", dim,
                    " (expected at least 1 channel)");
    history_ = Matrix::Zero(dim, params_.window);
    reset();
  }

  /// @brief Forgets every frame seen. @rtsafe
  void reset() noexcept {
    seen_ = 0;
    next_ = 0;
  }

  /// @brief Replaces a frame by the mean of it and the frames before it.
  /// @param x a frame of the prepared size
  /// @pre prepare(x.size()) has succeeded
  /// @rtsafe
  void apply(FrameOut x) noexcept {
    const Index w = history_.cols();
    history_.col(next_) = x;
    next_ = next_ + 1 == w ? 0 : next_ + 1;
    if (seen_ < w) ++seen_;
    const Index oldest = seen_ < w ? 0 : next_;
    const double n = static_cast<double>(seen_);
    for (Index c = 0; c < history_.rows(); ++c) {
      double sum = 0.0;
      Index i = oldest;
      for (Index k = 0; k < seen_; ++k) {
        sum += history_(c, i);
        i = i + 1 == w ? 0 : i + 1;
      }
      x[c] = sum / n;
    }
  }

  /// @return the settings.
  [[nodiscard]] const Params& params() const noexcept { return params_; }

  /// @cond internal
  static constexpr std::string_view serial_name = "MovingMean";  // @ref page_model_files
  // The settings only; reading rebuilds the filter (prepare() sizes its state).
  template <class Archive>
  void serialize(Archive& ar) {
    ar(params_.window);
    ar.check(params_.window <= (Index{1} << 20), "MovingMean's Params::window is ",
             params_.window, " (expected at most 2^20 frames in a model file)");
    if constexpr (Archive::loading) ar.validate([&] { *this = MovingMean(params_); });
  }
  /// @endcond

 private:
  Params params_{};
  Matrix history_;
  Index seen_ = 0, next_ = 0;
};

static_assert(FrameFilter<MovingMean>);

/// @brief The 1€ filter: a first-order low-pass per channel whose cutoff rises with the
/// signal's speed, so slow movements lose their jitter and fast ones keep little lag.
///
/// With rate r (frames per second) and a cutoff f, the smoothing factor is
/// α(f) = 1 / (1 + r / (2π·f)). Per channel, the first frame after reset() passes unchanged
/// (x̂ = x, derivative estimate 0); after it, for a frame x:
///
///     dx   = (x − x̂_prev) · r                       speed against the last output
///     edx  = edx_prev + α(derivative_cutoff_hz) · (dx − edx_prev)
///     f    = min_cutoff_hz + beta · |edx|
///     x̂    = x̂_prev + α(f) · (x − x̂_prev)
///
/// With beta = 0 it is the plain exponential low-pass with α(min_cutoff_hz). On a ramp of
/// speed v it settles at a constant lag e (x − x̂) that solves
/// 2π·e·(min_cutoff_hz + beta·(v + e·r)) = v: v / (2π·min_cutoff_hz) at beta = 0, less for
/// any beta > 0. A constant signal passes unchanged. The speed is taken against the previous
/// *output*, as the authors' current reference implementation does
/// (github.com/casiez/OneEuroFilter).
///
/// @par References
/// G. Casiez, N. Roussel, D. Vogel, "1€ filter: a simple speed-based low-pass filter for noisy
/// input in interactive systems", CHI 2012, pp. 2527–2530.
/// @par Complexity
/// apply: O(D) for D channels; no allocation.
/// @ingroup filters
class OneEuro : public Pipeable {
 public:
  /// @brief Settings; all fields have valid defaults.
  struct Params {
    double rate_hz = 20.0;              ///< frames per second, > 0 (the thesis's 20 Hz)
    double min_cutoff_hz = 1.0;         ///< cutoff at rest, > 0 (lower: less jitter, more lag)
    double beta = 0.0;                  ///< cutoff gain per unit of speed, ≥ 0 (higher: less lag)
    double derivative_cutoff_hz = 1.0;  ///< cutoff of the speed estimate, > 0
  };

  /// @brief A 1 Hz low-pass at 20 frames per second.
  OneEuro() : OneEuro(Params{}) {}

  /// @brief Validates and keeps the settings.
  /// @param params the settings
  /// @throws duet::InvalidArgument naming the bad field
  explicit OneEuro(const Params& params) : params_(params) {
    constexpr const char* where = "OneEuro::OneEuro";
    detail::require(std::isfinite(params.rate_hz) && params.rate_hz > 0.0, where,
                    "Params::rate_hz is ", params.rate_hz, " (expected a finite value > 0)");
    detail::require(std::isfinite(params.min_cutoff_hz) && params.min_cutoff_hz > 0.0, where,
                    "Params::min_cutoff_hz is ", params.min_cutoff_hz,
                    " (expected a finite value > 0)");
    detail::require(std::isfinite(params.beta) && params.beta >= 0.0, where, "Params::beta is ",
                    params.beta, " (expected a finite value >= 0)");
    detail::require(std::isfinite(params.derivative_cutoff_hz) &&
                        params.derivative_cutoff_hz > 0.0,
                    where, "Params::derivative_cutoff_hz is ", params.derivative_cutoff_hz,
                    " (expected a finite value > 0)");
    derivative_alpha_ = alpha(params.derivative_cutoff_hz);
  }

  /// @brief The smoothing factor of a first-order low-pass at this filter's rate.
  /// @param cutoff_hz the cutoff, > 0
  /// @return 1 / (1 + rate_hz / (2π·cutoff_hz)), in (0, 1)
  /// @rtsafe
  [[nodiscard]] double alpha(double cutoff_hz) const noexcept {
    return 1.0 / (1.0 + params_.rate_hz / (2.0 * std::numbers::pi * cutoff_hz));
  }

  /// @brief Sizes the state for frames of `dim` values and starts a new take.
  /// @param dim the frame size, ≥ 1
  /// @throws duet::InvalidArgument if `dim` is below 1
  void prepare(Index dim) {
    detail::require(dim >= 1, "OneEuro::prepare", "frame size is ", dim,
                    " (expected at least 1 channel)");
    value_ = Vector::Zero(dim);
    derivative_ = Vector::Zero(dim);
    reset();
  }

  /// @brief Starts a new take: the next frame passes unchanged. @rtsafe
  void reset() noexcept { has_previous_ = false; }

  /// @brief Filters one frame in place.
  /// @param x a frame of the prepared size
  /// @pre prepare(x.size()) has succeeded
  /// @rtsafe
  void apply(FrameOut x) noexcept {
    const Index d = value_.size();
    if (!has_previous_) {
      for (Index c = 0; c < d; ++c) {
        value_[c] = x[c];
        derivative_[c] = 0.0;
      }
      has_previous_ = true;
      return;
    }
    for (Index c = 0; c < d; ++c) {
      const double dx = (x[c] - value_[c]) * params_.rate_hz;
      derivative_[c] += derivative_alpha_ * (dx - derivative_[c]);
      const double cutoff = params_.min_cutoff_hz + params_.beta * std::abs(derivative_[c]);
      value_[c] += alpha(cutoff) * (x[c] - value_[c]);
      x[c] = value_[c];
    }
  }

  /// @return the settings.
  [[nodiscard]] const Params& params() const noexcept { return params_; }

  /// @cond internal
  static constexpr std::string_view serial_name = "OneEuro";  // @ref page_model_files
  // The settings only; reading rebuilds the filter (prepare() sizes its state).
  template <class Archive>
  void serialize(Archive& ar) {
    ar(params_.rate_hz, params_.min_cutoff_hz, params_.beta, params_.derivative_cutoff_hz);
    if constexpr (Archive::loading) ar.validate([&] { *this = OneEuro(params_); });
  }
  /// @endcond

 private:
  Params params_;
  double derivative_alpha_ = 0.0;
  Vector value_, derivative_;
  bool has_previous_ = false;
};

static_assert(FrameFilter<OneEuro>);

}  // namespace duet
