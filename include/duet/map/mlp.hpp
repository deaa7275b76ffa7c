#pragma once

/// @file
/// @brief duet::Mlp: a multilayer perceptron (tanh hidden layers, linear output) trained by
/// L-BFGS or Adam, with early stopping on held-out frames.

#include <duet/core/detail/archive.hpp>
#include <duet/core/detail/lazy.hpp>
#include <duet/core/concepts.hpp>
#include <duet/core/detail/parallel.hpp>
#include <duet/core/error.hpp>
#include <duet/core/progress.hpp>
#include <duet/core/random.hpp>
#include <duet/core/types.hpp>
#include <duet/map/detail/optimizers.hpp>
#include <duet/map/detail/sequences.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <utility>
#include <vector>

namespace duet {

/// @brief The optimiser duet::Mlp trains with.
/// @ingroup mappers
enum class MlpSolver {
  Lbfgs,  ///< full-batch limited-memory BFGS; one iteration is one epoch
  Adam,   ///< minibatch Adam; one pass over the shuffled training frames is one epoch
};

/// @brief What the last duet::Mlp::fit did.
///
/// Losses are the data term only, in standardised output units, averaged over frames and
/// output channels: Σ‖ŷ − y‖² / (2·n·q), which is scikit-learn's `MLPRegressor.loss_` without
/// its penalty term.
/// @ingroup mappers
struct MlpReport {
  std::vector<Index> hidden;      ///< the hidden layer sizes used (after the automatic rule)
  Index epochs = 0;               ///< L-BFGS iterations or Adam epochs run
  Index best_epoch = 0;           ///< the epoch (counted from 1) whose weights were kept
  double training_loss = 0.0;     ///< data loss of the kept weights on the training frames
  /// data loss of the kept weights on the validation frames; NaN without validation
  double validation_loss = std::numeric_limits<double>::quiet_NaN();
  bool stopped_early = false;     ///< validation loss stopped improving for `patience` epochs
  bool converged = false;         ///< the optimiser's tolerance was met (or it could go no lower)
  std::vector<double> loss_curve;        ///< training data loss after each epoch
  std::vector<double> validation_curve;  ///< validation data loss after each epoch (or empty)
};

namespace detail {

/// tanh(z) = 1 − 2/(e^{2z} + 1), element by element and in place. Eigen vectorises exp for
/// double but not tanh, so this is 3× (SSE2) to 17× (AVX-512) faster than std::tanh; it is
/// exact to about 2·10⁻¹⁶ absolute and saturates to ±1 without overflow trouble.
template <class Derived>
void tanh_in_place(Eigen::MatrixBase<Derived>& a) noexcept {
  a.array() = 1.0 - 2.0 / ((2.0 * a.array()).exp() + 1.0);
}

/// @brief The arithmetic of a fully connected network with tanh hidden layers and a linear
/// output layer, on a flat parameter vector: layer by layer, the weights W (column-major,
/// out×in) and then the bias b.
class MlpNet {
 public:
  /// Buffers for a whole-batch forward and backward pass over up to `capacity` frames.
  struct Workspace {
    std::vector<Matrix> activations;  ///< per layer, its outputs (size × capacity)
    std::vector<Matrix> deltas;       ///< per layer, ∂L/∂(pre-activation) (size × capacity)
  };

  MlpNet() = default;
  /// Layer sizes p, h₁, …, q (at least two, all ≥ 1).
  explicit MlpNet(std::vector<Index> sizes) : sizes_(std::move(sizes)) {
    require(sizes_.size() >= 2, "MlpNet::MlpNet", "got ", sizes_.size(),
            " layer sizes (expected the input, any hidden and the output size)");
    offsets_.push_back(0);
    for (std::size_t l = 0; l + 1 < sizes_.size(); ++l) {
      require(sizes_[l] >= 1 && sizes_[l + 1] >= 1, "MlpNet::MlpNet", "layer size ", l,
              " is ", std::min(sizes_[l], sizes_[l + 1]), " (expected at least 1)");
      offsets_.push_back(offsets_.back() + sizes_[l + 1] * (sizes_[l] + 1));
    }
  }

  /// The weight layers (one less than the sizes).
  [[nodiscard]] Index layers() const noexcept { return static_cast<Index>(offsets_.size()) - 1; }
  /// The layer sizes p, h₁, …, q.
  [[nodiscard]] const std::vector<Index>& sizes() const noexcept { return sizes_; }
  /// The number of weights and biases.
  [[nodiscard]] Index parameter_count() const noexcept {
    return offsets_.empty() ? 0 : offsets_.back();
  }
  /// Layer l's weights (out×in) inside `theta`.
  [[nodiscard]] Eigen::Map<const Matrix> weights(const Vector& theta, Index l) const noexcept {
    return {theta.data() + offsets_[at(l)], sizes_[at(l + 1)], sizes_[at(l)]};
  }
  /// Layer l's weights (out×in) inside `theta`, writable.
  [[nodiscard]] Eigen::Map<Matrix> weights(Vector& theta, Index l) const noexcept {
    return {theta.data() + offsets_[at(l)], sizes_[at(l + 1)], sizes_[at(l)]};
  }
  /// Layer l's bias inside `theta`.
  [[nodiscard]] Eigen::Map<const Vector> bias(const Vector& theta, Index l) const noexcept {
    return {theta.data() + offsets_[at(l)] + sizes_[at(l + 1)] * sizes_[at(l)],
            sizes_[at(l + 1)]};
  }
  /// Layer l's bias inside `theta`, writable.
  [[nodiscard]] Eigen::Map<Vector> bias(Vector& theta, Index l) const noexcept {
    return {theta.data() + offsets_[at(l)] + sizes_[at(l + 1)] * sizes_[at(l)],
            sizes_[at(l + 1)]};
  }

  /// Glorot-uniform parameters as scikit-learn draws them for tanh: every weight and bias of
  /// a layer from U(−√(6/(in + out)), √(6/(in + out))), layer by layer, weights first.
  [[nodiscard]] Vector initial_parameters(Rng& rng) const {
    Vector theta(parameter_count());
    for (Index l = 0; l < layers(); ++l) {
      const double bound =
          std::sqrt(6.0 / static_cast<double>(sizes_[at(l)] + sizes_[at(l + 1)]));
      for (Index i = offsets_[at(l)]; i < offsets_[at(l + 1)]; ++i)
        theta[i] = bound * (2.0 * uniform01(rng) - 1.0);
    }
    return theta;
  }

  /// Buffers for batches of up to `capacity` frames.
  [[nodiscard]] Workspace workspace(Index capacity) const {
    Workspace ws;
    for (Index l = 0; l < layers(); ++l) {
      ws.activations.emplace_back(sizes_[at(l + 1)], capacity);
      ws.deltas.emplace_back(sizes_[at(l + 1)], capacity);
    }
    return ws;
  }

  /// The forward pass over the columns of `x`; the outputs are the first x.cols() columns
  /// of ws.activations.back().
  template <Lazy = void>
  void forward(const Vector& theta, FramesIn x, Workspace& ws) const {
    const Index n = x.cols();
    for (Index l = 0; l < layers(); ++l) {
      auto a = ws.activations[at(l)].leftCols(n);
      if (l == 0)
        a.noalias() = weights(theta, 0) * x;
      else
        a.noalias() = weights(theta, l) * ws.activations[at(l - 1)].leftCols(n);
      a.colwise() += bias(theta, l);
      if (l + 1 < layers()) tanh_in_place(a);
    }
  }

  /// Σ‖ŷ − y‖² over the columns of x and y.
  template <Lazy = void>
  [[nodiscard]] double squared_error(const Vector& theta, FramesIn x, FramesIn y,
                                     Workspace& ws) const {
    forward(theta, x, ws);
    auto diff = ws.deltas.back().leftCols(x.cols());
    diff = ws.activations.back().leftCols(x.cols()) - y;
    return diff.squaredNorm();
  }

  /// Σ_l ‖W_l‖² (weights only, not biases).
  [[nodiscard]] double weight_norm(const Vector& theta) const noexcept {
    double sum = 0.0;
    for (Index l = 0; l < layers(); ++l) sum += weights(theta, l).squaredNorm();
    return sum;
  }

  /// The data part of the gradient, with the output error scaled by `scale` (1/n for the
  /// mean), written into `gradient`; returns Σ‖ŷ − y‖² over the columns of x and y.
  template <Lazy = void>
  double data_gradient(const Vector& theta, FramesIn x, FramesIn y, double scale,
                       Vector& gradient, Workspace& ws) const {
    const Index n = x.cols();
    const Index last = layers() - 1;
    forward(theta, x, ws);
    auto top = ws.deltas[at(last)].leftCols(n);
    top = ws.activations[at(last)].leftCols(n) - y;
    const double sse = top.squaredNorm();
    top *= scale;
    for (Index l = last; l >= 0; --l) {
      const auto delta = ws.deltas[at(l)].leftCols(n);
      auto gw = weights(gradient, l);
      if (l == 0)
        gw.noalias() = delta * x.transpose();
      else
        gw.noalias() = delta * ws.activations[at(l - 1)].leftCols(n).transpose();
      bias(gradient, l).noalias() = delta.rowwise().sum();
      if (l > 0) {
        auto below = ws.deltas[at(l - 1)].leftCols(n);
        below.noalias() = weights(theta, l).transpose() * delta;
        below.array() *= 1.0 - ws.activations[at(l - 1)].leftCols(n).array().square();
      }
    }
    return sse;
  }

  /// Adds the penalty's gradient α·W/n to `gradient` and returns α·Σ‖W‖²/(2n).
  double add_penalty(const Vector& theta, double alpha, Index n, Vector& gradient) const {
    const double scale = alpha / static_cast<double>(n);
    double sum = 0.0;
    for (Index l = 0; l < layers(); ++l) {
      const auto w = weights(theta, l);
      weights(gradient, l) += scale * w;
      sum += w.squaredNorm();
    }
    return 0.5 * scale * sum;
  }

  /// The loss L = Σ‖ŷ − y‖²/(2n) + α·Σ‖W‖²/(2n) over the n columns of x and y (scikit-learn's
  /// MLPRegressor objective up to its 1/q on the data term) and its gradient into `gradient`.
  /// `squared_error`, when given, receives Σ‖ŷ − y‖².
  template <Lazy = void>
  double loss_gradient(const Vector& theta, FramesIn x, FramesIn y, double alpha,
                       Vector& gradient, Workspace& ws, double* squared_error = nullptr) const {
    const Index n = x.cols();
    const double sse = data_gradient(theta, x, y, 1.0 / static_cast<double>(n), gradient, ws);
    if (squared_error) *squared_error = sse;
    return 0.5 * sse / static_cast<double>(n) + add_penalty(theta, alpha, n, gradient);
  }

 private:
  static std::size_t at(Index i) noexcept { return static_cast<std::size_t>(i); }
  std::vector<Index> sizes_;
  std::vector<Index> offsets_;
};

/// The loss and gradient of an MlpNet over a block of frames cut into a fixed number of
/// column chunks, each with its own buffers, run on up to `workers` threads and summed in
/// chunk order, so the result does not depend on the number of threads.
class MlpChunkedLoss {
 public:
  /// Frames below which one thread does all chunks (threads would cost more than they save).
  static constexpr Index parallel_frames = 1024;

  /// Buffers for blocks of up to `capacity` frames.
  MlpChunkedLoss(const MlpNet& net, Index capacity, double alpha, Index threads)
      : net_(&net), alpha_(alpha), threads_(threads) {
    const Index chunks = chunk_count(capacity);
    for (Index c = 0; c < chunks; ++c) {
      workspaces_.push_back(net.workspace((capacity + chunks - 1) / chunks));
      gradients_.emplace_back(net.parameter_count());
    }
  }

  /// Two chunks for two or more frames: the count depends on the frames only.
  static Index chunk_count(Index frames) noexcept { return frames >= 2 ? 2 : 1; }

  /// L and ∇L over the columns of x and y; `squared_error`, when given, receives Σ‖ŷ − y‖².
  template <Lazy = void>
  double operator()(const Vector& theta, FramesIn x, FramesIn y, Vector& gradient,
                    double* squared_error = nullptr) {
    const Index n = x.cols();
    const Index chunks = chunk_count(n);
    const double scale = 1.0 / static_cast<double>(n);
    double sse[2] = {0.0, 0.0};
    const Index workers = n >= parallel_frames ? worker_count(threads_, chunks) : 1;
    parallel_for(chunks, workers, [&](Index begin, Index end, Index) {
      for (Index c = begin; c < end; ++c) {
        const Index from = n * c / chunks, to = n * (c + 1) / chunks;
        sse[c] = net_->data_gradient(theta, x.middleCols(from, to - from),
                                     y.middleCols(from, to - from), scale,
                                     gradients_[static_cast<std::size_t>(c)],
                                     workspaces_[static_cast<std::size_t>(c)]);
      }
    });
    gradient = gradients_[0];
    double total = sse[0];
    for (Index c = 1; c < chunks; ++c) {
      gradient += gradients_[static_cast<std::size_t>(c)];
      total += sse[c];
    }
    if (squared_error) *squared_error = total;
    return 0.5 * total * scale + net_->add_penalty(theta, alpha_, n, gradient);
  }

 private:
  const MlpNet* net_;
  double alpha_;
  Index threads_;
  std::vector<MlpNet::Workspace> workspaces_;
  std::vector<Vector> gradients_;
};

}  // namespace detail

/// @brief A multilayer perceptron y = W_L·tanh(… tanh(W₁·x + b₁) …) + b_L, the neural
/// network mapper of thesis 4.4.2; use it as `duet::Windowed<duet::Mlp>` to give it the
/// last frames (the sliding window).
///
/// Inputs and outputs are standardised internally: each channel is shifted by its mean and
/// divided by its standard deviation over the training frames (a constant channel is only
/// shifted), and step() applies the same scaling, so callers pass and get raw values. The
/// training objective is scikit-learn's MLPRegressor's, on the standardised values:
/// L = Σ‖ŷ − y‖²/(2n) + α·Σ‖W‖²/(2n) over n frames (the batch size in Adam), with the
/// weights but not the biases penalised. Parameters start Glorot-uniform from the seed.
///
/// Early stopping (thesis 4.4.2 warns that a net can learn the noise): the last
/// `validation_fraction` of every sequence is held out, the rest trained on; after each
/// epoch the loss on the held-out frames is measured, the weights with the lowest one are
/// kept, and training stops once it has not improved by a relative `tolerance` for
/// `patience` epochs. With no hidden sizes given, automatic_hidden() chooses them.
///
/// Training is deterministic: the same seed gives the same weights, bit for bit.
/// @par Complexity
/// fit: O(E·n·P) for E epochs over n frames and P parameters. step: O(P), no allocation.
/// @ingroup mappers
class Mlp {
 public:
  /// @brief Settings; all fields have valid defaults.
  struct Params {
    std::vector<Index> hidden{};       ///< hidden layer sizes, each ≥ 1; empty = automatic_hidden()
    MlpSolver solver = MlpSolver::Lbfgs;  ///< the optimiser
    Index max_epochs = 500;            ///< L-BFGS iterations / Adam epochs, ≥ 1
    double weight_decay = 1e-4;        ///< L2 penalty α (scikit-learn's `alpha`), ≥ 0
    double learning_rate = 1e-3;       ///< Adam's step size, > 0
    Index batch_size = 200;            ///< Adam's minibatch, ≥ 1 (clipped to the frame count)
    double tolerance = 1e-6;           ///< relative loss improvement that still counts, ≥ 0
    double validation_fraction = 0.1;  ///< last fraction of each sequence held out, in [0, 1)
    Index patience = 20;               ///< epochs without validation improvement, ≥ 1
    std::uint64_t seed = 1;            ///< seed of the initial weights and Adam's shuffles
    Index threads = 0;                 ///< threads for passes over ≥ 1024 frames; 0 = one per core
    ProgressCallback progress{};       ///< called after each epoch; may cancel
  };

  /// @brief Per-stream scratch: the standardised input and every layer's activations.
  struct State {
    Vector input;                ///< the standardised input frame
    std::vector<Vector> layers;  ///< each layer's outputs, the last in standardised units
  };

  Mlp() = default;
  /// @brief Validates and keeps the settings.
  /// @param params the settings
  /// @throws duet::InvalidArgument naming the bad field
  explicit Mlp(const Params& params) : params_(params) { validate(params_, "Mlp::Mlp"); }

  /// @brief Trains the network on all frames of all sequences, less the validation frames.
  ///
  /// The model is changed only when training finishes; a cancelled or failed fit leaves it
  /// as it was.
  /// @param inputs p×Tᵢ input sequences
  /// @param outputs q×Tᵢ output sequences, matching the inputs frame for frame
  /// @return the report, also kept in report()
  /// @throws duet::InvalidArgument for empty, mismatched or non-finite sequences, or when
  /// validation leaves no frame to train on
  /// @throws duet::Cancelled when the progress callback returns false
  template <detail::Lazy = void>
  MlpReport fit(std::span<const Matrix> inputs, std::span<const Matrix> outputs);

  /// @return a state for one stream (allocates).
  [[nodiscard]] State initial_state() const {
    State state;
    state.input = Vector::Zero(input_dimension());
    for (Index l = 0; l < net_.layers(); ++l)
      state.layers.push_back(Vector::Zero(net_.sizes()[static_cast<std::size_t>(l + 1)]));
    return state;
  }
  /// @brief Nothing to reset: each output depends on the current input only.
  /// @rtsafe
  void reset(State&) const noexcept {}

  /// @brief The forward pass for one frame.
  /// @param state the stream's scratch
  /// @param x the input (input_dimension() values)
  /// @param y the output to write (output_dimension() values)
  /// @rtsafe
  void step(State& state, FrameIn x, FrameOut y) const noexcept {
    state.input.array() = (x.array() - x_mean_.array()) * x_inverse_scale_.array();
    const Index layers = net_.layers();
    for (Index l = 0; l < layers; ++l) {
      Vector& a = state.layers[static_cast<std::size_t>(l)];
      const Vector& below = l == 0 ? state.input : state.layers[static_cast<std::size_t>(l - 1)];
      a.noalias() = net_.weights(theta_, l) * below;
      a += net_.bias(theta_, l);
      if (l + 1 < layers) detail::tanh_in_place(a);
    }
    y.array() = state.layers.back().array() * y_scale_.array() + y_mean_.array();
  }

  /// @brief The outputs for a block of input frames, by one whole-batch forward pass.
  /// @param inputs p×T input frames
  /// @return q×T outputs
  template <detail::Lazy = void>
  [[nodiscard]] Matrix predict(FramesIn inputs) const {
    const Matrix x = (inputs.colwise() - x_mean_).array().colwise() * x_inverse_scale_.array();
    detail::MlpNet::Workspace ws = net_.workspace(x.cols());
    net_.forward(theta_, x, ws);
    return (ws.activations.back().array().colwise() * y_scale_.array()).colwise() +
           y_mean_.array();
  }

  /// @brief The automatic hidden layer: one layer of h = clamp(round(2·√(p·q)), 4, 64)
  /// units, lowered until there are at least ten training values per parameter,
  /// h·(p + q + 1) + q ≤ frames·q/10, but never below 1 unit.
  ///
  /// Measured on arm_mirroring() through duet::Pca and a 10-frame window (p = 30, q = 2,
  /// 240 frames, trained without early stopping, four other takes held out): the error
  /// grows with the layer (relative RMS 0.099 at h = 1, 0.118 at 3, 0.143 at 8, 0.197 at
  /// 32; linear regression 0.106); the budget picks h = 1 there, and 21 for 2 430 frames
  /// of 60 inputs and 6 outputs.
  /// @param p inputs per frame
  /// @param q outputs per frame
  /// @param frames training frames
  /// @return the hidden sizes
  [[nodiscard]] static std::vector<Index> automatic_hidden(Index p, Index q, Index frames) {
    const double root = 2.0 * std::sqrt(static_cast<double>(p) * static_cast<double>(q));
    const Index h = std::clamp<Index>(static_cast<Index>(std::lround(root)), 4, 64);
    const Index budget = (frames * q / 10 - q) / (p + q + 1);
    return {std::max<Index>(1, std::min(h, budget))};
  }

  /// @return the input size p (0 before fit).
  [[nodiscard]] Index input_dimension() const noexcept {
    return net_.sizes().empty() ? 0 : net_.sizes().front();
  }
  /// @return the output size q (0 before fit).
  [[nodiscard]] Index output_dimension() const noexcept {
    return net_.sizes().empty() ? 0 : net_.sizes().back();
  }
  /// @return the report of the last fit.
  [[nodiscard]] const MlpReport& report() const noexcept { return report_; }
  /// @return the settings.
  [[nodiscard]] const Params& params() const noexcept { return params_; }
  /// @return the network's arithmetic (layer sizes and parameter layout).
  [[nodiscard]] const detail::MlpNet& network() const noexcept { return net_; }
  /// @return all weights and biases, in the layout of network(), for standardised data.
  [[nodiscard]] const Vector& parameters() const noexcept { return theta_; }
  /// @param layer the weight layer, 0 … hidden layers
  /// @return that layer's weights (out×in), for standardised data.
  [[nodiscard]] Matrix weights(Index layer) const { return net_.weights(theta_, layer); }
  /// @param layer the weight layer, 0 … hidden layers
  /// @return that layer's bias, for standardised data.
  [[nodiscard]] Vector bias(Index layer) const { return net_.bias(theta_, layer); }

  /// @cond internal
  static constexpr std::string_view serial_name = "Mlp";  // @ref page_model_files
  template <class Archive>
  void serialize(Archive& ar) {
    ar(params_.hidden, detail::enumeration(params_.solver, 2), params_.max_epochs,
       params_.weight_decay, params_.learning_rate, params_.batch_size, params_.tolerance,
       params_.validation_fraction, params_.patience, params_.seed, params_.threads);
    ar.validate([&] { Mlp check(params_); });
    ar(report_.hidden, report_.epochs, report_.best_epoch,
       detail::AnyDouble{report_.training_loss}, detail::AnyDouble{report_.validation_loss},
       report_.stopped_early, report_.converged);
    ar(detail::AnyDoubles{report_.loss_curve}, detail::AnyDoubles{report_.validation_curve});
    std::vector<Index> sizes = net_.sizes();
    ar(sizes);
    if constexpr (Archive::loading) {
      // Layer sizes bounded before MlpNet sums their products: no overflow, no huge layer.
      ar.check(sizes.empty() || sizes.size() >= 2, "Mlp has ", sizes.size(),
               " layer sizes (expected none before fit, or at least 2)");
      Index count = 0;
      for (std::size_t l = 0; l + 1 < sizes.size(); ++l) {
        ar.check(sizes[l] >= 1 && sizes[l + 1] >= 1 && sizes[l] < (Index{1} << 31) &&
                     sizes[l + 1] < (Index{1} << 31),
                 "Mlp layer size ", l, " is ", sizes[l], " to ", sizes[l + 1],
                 " (expected 1 to 2^31 - 1)");
        count += sizes[l + 1] * (sizes[l] + 1);
        ar.check(count <= static_cast<Index>(ar.remaining() / 8), "Mlp's ", sizes.size(),
                 " layer sizes need more parameters than the file holds");
      }
      net_ = sizes.empty() ? detail::MlpNet{} : detail::MlpNet(sizes);
    }
    ar(theta_, x_mean_, x_inverse_scale_, y_mean_, y_scale_);
    const Index p = input_dimension(), q = output_dimension();
    ar.check(theta_.size() == net_.parameter_count() && x_mean_.size() == p &&
                 x_inverse_scale_.size() == p && y_mean_.size() == q && y_scale_.size() == q,
             "Mlp sizes disagree (", theta_.size(), " parameters for ", net_.parameter_count(),
             ", standardisation of ", x_mean_.size(), " inputs and ", y_mean_.size(),
             " outputs for ", p, " and ", q, ")");
  }
  /// @endcond

 private:
  static void validate(const Params& p, const char* where) {
    for (std::size_t l = 0; l < p.hidden.size(); ++l)
      detail::require(p.hidden[l] >= 1, where, "Params::hidden[", l, "] is ", p.hidden[l],
                      " (expected a layer size of at least 1)");
    detail::require(p.max_epochs >= 1, where, "Params::max_epochs is ", p.max_epochs,
                    " (expected at least 1)");
    detail::require(std::isfinite(p.weight_decay) && p.weight_decay >= 0.0, where,
                    "Params::weight_decay is ", p.weight_decay, " (expected a finite value >= 0)");
    detail::require(std::isfinite(p.learning_rate) && p.learning_rate > 0.0, where,
                    "Params::learning_rate is ", p.learning_rate,
                    " (expected a finite value > 0)");
    detail::require(p.batch_size >= 1, where, "Params::batch_size is ", p.batch_size,
                    " (expected at least 1)");
    detail::require(std::isfinite(p.tolerance) && p.tolerance >= 0.0, where,
                    "Params::tolerance is ", p.tolerance, " (expected a finite value >= 0)");
    detail::require(p.validation_fraction >= 0.0 && p.validation_fraction < 1.0, where,
                    "Params::validation_fraction is ", p.validation_fraction,
                    " (expected a value in [0, 1))");
    detail::require(p.patience >= 1, where, "Params::patience is ", p.patience,
                    " (expected at least 1)");
    detail::require(p.threads >= 0, where, "Params::threads is ", p.threads,
                    " (expected 0 for one per hardware thread, or a positive count)");
  }

  // Per-channel mean and 1/standard deviation (1 for a constant channel).
  static void standardisation(const Matrix& frames, Vector& mean, Vector& scale) {
    mean = frames.rowwise().mean();
    scale.resize(frames.rows());
    for (Index i = 0; i < frames.rows(); ++i) {
      const double sd = std::sqrt((frames.row(i).array() - mean[i]).square().mean());
      const double floor =
          10.0 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(mean[i]));
      scale[i] = sd > floor ? sd : 1.0;
    }
  }

  Params params_{};
  MlpReport report_{};
  detail::MlpNet net_{};
  Vector theta_;
  Vector x_mean_, x_inverse_scale_, y_mean_, y_scale_;
};

static_assert(Mapper<Mlp>);

template <detail::Lazy L>
MlpReport Mlp::fit(std::span<const Matrix> inputs, std::span<const Matrix> outputs) {
  constexpr const char* where = "Mlp::fit";
  detail::require_sequences(inputs, outputs, where);
  validate(params_, where);
  const Params& P = params_;
  const Index p = inputs[0].rows(), q = outputs[0].rows();

  // The last validation_fraction of each sequence (at least one frame of a sequence of two
  // or more when the fraction is positive) is held out.
  std::vector<Index> held(inputs.size());
  Index n_train = 0, n_valid = 0, total = 0;
  for (std::size_t s = 0; s < inputs.size(); ++s) {
    const Index t = inputs[s].cols();
    Index v = 0;
    if (P.validation_fraction > 0.0 && t >= 2)
      v = std::clamp<Index>(
          static_cast<Index>(std::lround(P.validation_fraction * static_cast<double>(t))), 1,
          t);
    held[s] = v;
    n_valid += v;
    n_train += t - v;
    total += t;
  }
  detail::require(n_train >= 1, where, "Params::validation_fraction is ",
                  P.validation_fraction, " and holds out all ", total, " frames of ",
                  inputs.size(), " sequences (expected at least one frame left to train on)");
  Matrix x_train(p, n_train), y_train(q, n_train), x_valid(p, n_valid), y_valid(q, n_valid);
  for (Index s = 0, at_t = 0, at_v = 0; s < static_cast<Index>(inputs.size()); ++s) {
    const std::size_t i = static_cast<std::size_t>(s);
    const Index t = inputs[i].cols() - held[i];
    x_train.middleCols(at_t, t) = inputs[i].leftCols(t);
    y_train.middleCols(at_t, t) = outputs[i].leftCols(t);
    x_valid.middleCols(at_v, held[i]) = inputs[i].rightCols(held[i]);
    y_valid.middleCols(at_v, held[i]) = outputs[i].rightCols(held[i]);
    at_t += t;
    at_v += held[i];
  }
  Vector x_mean, x_scale, y_mean, y_scale;
  standardisation(x_train, x_mean, x_scale);
  standardisation(y_train, y_mean, y_scale);
  const Vector x_inverse = x_scale.cwiseInverse(), y_inverse = y_scale.cwiseInverse();
  for (Matrix* m : {&x_train, &x_valid}) m->array() = (m->array().colwise() - x_mean.array()).colwise() * x_inverse.array();
  for (Matrix* m : {&y_train, &y_valid}) m->array() = (m->array().colwise() - y_mean.array()).colwise() * y_inverse.array();

  MlpReport report;
  report.hidden = P.hidden.empty() ? automatic_hidden(p, q, n_train) : P.hidden;
  std::vector<Index> sizes{p};
  sizes.insert(sizes.end(), report.hidden.begin(), report.hidden.end());
  sizes.push_back(q);
  const detail::MlpNet net(sizes);
  Rng rng(P.seed);
  Vector theta = net.initial_parameters(rng);
  Vector best_theta = theta;
  const double per_output = 1.0 / (2.0 * static_cast<double>(q));
  const bool validating = n_valid > 0;
  detail::MlpNet::Workspace valid_ws = net.workspace(n_valid);

  // Bookkeeping after each epoch: validation, early stopping, progress. Returns whether to
  // stop because the validation loss has not improved for `patience` epochs.
  double best_valid = std::numeric_limits<double>::infinity();
  Index since_improvement = 0;
  auto end_epoch = [&](Index epoch, double train_loss) {
    report.epochs = epoch;
    report.loss_curve.push_back(train_loss);
    bool stop = false;
    if (validating) {
      const double loss = net.squared_error(theta, x_valid, y_valid, valid_ws) * per_output /
                          static_cast<double>(n_valid);
      report.validation_curve.push_back(loss);
      const bool significant = !(best_valid < std::numeric_limits<double>::infinity()) ||
                               loss < best_valid - P.tolerance * std::abs(best_valid);
      if (loss < best_valid) {
        best_valid = loss;
        report.best_epoch = epoch;
        best_theta = theta;
      }
      since_improvement = significant ? 0 : since_improvement + 1;
      stop = since_improvement >= P.patience;
    } else {
      report.best_epoch = epoch;
    }
    detail::report(P.progress, Progress{"epochs", epoch, P.max_epochs, train_loss}, where);
    return stop;
  };

  Vector gradient(net.parameter_count());
  if (P.solver == MlpSolver::Lbfgs) {
    detail::MlpChunkedLoss loss(net, n_train, P.weight_decay, P.threads);
    auto objective = [&](const Vector& t, Vector& g) { return loss(t, x_train, y_train, g); };
    detail::Lbfgs solver(theta.size(), {.relative_tolerance = P.tolerance});
    solver.start(objective, theta);
    const double penalty_scale = 0.5 * P.weight_decay / static_cast<double>(n_train);
    for (Index epoch = 1; epoch <= P.max_epochs; ++epoch) {
      const detail::LbfgsStatus status = solver.iterate(objective, theta);
      const double data =
          (solver.value() - penalty_scale * net.weight_norm(theta)) / static_cast<double>(q);
      if (end_epoch(epoch, data)) {
        report.stopped_early = true;
        break;
      }
      if (status != detail::LbfgsStatus::Running) {
        report.converged = true;
        break;
      }
    }
  } else {
    const Index batch = std::min(P.batch_size, n_train);
    detail::MlpChunkedLoss loss(net, batch, P.weight_decay, P.threads);
    Matrix xb(p, batch), yb(q, batch);
    std::vector<Index> order(static_cast<std::size_t>(n_train));
    for (Index i = 0; i < n_train; ++i) order[static_cast<std::size_t>(i)] = i;
    detail::Adam adam(theta.size(), {.learning_rate = P.learning_rate});
    // scikit-learn's convergence rule: 10 epochs in a row without a relative improvement.
    constexpr Index no_change_epochs = 10;
    double best_train = std::numeric_limits<double>::infinity();
    Index no_change = 0;
    for (Index epoch = 1; epoch <= P.max_epochs; ++epoch) {
      for (Index i = n_train - 1; i > 0; --i) {  // Fisher–Yates, portable across libraries
        const Index j = std::min<Index>(i, static_cast<Index>(uniform01(rng) *
                                                              static_cast<double>(i + 1)));
        std::swap(order[static_cast<std::size_t>(i)], order[static_cast<std::size_t>(j)]);
      }
      double sse_sum = 0.0;
      for (Index start = 0; start < n_train; start += batch) {
        const Index nb = std::min(batch, n_train - start);
        for (Index k = 0; k < nb; ++k) {
          const Index c = order[static_cast<std::size_t>(start + k)];
          xb.col(k) = x_train.col(c);
          yb.col(k) = y_train.col(c);
        }
        double sse = 0.0;
        loss(theta, xb.leftCols(nb), yb.leftCols(nb), gradient, &sse);
        sse_sum += sse;
        adam.update(theta, gradient);
      }
      const double data = sse_sum * per_output / static_cast<double>(n_train);
      if (end_epoch(epoch, data)) {
        report.stopped_early = true;
        break;
      }
      no_change = data < best_train - P.tolerance * std::abs(best_train) ||
                          !(best_train < std::numeric_limits<double>::infinity())
                      ? 0
                      : no_change + 1;
      best_train = std::min(best_train, data);
      if (no_change >= no_change_epochs) {
        report.converged = true;
        break;
      }
    }
  }
  if (!validating) best_theta = theta;
  {
    detail::MlpNet::Workspace ws = net.workspace(n_train);
    report.training_loss = net.squared_error(best_theta, x_train, y_train, ws) * per_output /
                           static_cast<double>(n_train);
  }
  if (validating) report.validation_loss = best_valid;

  net_ = net;
  theta_ = std::move(best_theta);
  x_mean_ = std::move(x_mean);
  x_inverse_scale_ = x_inverse;
  y_mean_ = std::move(y_mean);
  y_scale_ = std::move(y_scale);
  report_ = report;
  return report;
}

}  // namespace duet
