#pragma once

/// @file
/// @brief duet::Exaggeration: moves posture-space points away from a centre (thesis 5.1.4).

#include <duet/core/detail/archive.hpp>
#include <duet/core/error.hpp>
#include <duet/core/recording.hpp>
#include <duet/core/types.hpp>
#include <duet/filter/filter.hpp>

#include <cmath>
#include <string_view>
#include <utility>

namespace duet {

/// @brief Magnifies a low-dimensional trajectory about a centre: every point p becomes
/// c + factor·(p − c) (a posture filter, thesis 5.1.4).
///
/// Ben Amor observed that exaggerated postures lie at the edges of a PCA posture space; the
/// thesis's "magnification filter" moves the responder's points there, so the character
/// "moves its arms higher and crouches lower". Every point's distance from the centre is
/// multiplied by exactly `factor` (> 1 exaggerates, < 1 calms), and its direction from the
/// centre is kept. With an empty `centre` the centre is the trajectory's mean, which the
/// filter therefore leaves where it is.
///
/// In duet::InteractionModel::learn (duet::ModelFilters::posture) the filter acts on the
/// responder's embedding before the mapper is fitted, while the expander keeps the unfiltered
/// embedding, so the exaggerated points the mapper produces lie beyond the recorded postures
/// and the expander extrapolates to them.
///
/// @par Complexity
/// apply: O(d·T).
/// @ingroup filters
class Exaggeration : public Pipeable {
 public:
  /// @brief Settings; all fields have valid defaults.
  struct Params {
    double factor = 1.5;  ///< magnification, finite and > 0 (1 = identity)
    Vector centre = {};   ///< the fixed point; empty = the trajectory's mean
  };

  /// @brief A magnification by 1.5 about the mean.
  Exaggeration() = default;

  /// @brief Validates and keeps the settings.
  /// @param params the settings
  /// @throws duet::InvalidArgument naming the bad field
  explicit Exaggeration(Params params) : params_(std::move(params)) {
    detail::require(std::isfinite(params_.factor) && params_.factor > 0.0,
                    "Exaggeration::Exaggeration", "Params::factor is ", params_.factor,
                    " (expected a finite value > 0)");
    detail::require(params_.centre.allFinite(), "Exaggeration::Exaggeration",
                    "Params::centre holds NaN or Inf (expected finite values, or empty for "
                    "the mean)");
  }

  /// @brief Magnifies the points about the centre.
  /// @param points d×T points, one column per frame (finite, at least one)
  /// @return c + factor·(p − c) for every column p
  /// @throws duet::InvalidArgument for empty or non-finite points, or a centre whose size is
  ///         not d
  [[nodiscard]] Matrix apply(const Matrix& points) const {
    constexpr const char* where = "Exaggeration::apply";
    detail::require_frames(points, where, "points");
    detail::require(params_.centre.size() == 0 || params_.centre.size() == points.rows(),
                    where, "Params::centre has ", params_.centre.size(), " values but the points have ",
                    points.rows(), " dimensions (expected the same, or an empty centre)");
    const Vector centre =
        params_.centre.size() == 0 ? Vector(points.rowwise().mean()) : params_.centre;
    Matrix out(points.rows(), points.cols());
    for (Index t = 0; t < points.cols(); ++t)
      for (Index i = 0; i < points.rows(); ++i)
        out(i, t) = centre[i] + params_.factor * (points(i, t) - centre[i]);
    return out;
  }

  /// @return the settings.
  [[nodiscard]] const Params& params() const noexcept { return params_; }

  /// @cond internal
  static constexpr std::string_view serial_name = "Exaggeration";  // @ref page_model_files
  // The settings (an empty centre is the 0×1 vector); reading rebuilds the filter through its
  // constructor.
  template <class Archive>
  void serialize(Archive& ar) {
    ar(params_.factor, params_.centre);
    if constexpr (Archive::loading) ar.validate([&] { *this = Exaggeration(std::move(params_)); });
  }
  /// @endcond

 private:
  Params params_{};
};

static_assert(PostureFilter<Exaggeration>);

}  // namespace duet
