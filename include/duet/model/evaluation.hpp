#pragma once

/// @file
/// @brief The thesis's error heuristic and joint-space errors of a response.

#include <duet/core/error.hpp>
#include <duet/core/recording.hpp>

#include <cmath>
#include <optional>

namespace duet {

/// @defgroup model Interaction models
/// @brief Composing reducers, a mapper and an expander into a live interaction model.

/// @brief Summary statistics of a per-frame error, as in the thesis's table 7.1.
/// @ingroup model
struct ErrorStatistics {
  double min = 0.0;                 ///< smallest error
  double max = 0.0;                 ///< largest error
  double mean = 0.0;                ///< mean error
  double variance = 0.0;            ///< population variance (divided by T)
  double standard_deviation = 0.0;  ///< square root of the variance
};

/// @brief Computes min, max, mean, population variance and standard deviation.
/// @param errors per-frame errors (at least one)
/// @return the statistics
/// @throws duet::InvalidArgument if `errors` is empty
/// @ingroup model
inline ErrorStatistics statistics(const Vector& errors) {
  detail::require(errors.size() > 0, "statistics", "no errors (expected at least one)");
  ErrorStatistics s;
  s.min = errors.minCoeff();
  s.max = errors.maxCoeff();
  s.mean = errors.mean();
  s.variance = (errors.array() - s.mean).square().mean();
  s.standard_deviation = std::sqrt(s.variance);
  return s;
}

/// @brief How well a predicted response matches a recorded one.
///
/// The posture-space error is the thesis's heuristic (4.4.1, table 7.1): the Euclidean
/// distance, frame by frame, between the predicted and the recorded responder point in the
/// responder's low-dimensional space. The joint-space errors compare the expanded frames
/// with the recorded frames channel by channel.
/// @ingroup model
struct Evaluation {
  Vector posture_error;           ///< per-frame low-dimensional distance (T values)
  ErrorStatistics posture;        ///< statistics of posture_error
  Vector channel_rms;             ///< RMS error over time of every channel (D values)
  double joint_rms = 0.0;         ///< mean of channel_rms
  /// Mean Euclidean error per joint and frame, when the channels are xyz triples.
  std::optional<double> joint_distance;
  Matrix predicted_points;        ///< the predicted responder trajectory, d×T
  Matrix recorded_points;         ///< the recorded responder trajectory, d×T
  Recording predicted;            ///< the predicted responder frames
};

/// @brief Fills an Evaluation from predicted and recorded trajectories and frames.
/// @param predicted_points d×T predicted low-dimensional responder points
/// @param recorded_points d×T recorded low-dimensional responder points
/// @param predicted the predicted responder recording (D×T frames)
/// @param recorded the recorded responder recording (D×T frames)
/// @return the evaluation
/// @throws duet::InvalidArgument if the shapes differ or are empty
/// @ingroup model
inline Evaluation compare(Matrix predicted_points, Matrix recorded_points, Recording predicted,
                          const Recording& recorded) {
  constexpr const char* where = "compare";
  detail::require(predicted_points.rows() == recorded_points.rows() &&
                      predicted_points.cols() == recorded_points.cols() &&
                      predicted_points.cols() > 0,
                  where, "predicted points are ", predicted_points.rows(), "×",
                  predicted_points.cols(), " and recorded points ", recorded_points.rows(), "×",
                  recorded_points.cols(), " (expected the same non-empty shape)");
  detail::require(predicted.frames.rows() == recorded.frames.rows() &&
                      predicted.frames.cols() == recorded.frames.cols(),
                  where, "predicted frames are ", predicted.frames.rows(), "×",
                  predicted.frames.cols(), " and recorded frames ", recorded.frames.rows(), "×",
                  recorded.frames.cols(), " (expected the same shape)");
  Evaluation e;
  e.posture_error = (predicted_points - recorded_points).colwise().norm().transpose();
  e.posture = statistics(e.posture_error);
  const Matrix difference = predicted.frames - recorded.frames;
  const double frames = static_cast<double>(difference.cols());
  e.channel_rms = (difference.rowwise().squaredNorm() / frames).cwiseSqrt();
  e.joint_rms = e.channel_rms.mean();
  if (recorded.layout == ChannelLayout::XyzTriples && difference.rows() % 3 == 0) {
    double total = 0.0;
    for (Index j = 0; j < difference.rows(); j += 3)
      total += difference.middleRows(j, 3).colwise().norm().sum();
    e.joint_distance = total / (frames * static_cast<double>(difference.rows() / 3));
  }
  e.predicted_points = std::move(predicted_points);
  e.recorded_points = std::move(recorded_points);
  e.predicted = std::move(predicted);
  return e;
}

}  // namespace duet
