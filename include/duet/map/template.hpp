#pragma once

/// @file
/// @brief duet::dtw and duet::Template: dynamic time warping, and one averaged template of an
/// interaction learned from several demonstrations (DTW barycenter averaging).

#include <duet/core/detail/archive.hpp>
#include <duet/core/error.hpp>
#include <duet/core/recording.hpp>
#include <duet/core/types.hpp>
#include <duet/map/detail/sequences.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <span>
#include <utility>
#include <vector>

namespace duet {

/// @brief The result of duet::dtw: the total cost and the warping path.
/// @ingroup mappers
struct DtwAlignment {
  /// Sum of the squared Euclidean distances along the path.
  double cost = 0.0;
  /// Matched (column of a, column of b) pairs from (0, 0) to (n − 1, m − 1); both indices
  /// never decrease and each pair moves one or both by one.
  std::vector<std::array<Index, 2>> path;
};

/// @brief Dynamic time warping between the columns of `a` (p×n) and `b` (p×m).
///
/// The local cost is the squared Euclidean distance between columns; the path starts at
/// (0, 0), ends at (n − 1, m − 1) and steps by (1, 0), (0, 1) or (1, 1). Among paths of equal
/// cost the backtrack prefers the diagonal step, then the step in `a`, so the result is
/// deterministic.
///
/// @param a p×n frames
/// @param b p×m frames
/// @return the cost and the path
/// @throws duet::InvalidArgument for an empty sequence, different row counts or non-finite
///         values
/// @par Complexity
/// O(n·m·p) time, O(n·m) memory.
/// @ingroup mappers
[[nodiscard]] inline DtwAlignment dtw(FramesIn a, FramesIn b) {
  detail::require(a.cols() > 0 && b.cols() > 0, "dtw", "sequences of ", a.cols(), " and ",
                  b.cols(), " frames (expected at least one each)");
  detail::require(a.rows() == b.rows(), "dtw", "sequences of ", a.rows(), " and ", b.rows(),
                  " channels (expected as many)");
  detail::require(a.allFinite() && b.allFinite(), "dtw", "a sequence holds NaN or Inf");
  const Index n = a.cols(), m = b.cols();
  constexpr double inf = std::numeric_limits<double>::infinity();
  // Accumulated cost, (n + 1)×(m + 1) with an infinite border, column-major by b's frame.
  Matrix acc = Matrix::Constant(n + 1, m + 1, inf);
  acc(0, 0) = 0.0;
  for (Index j = 1; j <= m; ++j)
    for (Index i = 1; i <= n; ++i) {
      const double local = (a.col(i - 1) - b.col(j - 1)).squaredNorm();
      acc(i, j) = local + std::min({acc(i - 1, j - 1), acc(i - 1, j), acc(i, j - 1)});
    }
  DtwAlignment out;
  out.cost = acc(n, m);
  Index i = n, j = m;
  while (true) {
    out.path.push_back({i - 1, j - 1});
    if (i == 1 && j == 1) break;
    const double diagonal = acc(i - 1, j - 1), up = acc(i - 1, j), left = acc(i, j - 1);
    if (diagonal <= up && diagonal <= left) {
      --i;
      --j;
    } else if (up <= left) {
      --i;
    } else {
      --j;
    }
  }
  std::reverse(out.path.begin(), out.path.end());
  return out;
}

/// @brief One template of an interaction: the user's and the responder's frames averaged over
/// several demonstrations after aligning them in time.
///
/// fit() averages the user sequences by DTW barycenter averaging (Petitjean et al. 2011): it
/// starts from the medoid sequence (the one with the smallest total DTW cost to the others),
/// resampled by linear interpolation to Params::resolution times its length (at least one
/// frame), then repeatedly aligns every sequence to the current average with duet::dtw and
/// replaces each template frame by the mean of the frames aligned to it, until the total cost
/// stops falling (by less than Params::tolerance, relatively) or after Params::iterations
/// further rounds. The template is then the mean of the frames aligned to each frame of that
/// last average (one more round; with Params::iterations = 0, the default, the mean of the
/// frames aligned to the medoid, which keeps the medoid's timing). On the HHI recordings more
/// rounds lower the DTW cost but make a template the live filter tracks less well: the
/// averaging squeezes the takes' pauses and the phase can stall (see @ref page_phase). A
/// coarser template (the default resolution 0.5: each template frame stands for about two
/// demonstration frames) averages more frames into each and, on the HHI recordings, answers
/// people it has not seen better than one at the medoid's full rate. The responder side is
/// carried along the user side's alignment: template frame s of the responder is the mean of
/// the responder frames at the user frames aligned to s. Each template frame also keeps the
/// variance of those frames, per channel, for both people.
///
/// Each demonstration's frames are also assigned one template frame each (state_paths()): the
/// rounded mean of the template frames its frame was matched to, which never decreases along
/// the demonstration; duet::PhaseMapper learns its transitions from them.
///
/// @par Complexity
/// O(S²·T²·p) for the medoid and O(I·S·T·N·p) for I rounds over S sequences of about T
/// frames and a template of N frames; O(T·N) memory per alignment.
/// @ingroup mappers
class Template {
 public:
  /// @brief Settings; all fields have valid defaults.
  struct Params {
    /// DBA rounds after the first, at most, ≥ 0 (0: one round from the medoid, which keeps
    /// the medoid's timing)
    Index iterations = 0;
    double tolerance = 1e-4;   ///< stop once the total cost falls by less than this share, ≥ 0
    /// template frames per frame of the medoid, in (0, 1] (1: the medoid's own rate)
    double resolution = 0.5;
  };

  Template() = default;
  /// @brief Validates and keeps the settings.
  /// @param params the settings
  /// @throws duet::InvalidArgument naming the bad field
  explicit Template(const Params& params) : params_(params) {
    detail::require(params.iterations >= 0, "Template::Template", "Params::iterations is ",
                    params.iterations, " (expected at least 0)");
    detail::require(std::isfinite(params.tolerance) && params.tolerance >= 0.0,
                    "Template::Template", "Params::tolerance is ", params.tolerance,
                    " (expected a finite value >= 0)");
    detail::require(std::isfinite(params.resolution) && params.resolution > 0.0 &&
                        params.resolution <= 1.0,
                    "Template::Template", "Params::resolution is ", params.resolution,
                    " (expected a value in (0, 1])");
  }

  /// @brief Learns the template from matching user and responder sequences.
  /// @param users p×Tᵢ user sequences, one per demonstration
  /// @param responders q×Tᵢ responder sequences, matching the users frame for frame
  /// @throws duet::InvalidArgument for no, mismatched or non-finite sequences
  void fit(std::span<const Matrix> users, std::span<const Matrix> responders) {
    detail::require_sequences(users, responders, "Template::fit");
    const std::size_t count = users.size();
    // The medoid: the smallest total DTW cost to the others.
    std::size_t medoid = 0;
    if (count > 1) {
      std::vector<double> total(count, 0.0);
      for (std::size_t a = 0; a < count; ++a)
        for (std::size_t b = a + 1; b < count; ++b) {
          const double c = dtw(users[a], users[b]).cost;
          total[a] += c;
          total[b] += c;
        }
      medoid = static_cast<std::size_t>(std::min_element(total.begin(), total.end()) -
                                        total.begin());
    }
    Matrix average = resampled(users[medoid], params_.resolution);
    std::vector<DtwAlignment> alignments(count);
    double previous = std::numeric_limits<double>::infinity();
    iterations_ = 0;
    while (true) {
      double cost = 0.0;
      for (std::size_t k = 0; k < count; ++k) {
        alignments[k] = dtw(average, users[k]);
        cost += alignments[k].cost;
      }
      const bool settled =
          std::isfinite(previous) && previous - cost <= params_.tolerance * previous;
      cost_ = cost;
      if (settled || iterations_ == params_.iterations) break;
      previous = cost;
      average = barycenter(users, alignments, average.cols());
      ++iterations_;
    }
    // The final statistics from the last alignments (to the current average).
    const Index n = average.cols();
    moments(users, alignments, n, user_mean_, user_variance_);
    moments(responders, alignments, n, responder_mean_, responder_variance_);
    paths_.assign(count, {});
    for (std::size_t k = 0; k < count; ++k) {
      std::vector<double> sum(static_cast<std::size_t>(users[k].cols()), 0.0);
      std::vector<double> matched(sum.size(), 0.0);
      for (const auto& [s, t] : alignments[k].path) {
        sum[static_cast<std::size_t>(t)] += static_cast<double>(s);
        matched[static_cast<std::size_t>(t)] += 1.0;
      }
      paths_[k].resize(sum.size());
      for (std::size_t t = 0; t < sum.size(); ++t)
        paths_[k][t] = static_cast<Index>(std::lround(sum[t] / matched[t]));
    }
  }

  /// @return the template's length N in frames (0 before fit).
  [[nodiscard]] Index length() const noexcept { return user_mean_.cols(); }
  /// @return the averaged user frames, p×N.
  [[nodiscard]] const Matrix& user_mean() const noexcept { return user_mean_; }
  /// @return the per-channel variance of the user frames aligned to each template frame, p×N.
  [[nodiscard]] const Matrix& user_variance() const noexcept { return user_variance_; }
  /// @return the averaged responder frames, q×N.
  [[nodiscard]] const Matrix& responder_mean() const noexcept { return responder_mean_; }
  /// @return the per-channel variance of the responder frames carried to each template
  ///         frame, q×N.
  [[nodiscard]] const Matrix& responder_variance() const noexcept {
    return responder_variance_;
  }
  /// @return for each training sequence, the template frame assigned to each of its frames
  ///         (non-decreasing, from 0 to N − 1).
  [[nodiscard]] const std::vector<std::vector<Index>>& state_paths() const noexcept {
    return paths_;
  }
  /// @return the total DTW cost of the training sequences to the average of the last DBA
  ///         round, whose alignments give the means, variances and state_paths() (equal to
  ///         the cost to user_mean() once the rounds have converged).
  [[nodiscard]] double cost() const noexcept { return cost_; }
  /// @return the DBA rounds the last fit ran.
  [[nodiscard]] Index iterations() const noexcept { return iterations_; }
  /// @return the settings.
  [[nodiscard]] const Params& params() const noexcept { return params_; }

  /// @cond internal
  static constexpr std::string_view serial_name = "Template";  // @ref page_model_files
  template <class Archive>
  void serialize(Archive& ar) {
    ar(params_.iterations, params_.tolerance, params_.resolution);
    ar.validate([&] { Template check(params_); });
    ar(user_mean_, user_variance_, responder_mean_, responder_variance_, cost_, iterations_,
       paths_);
    const Index n = user_mean_.cols();
    ar.check(user_variance_.rows() == user_mean_.rows() && user_variance_.cols() == n &&
                 responder_mean_.cols() == n && responder_variance_.cols() == n &&
                 responder_variance_.rows() == responder_mean_.rows(),
             "Template sizes disagree (expected ", n, " frames throughout)");
    ar.check((user_variance_.array() >= 0.0).all() &&
                 (responder_variance_.array() >= 0.0).all(),
             "Template holds a negative variance");
    for (const std::vector<Index>& path : paths_)
      for (std::size_t t = 0; t < path.size(); ++t)
        ar.check(path[t] >= 0 && path[t] < n && (t == 0 || path[t] >= path[t - 1]),
                 "Template state path leaves 0..", n - 1, " or decreases");
  }
  /// @endcond

 private:
  // The frames resampled to clamp(round(resolution · T), 1, T) by linear interpolation (the
  // first and last frames kept); resolution 1 copies.
  static Matrix resampled(const Matrix& frames, double resolution) {
    const Index n = frames.cols();
    const Index m = std::clamp<Index>(
        static_cast<Index>(std::lround(resolution * static_cast<double>(n))), 1, n);
    if (m == n) return frames;
    return detail::interpolate_frames(frames, m);
  }

  // New template frames: the mean of the sequence frames aligned to each.
  static Matrix barycenter(std::span<const Matrix> sequences,
                           const std::vector<DtwAlignment>& alignments, Index n) {
    Matrix sum = Matrix::Zero(sequences[0].rows(), n);
    Vector count = Vector::Zero(n);
    for (std::size_t k = 0; k < sequences.size(); ++k)
      for (const auto& [s, t] : alignments[k].path) {
        sum.col(s) += sequences[k].col(t);
        count(s) += 1.0;
      }
    for (Index s = 0; s < n; ++s) sum.col(s) /= count(s);
    return sum;
  }

  // Mean and (population) variance per template frame of the frames aligned to it.
  static void moments(std::span<const Matrix> sequences,
                      const std::vector<DtwAlignment>& alignments, Index n, Matrix& mean,
                      Matrix& variance) {
    mean = barycenter(sequences, alignments, n);
    variance = Matrix::Zero(sequences[0].rows(), n);
    Vector count = Vector::Zero(n);
    for (std::size_t k = 0; k < sequences.size(); ++k)
      for (const auto& [s, t] : alignments[k].path) {
        variance.col(s) += (sequences[k].col(t) - mean.col(s)).cwiseAbs2();
        count(s) += 1.0;
      }
    for (Index s = 0; s < n; ++s) variance.col(s) /= count(s);
  }

  Params params_{};
  Matrix user_mean_, user_variance_, responder_mean_, responder_variance_;
  std::vector<std::vector<Index>> paths_;
  double cost_ = 0.0;
  Index iterations_ = 0;
};

}  // namespace duet
