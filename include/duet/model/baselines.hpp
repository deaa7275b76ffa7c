#pragma once

/// @file
/// @brief Reference responses a learned model must beat, and the mean per-joint distance
/// that scores position skeletons.

#include <duet/core/detail/kd_tree.hpp>
#include <duet/core/error.hpp>
#include <duet/core/recording.hpp>
#include <duet/model/evaluation.hpp>

#include <cstddef>
#include <memory>
#include <span>
#include <vector>

namespace duet {

/// @brief Mean Euclidean distance per joint and frame between two position recordings.
///
/// Channels are xyz triples (joint-major, as ChannelLayout::XyzTriples says); frames before
/// `from` are left out (e.g. while a window fills).
/// @param predicted D×T predicted frames
/// @param recorded D×T recorded frames
/// @param from the first frame scored, 0 ≤ from < T
/// @return the mean distance, in the frames' unit
/// @throws duet::InvalidArgument for different shapes, D not a multiple of 3, or `from` ≥ T
/// @ingroup model
inline double mean_joint_distance(FramesIn predicted, FramesIn recorded, Index from = 0) {
  constexpr const char* where = "mean_joint_distance";
  detail::require(predicted.rows() == recorded.rows() && predicted.cols() == recorded.cols(),
                  where, "predicted frames are ", predicted.rows(), "×", predicted.cols(),
                  " and recorded frames ", recorded.rows(), "×", recorded.cols(),
                  " (expected the same shape)");
  detail::require(recorded.rows() > 0 && recorded.rows() % 3 == 0, where, "frames have ",
                  recorded.rows(), " channels (expected a positive multiple of 3: xyz triples)");
  detail::require(from >= 0 && from < recorded.cols(), where, "from is ", from,
                  " (expected 0 ≤ from < ", recorded.cols(), ", the frame count)");
  double total = 0.0;
  for (Index t = from; t < recorded.cols(); ++t)
    for (Index j = 0; j < recorded.rows(); j += 3)
      total += (predicted.col(t).segment<3>(j) - recorded.col(t).segment<3>(j)).norm();
  return total / (static_cast<double>(recorded.cols() - from) *
                  static_cast<double>(recorded.rows() / 3));
}

/// @brief The responder's mean pose over all demonstrations' frames: the constant answer
/// that knows nothing about the user.
/// @param demos the training demonstrations (at least one, same responder channels)
/// @return the mean responder frame
/// @throws duet::InvalidArgument for no demonstrations or mismatched channel counts
/// @ingroup model
inline Vector mean_responder_pose(std::span<const Demonstration> demos) {
  detail::require(!demos.empty(), "mean_responder_pose",
                  "no demonstrations (expected at least one)");
  Vector sum = Vector::Zero(demos.front().responder.dimension());
  Index frames = 0;
  for (const Demonstration& d : demos) {
    detail::require(d.responder.dimension() == sum.size(), "mean_responder_pose",
                    "a responder recording has ", d.responder.dimension(),
                    " channels (expected ", sum.size(), ")");
    sum += d.responder.frames.rowwise().sum();
    frames += d.responder.size();
  }
  detail::require(frames > 0, "mean_responder_pose", "the demonstrations have no frames");
  return sum / static_cast<double>(frames);
}

/// @brief Frame-level nearest neighbours: answers each user frame with the mean of the
/// responder's frames at the k training user frames closest to it (Euclidean, over all user
/// channels); k = 1, the default, is the single nearest frame.
///
/// The baseline a mapper must beat to show it learned more than a lookup table. It has no
/// memory and no posture space. A larger k averages out single-frame noise: on the HHI folds
/// (@ref page_phase) k = 10 gives 143.6 mm against 153.1 for k = 1.
/// @par Complexity
/// fit: O(T·D) (a kd-tree for D ≤ 16, else a scan). respond: about O(T·(log N + k)·D) with
/// the tree, O(T·N·(D + k)) at most with the scan (D > 16).
/// @ingroup model
class NearestPoseResponse {
 public:
  /// @brief Settings.
  struct Params {
    Index k = 1;  ///< training frames averaged per answer, ≥ 1 (at most the training frames)
  };

  NearestPoseResponse() = default;
  /// @brief Validates and keeps the settings.
  /// @param params the settings
  /// @throws duet::InvalidArgument for k < 1
  explicit NearestPoseResponse(const Params& params) : params_(params) {
    detail::require(params.k >= 1, "NearestPoseResponse", "Params::k is ", params.k,
                    " (expected at least 1)");
  }

  /// @brief Indexes every training user frame with its responder frame.
  /// @param demos the training demonstrations
  /// @throws duet::InvalidArgument for invalid demonstrations, or fewer training frames than k
  void fit(std::span<const Demonstration> demos) {
    validate(demos, "NearestPoseResponse::fit");
    Index total = 0;
    for (const Demonstration& d : demos) total += d.user.size();
    detail::require(total >= params_.k, "NearestPoseResponse::fit", "the demonstrations have ",
                    total, " frames but Params::k is ", params_.k,
                    " (expected at least k training frames)");
    Matrix user(demos.front().user.dimension(), total);
    Matrix responder(demos.front().responder.dimension(), total);
    Index at = 0;
    for (const Demonstration& d : demos) {
      user.middleCols(at, d.user.size()) = d.user.frames;
      responder.middleCols(at, d.user.size()) = d.responder.frames;
      at += d.user.size();
    }
    index_ = std::make_shared<const detail::KnnIndex>(std::move(user));
    responder_ = std::move(responder);
  }

  /// @brief The mean of the k nearest training responder frames for every user frame.
  /// @param user D×T user frames
  /// @return the responder frames (responder channels × T)
  /// @throws duet::InvalidArgument before fit or for a channel count that does not match
  [[nodiscard]] Matrix respond(FramesIn user) const {
    detail::require(index_ != nullptr, "NearestPoseResponse::respond",
                    "not fitted (call fit first)");
    detail::require(user.rows() == index_->dimension(), "NearestPoseResponse::respond",
                    "user frames have ", user.rows(), " channels (expected ",
                    index_->dimension(), ")");
    const Index k = params_.k;
    std::vector<Index> nearest(static_cast<std::size_t>(k));
    std::vector<Scalar> squared(static_cast<std::size_t>(k));
    Matrix out(responder_.rows(), user.cols());
    for (Index t = 0; t < user.cols(); ++t) {
      index_->search(user.col(t).data(), k, nearest.data(), squared.data());  // contiguous
      FrameOut answer = out.col(t);
      answer = responder_.col(nearest[0]);
      for (std::size_t i = 1; i < nearest.size(); ++i) answer += responder_.col(nearest[i]);
      if (k > 1) answer /= static_cast<double>(k);
    }
    return out;
  }

  /// @return the settings.
  [[nodiscard]] const Params& params() const noexcept { return params_; }

 private:
  Params params_{};
  std::shared_ptr<const detail::KnnIndex> index_;
  Matrix responder_;
};

/// @brief The oracle floor of a model: the responder's recorded posture-space points pushed
/// through the model's expander, i.e. the best any mapper could do with this reducer and
/// expander.
/// @tparam Model a learned duet::InteractionModel
/// @param model the model
/// @param evaluation the model's evaluate() of a demonstration (its recorded_points)
/// @return the expanded frames (responder channels × T)
/// @ingroup model
template <class Model>
[[nodiscard]] Matrix oracle_response(const Model& model, const Evaluation& evaluation) {
  auto state = model.expander().initial_state();
  Matrix out(model.responder_dimension(), evaluation.recorded_points.cols());
  for (Index t = 0; t < out.cols(); ++t)
    model.expander().expand(state, evaluation.recorded_points.col(t), out.col(t));
  return out;
}

}  // namespace duet
