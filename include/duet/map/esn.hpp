#pragma once

/// @file
/// @brief duet::Esn: an echo state network (leaky reservoir and ridge readout) that chooses
/// its own settings by validation.

#include <duet/core/detail/archive.hpp>
#include <duet/core/detail/lazy.hpp>
#include <duet/core/concepts.hpp>
#include <duet/core/detail/parallel.hpp>
#include <duet/core/error.hpp>
#include <duet/core/progress.hpp>
#include <duet/core/random.hpp>
#include <duet/core/types.hpp>
#include <duet/map/detail/sequences.hpp>
#include <duet/map/windowed.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
// GCC 12 reports a use-after-free inside Spectra's Hessenberg eigen-solver (an Eigen
// temporary freed, then its storage reassigned): a false positive; ASan is clean.
#pragma GCC diagnostic ignored "-Wuse-after-free"
#endif
#include <Spectra/GenEigsSolver.h>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <utility>
#include <vector>

namespace duet {

/// @brief The automatic choice of duet::Esn's settings by validation (duet::Esn::Params::search).
///
/// The search tries `candidates` reservoirs, each a setting of (spectral radius, leak rate,
/// input scaling), and for each of them every ridge of a fixed grid. Candidate 0 is the
/// setting given in duet::Esn::Params; the others are a Halton sequence (bases 2, 3, 5) with
/// a random shift drawn from the seed, spread over
/// - the spectral radius, log-uniform in [0.1, 1.5],
/// - the leak rate, uniform in [0.05, 1],
/// - the input scaling, log-uniform in [0.05, 5].
///
/// The ridge grid is 10⁻⁸, 10⁻⁷, …, 10¹ (per frame, on standardised outputs) plus
/// duet::Esn::Params::ridge; all ridges of a candidate share one harvest of its states and
/// one normal matrix. Every candidate shares the seed's recurrent and input weights (only
/// their scale changes), so the search is deterministic and its choice, fitted again with
/// `candidates = 0`, gives the same network.
struct EsnSearch {
  Index candidates = 24;  ///< reservoirs tried, the budget; 0 turns the search off, ≥ 0
  /// Share of every sequence's frames after the washout held out at its end for validation,
  /// in (0, 1). The states run through the whole sequence, so the held-out tail is warmed up.
  double validation_fraction = 0.25;
};

/// @brief What duet::Esn::fit chose and how well it did.
struct EsnReport {
  double spectral_radius = std::numeric_limits<double>::quiet_NaN();  ///< used radius of W
  double leak_rate = std::numeric_limits<double>::quiet_NaN();        ///< used leak rate a
  double input_scaling = std::numeric_limits<double>::quiet_NaN();    ///< used input scale
  double ridge = std::numeric_limits<double>::quiet_NaN();            ///< used ridge per frame
  /// NRMSE of the chosen settings on the held-out tails: the RMS error over all held-out
  /// frames and channels of the standardised outputs (each channel divided by its standard
  /// deviation over the training frames); NaN when there was no search.
  double validation_error = std::numeric_limits<double>::quiet_NaN();
  Index candidates_tried = 0;  ///< candidates the search evaluated (0 without a search)
};

namespace detail {

/// A square sparse matrix in compressed rows, multiplied by hand in the live path (an Eigen
/// sparse product into a Ref may allocate).
struct EsnCsr {
  Index size = 0;                    ///< rows and columns
  std::vector<std::int32_t> start;   ///< row i holds entries start[i] … start[i+1] − 1
  std::vector<std::int32_t> column;  ///< column of each entry
  std::vector<double> value;         ///< value of each entry

  /// y = this · x for n-vectors behind raw pointers (x and y must not overlap).
  void multiply(const double* x, double* y) const noexcept {
    for (Index i = 0; i < size; ++i) {
      double s = 0.0;
      const auto end = static_cast<std::size_t>(start[static_cast<std::size_t>(i) + 1]);
      for (auto k = static_cast<std::size_t>(start[static_cast<std::size_t>(i)]); k < end; ++k)
        s += value[k] * x[column[k]];
      y[i] = s;
    }
  }
};

/// The operator Spectra's GenEigsSolver needs: y = W·x for the CSR matrix W.
struct EsnCsrProduct {
  using Scalar = double;  ///< required by Spectra
  const EsnCsr* w;        ///< the matrix
  /// @return the number of rows.
  [[nodiscard]] Index rows() const { return w->size; }
  /// @return the number of columns.
  [[nodiscard]] Index cols() const { return w->size; }
  /// y = W·x.
  void perform_op(const double* x, double* y) const { w->multiply(x, y); }
};

/// SplitMix64's finaliser: independent streams from one seed.
inline std::uint64_t esn_stream(std::uint64_t seed, std::uint64_t stream) noexcept {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/// A uniform draw from [−1, 1] that is never exactly 0.
inline double esn_weight(Rng& rng) noexcept {
  const double v = 2.0 * uniform01(rng) - 1.0;
  return v == 0.0 ? 1.0 : v;
}

/// The unscaled recurrent weights: every entry is nonzero with probability `connectivity`,
/// and every row gets at least one nonzero (a column drawn uniformly when the Bernoulli draws
/// gave none), with values uniform in [−1, 1]. Drawn from the seed alone.
inline EsnCsr esn_recurrent(Index n, double connectivity, std::uint64_t seed) {
  Rng rng(esn_stream(seed, 1));
  EsnCsr w;
  w.size = n;
  w.start.reserve(static_cast<std::size_t>(n) + 1);
  const auto expected = static_cast<std::size_t>(connectivity * static_cast<double>(n) *
                                                 static_cast<double>(n) * 1.1) + static_cast<std::size_t>(n);
  w.column.reserve(expected);
  w.value.reserve(expected);
  w.start.push_back(0);
  for (Index i = 0; i < n; ++i) {
    const std::size_t row_start = w.column.size();
    for (Index j = 0; j < n; ++j)
      if (uniform01(rng) < connectivity) {
        w.column.push_back(static_cast<std::int32_t>(j));
        w.value.push_back(esn_weight(rng));
      }
    if (w.column.size() == row_start) {
      const auto j = std::min<Index>(n - 1, static_cast<Index>(uniform01(rng) * static_cast<double>(n)));
      w.column.push_back(static_cast<std::int32_t>(j));
      w.value.push_back(esn_weight(rng));
    }
    w.start.push_back(static_cast<std::int32_t>(w.column.size()));
  }
  return w;
}

/// The largest |eigenvalue| of W: dense QR iterations up to 64 units, Spectra's restarted
/// Arnoldi on the sparse product above (falling back to the dense solver if it fails).
template <Lazy = void>
double esn_spectral_radius(const EsnCsr& w) {
  const Index n = w.size;
  if (n > 64) {
    EsnCsrProduct op{&w};
    Spectra::GenEigsSolver<EsnCsrProduct> eigs(op, 1, std::min<Index>(n, 20));
    eigs.init();
    eigs.compute(Spectra::SortRule::LargestMagn, 1000, 1e-10);
    if (eigs.info() == Spectra::CompInfo::Successful) return std::abs(eigs.eigenvalues()[0]);
  }
  Matrix dense = Matrix::Zero(n, n);
  for (Index i = 0; i < n; ++i)
    for (auto k = static_cast<std::size_t>(w.start[static_cast<std::size_t>(i)]);
         k < static_cast<std::size_t>(w.start[static_cast<std::size_t>(i) + 1]); ++k)
      dense(i, w.column[k]) += w.value[k];
  Eigen::EigenSolver<Matrix> solver(dense, false);
  require<NumericalError>(solver.info() == Eigen::Success, "Esn::fit",
                          "the eigenvalues of the recurrent weights did not converge");
  return solver.eigenvalues().cwiseAbs().maxCoeff();
}

/// Throws InvalidArgument unless `radius`, the spectral radius of the unscaled recurrent
/// weights, can be scaled to the requested one (it is not below 1e-12).
inline void require_reachable_radius(double radius, Index reservoir, double connectivity,
                                     double requested, const char* where) {
  require(std::isfinite(radius) && radius >= 1e-12, where,
          "the recurrent weights drawn for Params::reservoir = ", reservoir,
          " and Params::connectivity = ", connectivity, " have spectral radius ", radius,
          " (below 1e-12), so Params::spectral_radius = ", requested,
          " cannot be reached (expected a larger reservoir or connectivity, or another seed)");
}

/// Frames per chunk of the harvest: W_in·s(u) and the normal-matrix update run on this many
/// frames at a time (small enough that Eigen's packing buffers are reused, not mapped anew:
/// with 2 720 frames, 128 measured 35 ms of CPU per fit, 256 and more about 70 ms).
inline constexpr Index esn_chunk = 128;

/// One scaled reservoir: what the recurrence needs.
struct EsnReservoir {
  EsnCsr w;         ///< recurrent weights, scaled to the spectral radius
  Matrix input;     ///< N×p input weights, scaled by the input scaling
  Vector bias;      ///< N bias weights
  double leak = 1;  ///< leak rate a

  /// x ← (1 − a)·x + a·tanh(pre + W·x), with pre = W_in·[1; s(u)] on entry (overwritten).
  /// tanh(z) is evaluated as 1 − 2/(e^{2z} + 1) with Eigen's vectorised exp.
  void advance(double* pre, double* x, double* scratch) const noexcept {
    const Index n = w.size;
    w.multiply(x, scratch);
    Eigen::Map<Eigen::ArrayXd> p(pre, n), xs(x, n), wx(scratch, n);
    p = (2.0 * (p + wx)).exp();
    xs = (1.0 - leak) * xs + leak * (1.0 - 2.0 / (p + 1.0));
  }
};

// The training data as the fit needs it: the caller's sequences, their standardisation,
// and which frames are kept (after the washout) and held out (with the search).
struct EsnData {
  std::span<const Matrix> inputs;   // p×Tᵢ
  std::span<const Matrix> outputs;  // q×Tᵢ
  Vector input_mean, input_inverse_scale, output_mean, output_inverse_scale;
  std::vector<Index> kept_from;    // first kept frame of each sequence
  std::vector<Index> held_from;    // first held-out frame of each sequence (Tᵢ if none)
  std::vector<Index> held_column;  // column of each sequence's first held-out frame
  Index train = 0;                 // training frames, all sequences
  Index held = 0;                  // held-out frames, all sequences
  Index longest = 0;               // frames of the longest sequence
  Matrix held_outputs;             // q×held standardised outputs of the held-out frames
};

// Sums over the training frames: the lower triangle of Σ z·zᵀ, Σ z·ŷᵀ, Σ z and Σ ŷ for
// features z = [s(u); x] and standardised outputs ŷ.
struct EsnSums {
  Matrix normal;   // F×F, lower triangle
  Matrix cross;    // F×q
  Vector feature;  // F
  Vector output;   // q

  void zero(Index f, Index q) {
    normal.setZero(f, f);
    cross.setZero(f, q);
    feature.setZero(f);
    output.setZero(q);
  }
};

// Per-candidate (per-thread) work storage, reused from one sequence and chunk to the next.
struct EsnWorkspace {
  Matrix input;          // p×chunk standardised inputs
  Matrix output;         // q×chunk standardised outputs of the training frames
  Matrix pre;            // N×chunk pre-activations
  Matrix features;       // F×chunk features of the training frames
  Vector x, product;     // N
  EsnSums sums;             // over the training frames
  Matrix held_features;  // F×held features of the held-out frames
  Matrix shifted;        // centred normal matrix + λ·n·I
  Eigen::LLT<Matrix> llt;
};

// Runs every sequence through the reservoir from x = 0, chunk by chunk (W_in·s(u) is one
// matrix product per chunk), adds each training frame's features to work.sums and stores the held-out frames' features.
template <Lazy = void>
void esn_harvest(const EsnReservoir& r, const EsnData& data, EsnWorkspace& work) {
  const Index n = r.w.size;
  const Index p = r.input.cols();
  const Index q = data.output_mean.size();
  const Index f = p + n;
  const Index chunk = std::min<Index>(esn_chunk, data.longest);
  work.x.resize(n);
  work.product.resize(n);
  work.input.resize(p, chunk);
  work.pre.resize(n, chunk);
  work.features.resize(f, chunk);
  work.output.resize(q, chunk);
  work.sums.zero(f, q);
  work.held_features.resize(f, data.held);
  for (std::size_t s = 0; s < data.inputs.size(); ++s) {
    const Matrix& u = data.inputs[s];
    const Matrix& y = data.outputs[s];
    const Index frames = u.cols();
    work.x.setZero();
    for (Index begin = 0; begin < frames; begin += chunk) {
      const Index count = std::min(chunk, frames - begin);
      work.input.leftCols(count).array() =
          (u.middleCols(begin, count).colwise() - data.input_mean).array().colwise() *
          data.input_inverse_scale.array();
      work.pre.leftCols(count).noalias() = r.input * work.input.leftCols(count);
      work.pre.leftCols(count).colwise() += r.bias;
      Index train = 0;
      for (Index c = 0; c < count; ++c) {
        const Index t = begin + c;
        r.advance(work.pre.col(c).data(), work.x.data(), work.product.data());
        if (t < data.kept_from[s]) continue;
        if (t < data.held_from[s]) {
          work.features.col(train).head(p) = work.input.col(c);
          work.features.col(train).tail(n) = work.x;
          work.output.col(train).array() =
              (y.col(t) - data.output_mean).array() * data.output_inverse_scale.array();
          ++train;
        } else {
          const Index column = data.held_column[s] + (t - data.held_from[s]);
          work.held_features.col(column).head(p) = work.input.col(c);
          work.held_features.col(column).tail(n) = work.x;
        }
      }
      if (train == 0) continue;
      work.sums.normal.selfadjointView<Eigen::Lower>().rankUpdate(
          work.features.leftCols(train));
      work.sums.cross.noalias() +=
          work.features.leftCols(train) * work.output.leftCols(train).transpose();
      work.sums.feature += work.features.leftCols(train).rowwise().sum();
      work.sums.output += work.output.leftCols(train).rowwise().sum();
    }
  }
}

// Centres the sums over `frames` training frames: work.sums.normal becomes the lower
// triangle of Σ (z − z̄)(z − z̄)ᵀ, cross Σ (z − z̄)(ŷ − ȳ)ᵀ, feature z̄ and output ȳ.
template <Lazy = void>
void esn_centre(EsnWorkspace& work, Index frames) {
  EsnSums& s = work.sums;
  const double count = static_cast<double>(frames);
  s.feature /= count;
  s.output /= count;
  s.normal.selfadjointView<Eigen::Lower>().rankUpdate(s.feature, -count);
  s.cross.noalias() -= count * s.feature * s.output.transpose();
}

}  // namespace detail

/// @brief An echo state network (thesis 4.4.3) whose settings are chosen automatically:
/// a fixed random leaky-tanh reservoir driven by the input, and a linear readout fitted by
/// ridge regression.
///
/// Update, for standardised input s(u) (per channel: minus the training mean, divided by
/// the training standard deviation, or by 1 for a constant channel):
///
///     x ← (1 − a)·x + a·tanh(W_in·[1; s(u)] + W·x),     y = W_out·[1; s(u); x]
///
/// then y is un-standardised with the outputs' training mean and standard deviation.
/// W_in's bias column is uniform in [−bias, bias], its input columns uniform in
/// [−input_scaling, input_scaling]; W is sparse (each entry nonzero with probability
/// `connectivity`, at least one per row, values uniform in [−1, 1]) and rescaled so its
/// largest |eigenvalue| is `spectral_radius`. W and W_in are drawn from `seed` alone, never
/// from the data, so the same seed gives the same network bit for bit.
///
/// The readout minimises Σ‖ŷ − W_out·[1; s(u); x]‖² + λ·n·‖W_out without its bias column‖²
/// over the n states left after dropping the first `washout` of every sequence (on
/// standardised outputs ŷ; λ = `ridge`, per frame as in duet::Linear). The state starts at
/// 0 at the start of every sequence, so nothing crosses from one demonstration into the next.
///
/// With `search.candidates` > 0 (the default) fit first picks the spectral radius, leak
/// rate, input scaling and ridge by validation (duet::EsnSearch), then fits the readout on
/// all frames with the choice; duet::EsnReport says what was chosen. See @ref page_esn.
///
/// Give it a window of past inputs with duet::Windowed<duet::Esn>.
///
/// @par Complexity
/// fit without search: O(T·(N·p + nnz(W) + (N + p)²) + (N + p)³) for T frames, N units and
/// p inputs; with search, that per candidate. step: O(N·p + nnz(W) + q·(N + p)), no
/// allocation.
/// @ingroup mappers
class Esn {
 public:
  /// @brief Settings; all fields have valid defaults.
  struct Params {
    Index reservoir = 200;          ///< units N, ≥ 1
    double spectral_radius = 0.9;   ///< largest |eigenvalue| of W, > 0
    double input_scaling = 1.0;     ///< scale of the input weights (on standardised inputs), > 0
    double leak_rate = 0.3;         ///< leak rate a, in (0, 1]
    double connectivity = 0.1;      ///< probability that an entry of W is nonzero, in (0, 1]
    double bias = 0.2;              ///< scale of the per-unit bias weights, ≥ 0
    double ridge = 1e-6;            ///< readout ridge λ per frame, ≥ 0
    Index washout = 20;             ///< states dropped at the start of each sequence, ≥ 0
    std::uint64_t seed = 1;         ///< seed of W, W_in and the search's candidates
    EsnSearch search{};             ///< automatic settings (on by default)
    Index threads = 0;              ///< worker threads for the search; 0 for one per hardware thread
    ProgressCallback progress{};    ///< told after each search candidate; returning false cancels
  };

  /// @brief Per-stream state: the reservoir state and scratch for one step.
  struct State {
    Vector x;        ///< reservoir state (N values)
    Vector input;    ///< scratch: standardised input (p values)
    Vector pre;      ///< scratch: pre-activation (N values)
    Vector product;  ///< scratch: W·x (N values)
  };

  Esn() = default;
  /// @brief Validates and keeps the settings.
  /// @param params the settings
  /// @throws duet::InvalidArgument naming the bad field
  explicit Esn(const Params& params) : params_(params) { validate(params); }

  /// @brief Draws the reservoir, chooses the settings (unless the search is off) and fits
  /// the readout.
  /// @param inputs p×Tᵢ input sequences, one per demonstration
  /// @param outputs q×Tᵢ output sequences, matching the inputs frame for frame
  /// @return what was chosen (also kept, see report())
  /// @throws duet::InvalidArgument for empty, mismatched or non-finite sequences, a washout
  /// that leaves no frame (or, with the search, no held-out frame), or recurrent weights
  /// whose spectral radius cannot be scaled
  /// @throws duet::Cancelled if the progress callback returns false; the Esn is unchanged
  template <detail::Lazy = void>
  EsnReport fit(std::span<const Matrix> inputs, std::span<const Matrix> outputs);

  /// @return a state for one stream, at the start of a sequence (allocates).
  [[nodiscard]] State initial_state() const {
    const Index n = reservoir_.w.size;
    return State{Vector::Zero(n), Vector::Zero(input_mean_.size()), Vector::Zero(n),
                 Vector::Zero(n)};
  }

  /// @brief Returns the state to the start of a sequence: x = 0.
  /// @param state the stream's state
  /// @rtsafe
  void reset(State& state) const noexcept { state.x.setZero(); }

  /// @brief Advances the reservoir by one input frame and writes the readout.
  /// @param state the stream's state (from initial_state())
  /// @param u the input frame (input_dimension() values)
  /// @param y the output to write (output_dimension() values)
  /// @rtsafe
  void step(State& state, FrameIn u, FrameOut y) const noexcept {
    state.input.array() = (u.array() - input_mean_.array()) * input_inverse_scale_.array();
    state.pre.noalias() = reservoir_.input * state.input;
    state.pre += reservoir_.bias;
    reservoir_.advance(state.pre.data(), state.x.data(), state.product.data());
    y.noalias() = readout_input_ * state.input;
    y.noalias() += readout_state_ * state.x;
    y += readout_bias_;
  }

  /// @brief Replays one sequence from a fresh state, as fit harvests its states (batch
  /// products instead of step's matrix-vector ones, so equal to step up to rounding).
  /// @param inputs p×T input frames
  /// @return q×T outputs
  /// @throws duet::InvalidArgument if the Esn is not fitted or the frames are empty,
  /// non-finite or of another dimension
  template <detail::Lazy = void>
  [[nodiscard]] Matrix predict(FramesIn inputs) const;

  /// @return the input size p (0 before fit).
  [[nodiscard]] Index input_dimension() const noexcept { return input_mean_.size(); }
  /// @return the output size q (0 before fit).
  [[nodiscard]] Index output_dimension() const noexcept { return readout_bias_.size(); }
  /// @return what the last fit chose.
  [[nodiscard]] const EsnReport& report() const noexcept { return report_; }
  /// @return the settings.
  [[nodiscard]] const Params& params() const noexcept { return params_; }

  /// @cond internal
  static constexpr std::string_view serial_name = "Esn";  // @ref page_model_files
  template <class Archive>
  void serialize(Archive& ar) {
    ar(params_.reservoir, params_.spectral_radius, params_.input_scaling, params_.leak_rate,
       params_.connectivity, params_.bias, params_.ridge, params_.washout, params_.seed,
       params_.search.candidates, params_.search.validation_fraction, params_.threads);
    ar.validate([&] { validate(params_); });
    ar(detail::AnyDouble{report_.spectral_radius}, detail::AnyDouble{report_.leak_rate},
       detail::AnyDouble{report_.input_scaling}, detail::AnyDouble{report_.ridge},
       detail::AnyDouble{report_.validation_error}, report_.candidates_tried);
    detail::EsnCsr& w = reservoir_.w;
    ar(w.size, w.start, w.column, w.value, reservoir_.input, reservoir_.bias,
       reservoir_.leak);
    const Index n = w.size;
    ar.check(n >= 0 && n <= std::numeric_limits<std::int32_t>::max() &&
                 (n == 0 ? w.start.size() <= 1 : static_cast<Index>(w.start.size()) == n + 1) &&
                 w.column.size() == w.value.size() &&
                 (w.start.empty() ? w.column.empty()
                                  : w.start.front() == 0 &&
                                        static_cast<std::size_t>(w.start.back()) ==
                                            w.column.size()),
             "Esn's recurrent weights are malformed (", n, " units, ", w.start.size(),
             " row starts, ", w.column.size(), " columns, ", w.value.size(), " values)");
    for (std::size_t i = 0; i + 1 < w.start.size(); ++i)
      ar.check(w.start[i] <= w.start[i + 1], "Esn's row starts decrease at row ", i);
    for (const std::int32_t c : w.column)
      ar.check(c >= 0 && c < n, "Esn's recurrent weights name column ", c,
               " (expected 0 to ", n - 1, ")");
    ar.check(n == 0 || (reservoir_.leak > 0.0 && reservoir_.leak <= 1.0),
             "Esn's leak rate is ", reservoir_.leak, " (expected a value in (0, 1])");
    ar(input_mean_, input_inverse_scale_, readout_input_, readout_state_, readout_bias_);
    const Index p = input_mean_.size(), q = readout_bias_.size();
    ar.check(reservoir_.input.rows() == n && reservoir_.input.cols() == p &&
                 reservoir_.bias.size() == n && input_inverse_scale_.size() == p &&
                 readout_input_.rows() == q && readout_input_.cols() == p &&
                 readout_state_.rows() == q && readout_state_.cols() == n &&
                 (n == 0) == (p == 0) && (p == 0) == (q == 0),
             "Esn sizes disagree (", n, " units, ", p, " inputs, ", q, " outputs)");
  }
  /// @endcond

 private:
  static void validate(const Params& params);
  static detail::EsnReservoir scaled(const detail::EsnCsr& w0, double radius0,
                                     const Matrix& input0, const Vector& bias0,
                                     double spectral_radius, double input_scaling,
                                     double leak_rate, double bias);

  Params params_{};
  EsnReport report_{};
  detail::EsnReservoir reservoir_{};
  Vector input_mean_;
  Vector input_inverse_scale_;
  Matrix readout_input_;  // q×p, un-standardised
  Matrix readout_state_;  // q×N, un-standardised
  Vector readout_bias_;   // q
};

static_assert(Mapper<Esn>);

inline void Esn::validate(const Params& p) {
  const char* where = "Esn::Esn";
  detail::require(p.reservoir >= 1, where, "Params::reservoir is ", p.reservoir,
                  " (expected at least 1)");
  detail::require(p.reservoir <= 46000, where, "Params::reservoir is ", p.reservoir,
                  " (expected at most 46000)");
  detail::require(std::isfinite(p.spectral_radius) && p.spectral_radius > 0.0, where,
                  "Params::spectral_radius is ", p.spectral_radius,
                  " (expected a finite value > 0)");
  detail::require(std::isfinite(p.input_scaling) && p.input_scaling > 0.0, where,
                  "Params::input_scaling is ", p.input_scaling, " (expected a finite value > 0)");
  detail::require(p.leak_rate > 0.0 && p.leak_rate <= 1.0, where, "Params::leak_rate is ",
                  p.leak_rate, " (expected a value in (0, 1])");
  detail::require(p.connectivity > 0.0 && p.connectivity <= 1.0, where,
                  "Params::connectivity is ", p.connectivity, " (expected a value in (0, 1])");
  detail::require(std::isfinite(p.bias) && p.bias >= 0.0, where, "Params::bias is ", p.bias,
                  " (expected a finite value >= 0)");
  detail::require(std::isfinite(p.ridge) && p.ridge >= 0.0, where, "Params::ridge is ", p.ridge,
                  " (expected a finite value >= 0)");
  detail::require(p.washout >= 0, where, "Params::washout is ", p.washout,
                  " (expected at least 0)");
  detail::require(p.search.candidates >= 0, where, "Params::search.candidates is ",
                  p.search.candidates, " (expected at least 0; 0 turns the search off)");
  detail::require(p.search.validation_fraction > 0.0 && p.search.validation_fraction < 1.0,
                  where, "Params::search.validation_fraction is ", p.search.validation_fraction,
                  " (expected a value in (0, 1))");
  detail::require(p.threads >= 0, where, "Params::threads is ", p.threads,
                  " (expected at least 0; 0 for one per hardware thread)");
}

inline detail::EsnReservoir Esn::scaled(const detail::EsnCsr& w0, double radius0,
                                        const Matrix& input0, const Vector& bias0,
                                        double spectral_radius, double input_scaling,
                                        double leak_rate, double bias) {
  detail::EsnReservoir r;
  r.w = w0;
  const double factor = spectral_radius / radius0;
  for (double& v : r.w.value) v *= factor;
  r.input = input_scaling * input0;
  r.bias = bias * bias0;
  r.leak = leak_rate;
  return r;
}

template <detail::Lazy L>
EsnReport Esn::fit(std::span<const Matrix> inputs, std::span<const Matrix> outputs) {
  const char* where = "Esn::fit";
  detail::require_sequences(inputs, outputs, where);
  const Params& P = params_;
  const Index p = inputs[0].rows();
  const Index q = outputs[0].rows();
  const Index n = P.reservoir;
  const bool search = P.search.candidates > 0;

  // Standardisation over all frames of all sequences.
  auto stats = [](std::span<const Matrix> sequences, Vector& mean, Vector& inverse_scale) {
    const Index rows = sequences[0].rows();
    double frames = 0.0;
    mean.setZero(rows);
    for (const Matrix& m : sequences) {
      mean += m.rowwise().sum();
      frames += static_cast<double>(m.cols());
    }
    mean /= frames;
    Vector squares = Vector::Zero(rows);
    for (const Matrix& m : sequences)
      squares += (m.colwise() - mean).rowwise().squaredNorm();
    inverse_scale.resize(rows);
    for (Index i = 0; i < rows; ++i) {
      const double sd = std::sqrt(squares[i] / frames);
      inverse_scale[i] = sd > 1e-12 * std::max(1.0, std::abs(mean[i])) ? 1.0 / sd : 1.0;
    }
  };
  detail::EsnData data;
  data.inputs = inputs;
  data.outputs = outputs;
  stats(inputs, data.input_mean, data.input_inverse_scale);
  stats(outputs, data.output_mean, data.output_inverse_scale);

  // Frames kept after the washout; with the search, the last share of each held out.
  Index kept_total = 0;
  for (std::size_t s = 0; s < inputs.size(); ++s) {
    const Index frames = inputs[s].cols();
    const Index kept_from = std::min(P.washout, frames);
    const Index kept = frames - kept_from;
    const Index held =
        search ? static_cast<Index>(std::floor(P.search.validation_fraction *
                                               static_cast<double>(kept)))
               : 0;
    data.kept_from.push_back(kept_from);
    data.held_from.push_back(frames - held);
    data.held_column.push_back(data.held);
    data.longest = std::max(data.longest, frames);
    data.train += kept - held;
    data.held += held;
    kept_total += kept;
  }
  detail::require(kept_total >= 1, where, "Params::washout is ", P.washout,
                  " frames, which leaves no frame of any sequence to fit (expected a washout "
                  "shorter than the longest sequence)");
  if (search) {
    detail::require(data.train >= 1 && data.held >= 1, where, "the sequences leave ",
                    data.train, " training and ", data.held,
                    " held-out frames after the washout for Params::search (expected at least "
                    "one of each: longer sequences, a shorter washout, another "
                    "search.validation_fraction, or search.candidates = 0)");
    data.held_outputs.resize(q, data.held);
    for (std::size_t s = 0; s < inputs.size(); ++s) {
      const Index held = inputs[s].cols() - data.held_from[s];
      data.held_outputs.middleCols(data.held_column[s], held).array() =
          (outputs[s].rightCols(held).colwise() - data.output_mean).array().colwise() *
          data.output_inverse_scale.array();
    }
  }

  // The reservoir, from the seed alone.
  const detail::EsnCsr w0 = detail::esn_recurrent(n, P.connectivity, P.seed);
  const double radius0 = detail::esn_spectral_radius(w0);
  detail::require_reachable_radius(radius0, n, P.connectivity, P.spectral_radius, where);
  Vector bias0(n);
  {
    Rng rng(detail::esn_stream(P.seed, 2));
    for (Index i = 0; i < n; ++i) bias0[i] = 2.0 * uniform01(rng) - 1.0;
  }
  Matrix input0(n, p);
  {
    Rng rng(detail::esn_stream(P.seed, 3));
    for (Index i = 0; i < n; ++i)
      for (Index j = 0; j < p; ++j) input0(i, j) = 2.0 * uniform01(rng) - 1.0;
  }

  EsnReport report;
  report.spectral_radius = P.spectral_radius;
  report.leak_rate = P.leak_rate;
  report.input_scaling = P.input_scaling;
  report.ridge = P.ridge;

  if (search) {
    // Candidate settings: 0 is Params, the rest a shifted Halton sequence.
    const Index count = P.search.candidates;
    std::vector<std::array<double, 3>> settings(static_cast<std::size_t>(count));
    {
      Rng rng(detail::esn_stream(P.seed, 4));
      const double shift[3] = {uniform01(rng), uniform01(rng), uniform01(rng)};
      const Index bases[3] = {2, 3, 5};
      for (Index c = 0; c < count; ++c) {
        auto& s = settings[static_cast<std::size_t>(c)];
        if (c == 0) {
          s = {P.spectral_radius, P.leak_rate, P.input_scaling};
          continue;
        }
        double h[3];
        for (int d = 0; d < 3; ++d) {
          double scale = 1.0, v = shift[d];
          for (Index i = c; i > 0; i /= bases[d]) {
            scale /= static_cast<double>(bases[d]);
            v += scale * static_cast<double>(i % bases[d]);
          }
          h[d] = v - std::floor(v);
        }
        s = {0.1 * std::pow(15.0, h[0]), 0.05 + 0.95 * h[1], 0.05 * std::pow(100.0, h[2])};
      }
    }
    std::vector<double> ridges;
    for (int e = -8; e <= 1; ++e) ridges.push_back(std::pow(10.0, e));
    if (std::find(ridges.begin(), ridges.end(), P.ridge) == ridges.end())
      ridges.push_back(P.ridge);

    std::vector<double> best_error(static_cast<std::size_t>(count),
                                   std::numeric_limits<double>::infinity());
    std::vector<double> best_ridge(static_cast<std::size_t>(count), P.ridge);
    const Index workers = detail::worker_count(P.threads, count);
    std::vector<detail::EsnWorkspace> spaces(static_cast<std::size_t>(workers));
    const double train_frames = static_cast<double>(data.train);
    auto evaluate = [&](Index c, detail::EsnWorkspace& work) {
      const auto& s = settings[static_cast<std::size_t>(c)];
      const detail::EsnReservoir r =
          scaled(w0, radius0, input0, bias0, s[0], s[2], s[1], P.bias);
      detail::esn_harvest(r, data, work);
      detail::esn_centre(work, data.train);
      work.held_features.colwise() -= work.sums.feature;
      Matrix weights, predicted;
      for (double lambda : ridges) {
        work.shifted = work.sums.normal;
        work.shifted.diagonal().array() += lambda * train_frames;
        work.llt.compute(work.shifted);
        if (work.llt.info() != Eigen::Success) continue;
        weights = work.llt.solve(work.sums.cross);  // F×q
        predicted.noalias() = weights.transpose() * work.held_features;
        predicted.colwise() += work.sums.output;
        const double error = std::sqrt((predicted - data.held_outputs).squaredNorm() /
                                       static_cast<double>(predicted.size()));
        if (std::isfinite(error) && error < best_error[static_cast<std::size_t>(c)]) {
          best_error[static_cast<std::size_t>(c)] = error;
          best_ridge[static_cast<std::size_t>(c)] = lambda;
        }
      }
    };
    Index best = 0;
    for (Index begin = 0; begin < count; begin += workers) {
      const Index batch = std::min(workers, count - begin);
      detail::parallel_for(batch, batch, [&](Index b, Index e, Index worker) {
        for (Index i = b; i < e; ++i)
          evaluate(begin + i, spaces[static_cast<std::size_t>(worker)]);
      });
      for (Index c = begin; c < begin + batch; ++c) {
        if (best_error[static_cast<std::size_t>(c)] < best_error[static_cast<std::size_t>(best)])
          best = c;
        detail::report(P.progress,
                       {"candidates", c + 1, count, best_error[static_cast<std::size_t>(best)]},
                       where);
      }
    }
    const auto& chosen = settings[static_cast<std::size_t>(best)];
    report.spectral_radius = chosen[0];
    report.leak_rate = chosen[1];
    report.input_scaling = chosen[2];
    report.ridge = best_ridge[static_cast<std::size_t>(best)];
    report.validation_error = best_error[static_cast<std::size_t>(best)];
    report.candidates_tried = count;

    // Refit on every kept frame: nothing held out.
    for (std::size_t s = 0; s < inputs.size(); ++s) {
      data.held_from[s] = inputs[s].cols();
      data.held_column[s] = 0;
    }
    data.train += data.held;
    data.held = 0;
  }

  // The readout with the chosen settings on all kept frames.
  detail::EsnReservoir reservoir =
      scaled(w0, radius0, input0, bias0, report.spectral_radius, report.input_scaling,
             report.leak_rate, P.bias);
  detail::EsnWorkspace work;
  detail::esn_harvest(reservoir, data, work);
  detail::esn_centre(work, data.train);
  Matrix& normal = work.sums.normal;
  normal.diagonal().array() += report.ridge * static_cast<double>(data.train);
  Matrix weights;  // F×q on centred features, standardised outputs
  work.llt.compute(normal);
  if (work.llt.info() == Eigen::Success) {
    weights = work.llt.solve(work.sums.cross);
  } else {
    // Singular without a ridge: the minimum-norm solution by the eigendecomposition.
    const Matrix full = normal.selfadjointView<Eigen::Lower>();
    Eigen::SelfAdjointEigenSolver<Matrix> eig(full);
    detail::require<NumericalError>(eig.info() == Eigen::Success, where,
                                    "the readout's normal equations could not be solved");
    const Vector& values = eig.eigenvalues();
    const double cut =
        values.cwiseAbs().maxCoeff() * 1e-12 * static_cast<double>(values.size());
    Vector inverse(values.size());
    for (Index i = 0; i < values.size(); ++i)
      inverse[i] = values[i] > cut ? 1.0 / values[i] : 0.0;
    const Matrix projected = eig.eigenvectors().transpose() * work.sums.cross;
    weights = eig.eigenvectors() * (inverse.asDiagonal() * projected);
  }

  // Fold the standardisation into the readout: y = D_out·(Wᵀ·(z − z̄) + ȳ) + μ_out.
  const Vector out_scale = data.output_inverse_scale.cwiseInverse();
  const Matrix folded = out_scale.asDiagonal() * weights.transpose();  // q×F
  const Vector centre_term = weights.transpose() * work.sums.feature;
  Vector bias = out_scale.cwiseProduct(work.sums.output - centre_term) + data.output_mean;

  reservoir_ = std::move(reservoir);
  input_mean_ = std::move(data.input_mean);
  input_inverse_scale_ = std::move(data.input_inverse_scale);
  readout_input_ = folded.leftCols(p);
  readout_state_ = folded.rightCols(n);
  readout_bias_ = std::move(bias);
  report_ = report;
  return report;
}

template <detail::Lazy L>
Matrix Esn::predict(FramesIn inputs) const {
  const char* where = "Esn::predict";
  detail::require(input_dimension() > 0, where, "the Esn is not fitted (expected fit first)");
  detail::require_frames(inputs, where, "inputs");
  detail::require(inputs.rows() == input_dimension(), where, "inputs have ", inputs.rows(),
                  " channels (expected ", input_dimension(), ")");
  const Index n = reservoir_.w.size;
  const Index frames = inputs.cols();
  const Matrix u =
      (inputs.colwise() - input_mean_).array().colwise() * input_inverse_scale_.array();
  Matrix states(n, frames);
  Matrix pre(n, frames);
  pre.noalias() = reservoir_.input * u;
  pre.colwise() += reservoir_.bias;
  Vector x = Vector::Zero(n), product(n);
  for (Index t = 0; t < frames; ++t) {
    reservoir_.advance(pre.col(t).data(), x.data(), product.data());
    states.col(t) = x;
  }
  Matrix y(readout_bias_.size(), frames);
  y.noalias() = readout_input_ * u;
  y.noalias() += readout_state_ * states;
  y.colwise() += readout_bias_;
  return y;
}

static_assert(Mapper<Windowed<Esn>>);

}  // namespace duet
