#pragma once

/// @file
/// @brief duet::ManifoldSculpting: iterative non-linear dimensionality reduction that scales
/// the unwanted dimensions away while restoring every neighbourhood (Gashler et al. 2007).

#include <duet/core/detail/archive.hpp>
#include <duet/core/detail/lazy.hpp>
#include <duet/core/concepts.hpp>
#include <duet/core/detail/parallel.hpp>
#include <duet/core/error.hpp>
#include <duet/core/progress.hpp>
#include <duet/core/random.hpp>
#include <duet/core/types.hpp>
#include <duet/reduce/detail/neighborhood.hpp>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numbers>
#include <utility>
#include <vector>

namespace duet {
namespace detail::sculpting {

/// Weight of a neighbour not yet adjusted in the current iteration, relative to 1 for one
/// already adjusted. The paper weighs adjusted neighbours higher; a strong preference lets
/// each iteration rebuild the embedding outward from the first frame (measured: 0.002 to
/// 0.005 unroll the swiss roll most reliably, 0.2 and above mostly fail).
inline constexpr double unadjusted_weight = 0.005;
/// Damping of the Gauss-Newton step, as a fraction of the trace of the normal matrix.
inline constexpr double damping = 1e-3;
/// Halvings of a step that does not lower the error before the frame is left in place.
inline constexpr int halvings = 3;
/// Iterations in a row without a relative improvement of the tolerance that end the run.
inline constexpr Index patience = 10;

inline std::size_t at(Index i) noexcept { return static_cast<std::size_t>(i); }

/// arccos on [−1, 1] by the polynomial of Abramowitz & Stegun 4.4.46 (absolute error below
/// 2.2·10⁻⁸): faster than std::acos in the inner loop, and the same on every platform.
inline double arccos(double x) noexcept {
  const double a = std::min(std::abs(x), 1.0);
  double p = -0.0012624911;
  p = p * a + 0.0066700901;
  p = p * a - 0.0170881256;
  p = p * a + 0.0308918810;
  p = p * a - 0.0501743046;
  p = p * a + 0.0889789874;
  p = p * a - 0.2145988016;
  p = p * a + 1.5707963050;
  const double r = std::sqrt(1.0 - a) * p;
  return x < 0.0 ? std::numbers::pi - r : r;
}

/// One neighbour term of a frame i: its neighbour j, the neighbour m of j most collinear
/// with i–j, and what the heuristic preserves about them.
struct Term {
  Index neighbor = 0;      ///< j
  Index far = -1;          ///< m, or −1 when j has no neighbour besides i
  double distance = 0.0;   ///< δ₀ = |x_i − x_j| in the input space
  double angle = 0.0;      ///< θ₀, the angle at j between i and m in the input space
  double cos_angle = 2.0;  ///< cos θ₀ (2 when there is no m: no angle term)
  double near_junk = 0.0;  ///< |J_i − J_j|² over the discarded dimensions at scale 1
  double far_junk = 0.0;   ///< |J_m − J_j|²
  double dot_junk = 0.0;   ///< (J_i − J_j)·(J_m − J_j)
};

/// What every restart shares, built once from the frames.
struct Shared {
  Matrix preserved;         ///< d×N starting coordinates (the kept dimensions)
  std::vector<Term> terms;  ///< k per frame, frame i's at [i·k, (i + 1)·k)
  Index k = 0;
  double eta = 0.0;         ///< η, the mean neighbour distance
  double junk_share = 0.0;  ///< Σ |J_i − J_j|² / Σ δ₀², the discarded dimensions' share
};

/// Breadth-first search along the neighbour lists (each frame's own neighbours, nearest
/// first) from `source`, continued from the lowest-numbered frame not yet reached until all
/// are. Writes the visiting order and each frame's parent (−1 for a root) and returns the
/// last frame reached from `source` itself (one of the farthest from it).
inline Index breadth_first(const NeighborGraph& graph, Index source, std::vector<Index>& order,
                           std::vector<Index>& parent) {
  const Index n = graph.size(), k = graph.k();
  std::vector<char> reached(at(n), 0);
  parent.assign(at(n), -1);
  order.clear();
  order.reserve(at(n));
  order.push_back(source);
  reached[at(source)] = 1;
  Index next_root = 0, last = -1;
  for (std::size_t head = 0; head < at(n); ++head) {
    if (head == order.size()) {  // the rest is not reachable along neighbour lists
      if (last < 0) last = order.back();
      while (reached[at(next_root)]) ++next_root;
      reached[at(next_root)] = 1;
      order.push_back(next_root);
    }
    const Index u = order[head];
    for (Index a = 0; a < k; ++a) {
      const Index v = graph.indices(a, u);
      if (reached[at(v)]) continue;
      reached[at(v)] = 1;
      parent[at(v)] = u;
      order.push_back(v);
    }
  }
  return last < 0 ? order.back() : last;
}

/// A central frame: the middle of a long breadth-first path, found by two sweeps, the
/// first from a frame drawn with `seed`.
inline Index central_frame(const NeighborGraph& graph, std::uint64_t seed) {
  const Index n = graph.size();
  Rng rng(seed);
  const Index first =
      std::min(n - 1, static_cast<Index>(uniform01(rng) * static_cast<double>(n)));
  std::vector<Index> order, parent;
  const Index end = breadth_first(graph, breadth_first(graph, first, order, parent), order,
                                  parent);
  Index length = 0;
  for (Index v = end; parent[at(v)] >= 0; v = parent[at(v)]) ++length;
  Index centre = end;
  for (Index step = 0; step < length / 2; ++step) centre = parent[at(centre)];
  return centre;
}

/// Centres the frames, rotates them onto their principal axes (decreasing variance) when
/// `prealign`, finds every neighbour's most collinear partner, and fills the terms.
template <Lazy = void>
Shared build(FramesIn frames, const NeighborGraph& graph, Index d, bool prealign,
             const char* where) {
  const Index n = frames.cols(), channels = frames.rows(), k = graph.k();
  const Vector mean = frames.rowwise().mean();
  Matrix y = frames.colwise() - mean;
  if (prealign) {
    Eigen::SelfAdjointEigenSolver<Matrix> eigen(y * y.transpose());
    require<NumericalError>(eigen.info() == Eigen::Success, where,
                            "the eigen-solver of the PCA pre-alignment did not converge");
    const Matrix axes = eigen.eigenvectors().rowwise().reverse();
    y = (axes.transpose() * y).eval();
  }
  Shared shared;
  shared.k = k;
  shared.preserved = y.topRows(d);
  const Matrix junk = y.bottomRows(channels - d);
  shared.terms.resize(at(n * k));
  double sum = 0.0, squares = 0.0, junk_squares = 0.0;
  Vector u(channels), v(channels);
  for (Index i = 0; i < n; ++i)
    for (Index a = 0; a < k; ++a) {
      Term& t = shared.terms[at(i * k + a)];
      const Index j = graph.indices(a, i);
      t.neighbor = j;
      t.distance = graph.distances(a, i);
      sum += t.distance;
      squares += t.distance * t.distance;
      u = y.col(i) - y.col(j);
      // The neighbour m of j (other than i) that makes the angle i–j–m closest to π.
      double lowest = std::numeric_limits<double>::infinity();
      for (Index b = 0; b < k; ++b) {
        const Index m = graph.indices(b, j);
        if (m == i) continue;
        v = y.col(m) - y.col(j);
        const double c = u.dot(v) / (t.distance * graph.distances(b, j));
        if (c < lowest) {
          lowest = c;
          t.far = m;
        }
      }
      if (channels > d) t.near_junk = (junk.col(i) - junk.col(j)).squaredNorm();
      junk_squares += t.near_junk;
      if (t.far < 0) continue;
      t.cos_angle = std::clamp(lowest, -1.0, 1.0);
      t.angle = arccos(t.cos_angle);
      if (channels > d) {
        t.far_junk = (junk.col(t.far) - junk.col(j)).squaredNorm();
        t.dot_junk = (junk.col(i) - junk.col(j)).dot(junk.col(t.far) - junk.col(j));
      }
    }
  shared.eta = sum / static_cast<double>(n * k);
  shared.junk_share = junk_squares / squares;
  return shared;
}

/// One restart's sculpting: the moving coordinates, the adjustment order and the kernels,
/// with the embedding dimension a compile-time constant for 1, 2 and 3
/// (Dim = Eigen::Dynamic otherwise).
template <int Dim>
class Sculptor {
 public:
  /// Prepares a run that adjusts the frames breadth first from `start` in every iteration.
  Sculptor(const Shared& shared, const NeighborGraph& graph, Index start)
      : s_(shared),
        x_(shared.preserved),
        dim_(shared.preserved.rows()),
        weights_(shared.terms.size()),
        near_(at(shared.k * dim_)),
        edge_(at(shared.k * dim_)),
        inv_far_(at(shared.k)),
        near_junk_(at(shared.k)),
        dot_junk_(at(shared.k)),
        gradient_(at(dim_)),
        normal_(at(dim_ * dim_)),
        step_(at(dim_)),
        start_(at(dim_)),
        u_(at(dim_)),
        g_(at(dim_)),
        inv_scale_(1.0 / (2.0 * shared.eta)) {
    std::vector<Index> parent;
    breadth_first(graph, start, order_, parent);
    const Index n = x_.cols(), k = s_.k;
    std::vector<Index> rank(at(n));
    for (Index r = 0; r < n; ++r) rank[at(order_[at(r)])] = r;
    for (Index i = 0; i < n; ++i)
      for (Index a = 0; a < k; ++a)
        weights_[at(i * k + a)] =
            rank[at(s_.terms[at(i * k + a)].neighbor)] < rank[at(i)] ? 1.0 : unadjusted_weight;
  }

  /// Multiplies the kept coordinates by the c ≥ 1 (one Newton step from 1) that brings the
  /// mean neighbour distance, with the discarded dimensions at scale² `s2`, back to η.
  void restore_mean_distance(double s2) {
    const Index n = x_.cols(), k = s_.k, dim = dimension();
    const double* x = x_.data();
    double f = 0.0, slope = 0.0;
    for (Index i = 0; i < n; ++i) {
      const double* xi = x + i * dim;
      const Term* terms = s_.terms.data() + i * k;
      for (Index a = 0; a < k; ++a) {
        const double* xj = x + terms[a].neighbor * dim;
        double pp = 0.0;
        for (Index c = 0; c < dim; ++c) pp += (xi[c] - xj[c]) * (xi[c] - xj[c]);
        const double r = std::sqrt(pp + s2 * terms[a].near_junk);
        f += r;
        if (r > 0.0) slope += pp / r;
      }
    }
    const double target = s_.eta * static_cast<double>(n * k);
    if (f < target && slope > 0.0) x_ *= 1.0 + (target - f) / slope;
  }

  /// One sweep: adjusts every frame once in the fixed order; returns the mean error.
  double iterate(double s2) {
    double total = 0.0;
    for (const Index i : order_) total += adjust(i, s2);
    return total / static_cast<double>(x_.cols());
  }

  /// @return the current coordinates, d×N.
  [[nodiscard]] const Matrix& coordinates() const noexcept { return x_; }

 private:
  [[nodiscard]] Index dimension() const noexcept {
    if constexpr (Dim > 0)
      return Dim;
    else
      return dim_;
  }

  // Copies what stays fixed while frame i moves: its neighbours, their partners' offsets,
  // and the discarded dimensions' contributions at the current scale.
  void gather(Index i, double s2) {
    const Index k = s_.k, dim = dimension();
    const double* x = x_.data();
    const Term* terms = s_.terms.data() + i * k;
    const double floor = tiny_ * s_.eta * s_.eta;
    for (Index a = 0; a < k; ++a) {
      const Term& t = terms[a];
      const double* xj = x + t.neighbor * dim;
      double* near = near_.data() + a * dim;
      for (Index c = 0; c < dim; ++c) near[c] = xj[c];
      near_junk_[at(a)] = s2 * t.near_junk;
      if (t.far < 0) continue;
      const double* xm = x + t.far * dim;
      double* edge = edge_.data() + a * dim;
      double vv = s2 * t.far_junk;
      for (Index c = 0; c < dim; ++c) {
        edge[c] = xm[c] - xj[c];
        vv += edge[c] * edge[c];
      }
      inv_far_[at(a)] = 1.0 / std::sqrt(std::max(vv, floor));
      dot_junk_[at(a)] = s2 * t.dot_junk;
    }
  }

  // The error ε_i of frame i at `x` with the gathered neighbourhood; with `derivatives`,
  // also gradient_ = Σ w·r·∇r and the upper triangle of normal_ = Σ w·∇r·∇rᵀ over the
  // residuals r (distance and active angle terms).
  double error(Index i, const double* x, bool derivatives) {
    const Index k = s_.k, dim = dimension();
    const Term* terms = s_.terms.data() + i * k;
    const double* weights = weights_.data() + i * k;
    constexpr double inv_pi = 1.0 / std::numbers::pi;
    const double floor = tiny_ * s_.eta * s_.eta;
    // u = x − x_j and one residual's gradient: on the stack for a fixed dimension.
    double fixed_u[Dim > 0 ? Dim : 1], fixed_g[Dim > 0 ? Dim : 1];
    double* du = fixed_u;
    double* dg = fixed_g;
    if constexpr (Dim <= 0) {
      du = u_.data();
      dg = g_.data();
    }
    if (derivatives) {
      std::fill(gradient_.begin(), gradient_.end(), 0.0);
      std::fill(normal_.begin(), normal_.end(), 0.0);
    }
    double e = 0.0;
    for (Index a = 0; a < k; ++a) {
      const Term& t = terms[a];
      const double w = weights[a];
      const double* near = near_.data() + a * dim;
      double uu = near_junk_[at(a)];
      for (Index c = 0; c < dim; ++c) {
        du[c] = x[c] - near[c];
        uu += du[c] * du[c];
      }
      uu = std::max(uu, floor);
      const double inv_d = 1.0 / std::sqrt(uu);
      const double rd = (uu * inv_d - t.distance) * inv_scale_;
      e += w * rd * rd;
      if (derivatives) {
        const double f = inv_scale_ * inv_d;
        for (Index c = 0; c < dim; ++c) dg[c] = du[c] * f;
        accumulate(w, rd, dg);
      }
      if (t.far < 0) continue;
      const double* edge = edge_.data() + a * dim;
      double dot = dot_junk_[at(a)];
      for (Index c = 0; c < dim; ++c) dot += du[c] * edge[c];
      const double cosine = dot * inv_d * inv_far_[at(a)];
      if (!(cosine > t.cos_angle)) continue;  // at least as straight as at the start: free
      const double cc = std::min(cosine, 1.0);
      const double rt = (t.angle - arccos(cc)) * inv_pi;
      e += w * rt * rt;
      if (derivatives) {  // ∇θ = −∇cos θ / sin θ, ∇cos θ = v/(|u||v|) − cos θ · u/|u|²
        const double f = inv_pi / std::max(std::sqrt(1.0 - cc * cc), 1e-9);
        const double a1 = f * inv_d * inv_far_[at(a)], a2 = f * cosine * inv_d * inv_d;
        for (Index c = 0; c < dim; ++c) dg[c] = edge[c] * a1 - du[c] * a2;
        accumulate(w, rt, dg);
      }
    }
    return e;
  }

  void accumulate(double w, double r, const double* g) {
    const Index dim = dimension();
    for (Index c = 0; c < dim; ++c) {
      gradient_[at(c)] += w * r * g[c];
      for (Index b = c; b < dim; ++b) normal_[at(c * dim + b)] += w * g[c] * g[b];
    }
  }

  // Solves (normal_ + λ·trace·I)·step_ = −gradient_ by Cholesky; false if singular.
  bool solve() {
    const Index dim = dimension();
    double trace = 0.0;
    for (Index c = 0; c < dim; ++c) trace += normal_[at(c * dim + c)];
    if (!(trace > 0.0)) return false;
    for (Index c = 0; c < dim; ++c) normal_[at(c * dim + c)] += damping * trace;
    for (Index c = 0; c < dim; ++c) {  // upper triangle becomes R with normal_ = Rᵀ·R
      double diagonal = normal_[at(c * dim + c)];
      for (Index r = 0; r < c; ++r) diagonal -= normal_[at(r * dim + c)] * normal_[at(r * dim + c)];
      if (!(diagonal > 0.0)) return false;
      const double root = std::sqrt(diagonal);
      normal_[at(c * dim + c)] = root;
      for (Index b = c + 1; b < dim; ++b) {
        double value = normal_[at(c * dim + b)];
        for (Index r = 0; r < c; ++r) value -= normal_[at(r * dim + c)] * normal_[at(r * dim + b)];
        normal_[at(c * dim + b)] = value / root;
      }
    }
    for (Index c = 0; c < dim; ++c) {  // Rᵀ·z = −g
      double value = -gradient_[at(c)];
      for (Index r = 0; r < c; ++r) value -= normal_[at(r * dim + c)] * step_[at(r)];
      step_[at(c)] = value / normal_[at(c * dim + c)];
    }
    for (Index c = dim - 1; c >= 0; --c) {  // R·step = z
      double value = step_[at(c)];
      for (Index b = c + 1; b < dim; ++b) value -= normal_[at(c * dim + b)] * step_[at(b)];
      step_[at(c)] = value / normal_[at(c * dim + c)];
    }
    return true;
  }

  // Hill-climbs frame i: one damped Gauss-Newton step, halved until the error falls (at
  // most `halvings` times, else the frame stays). Returns the frame's error afterwards.
  double adjust(Index i, double s2) {
    const Index dim = dimension();
    double* x = x_.data() + i * dim;
    gather(i, s2);
    const double e = error(i, x, true);
    if (!solve()) return e;
    for (Index c = 0; c < dim; ++c) start_[at(c)] = x[c];
    double fraction = 1.0;
    for (int h = 0; h <= halvings; ++h, fraction *= 0.5) {
      for (Index c = 0; c < dim; ++c) x[c] = start_[at(c)] + fraction * step_[at(c)];
      const double trial = error(i, x, false);
      if (trial < e) return trial;
    }
    for (Index c = 0; c < dim; ++c) x[c] = start_[at(c)];
    return e;
  }

  static constexpr double tiny_ = 1e-24;
  const Shared& s_;
  Matrix x_;
  Index dim_;
  std::vector<Index> order_;
  std::vector<double> weights_;
  std::vector<double> near_, edge_, inv_far_, near_junk_, dot_junk_;
  std::vector<double> gradient_, normal_, step_, start_, u_, g_;
  double inv_scale_;
};

/// The iteration schedule of one restart: squash, restore, then refine until the error
/// stops improving.
template <int Dim>
class Run {
 public:
  Run(const Shared& shared, const NeighborGraph& graph, Index start, double scale_rate,
      double tolerance)
      : sculptor_(shared, graph, start),
        share_(shared.junk_share),
        scale_(shared.junk_share > tolerance ? 1.0 : 0.0),
        rate_(scale_rate),
        tolerance_(tolerance) {}

  /// Runs one iteration (nothing once finished).
  void step() {
    if (finished_) return;
    if (scale_ > 0.0) {
      scale_ *= rate_;
      // Negligible once their share of the squared neighbour distances is within tolerance.
      if (scale_ * scale_ * share_ <= tolerance_) scale_ = 0.0;
      sculptor_.restore_mean_distance(scale_ * scale_);
    }
    last_error_ = sculptor_.iterate(scale_ * scale_);
    if (scale_ > 0.0) return;
    if (last_error_ < best_error_) {
      best_error_ = last_error_;
      best_ = sculptor_.coordinates();
    }
    if (last_error_ < reference_ * (1.0 - tolerance_) - 1e-12) {
      reference_ = last_error_;
      stalled_ = 0;
    } else if (++stalled_ >= patience) {
      finished_ = converged_ = true;
    }
  }

  [[nodiscard]] bool finished() const noexcept { return finished_; }
  [[nodiscard]] bool converged() const noexcept { return converged_; }
  [[nodiscard]] double last_error() const noexcept { return last_error_; }
  /// @return the error of result(): the best after the discarded dimensions were dropped,
  ///         else the last.
  [[nodiscard]] double result_error() const noexcept {
    return best_.size() > 0 ? best_error_ : last_error_;
  }
  /// @return the coordinates with the lowest error after the drop, else the current ones.
  [[nodiscard]] Matrix result() const { return best_.size() > 0 ? best_ : sculptor_.coordinates(); }

 private:
  Sculptor<Dim> sculptor_;
  double share_, scale_, rate_, tolerance_;
  double last_error_ = 0.0;
  double best_error_ = std::numeric_limits<double>::infinity();
  double reference_ = std::numeric_limits<double>::infinity();
  Matrix best_;
  Index stalled_ = 0;
  bool finished_ = false, converged_ = false;
};

/// The outcome of the iterations, before orientation.
struct Outcome {
  Matrix embedding;
  Index iterations = 0;
  double error = 0.0;
  bool converged = false;
};

/// Runs `restarts` sculptings in lockstep (restart r starting from the r-th frame of the
/// breadth-first order from the central frame), `threads` at a time, reporting once per
/// iteration, and returns the one with the lowest error (the first among equals). Restarts
/// still running when another has converged with a lower error are abandoned.
template <int Dim>
Outcome sculpt(const Shared& shared, const NeighborGraph& graph, std::uint64_t seed,
               Index restarts, double scale_rate, double tolerance, Index max_iterations,
               Index threads, const ProgressCallback& progress, const char* where) {
  const Index n = graph.size();
  std::vector<Index> around, parent;
  breadth_first(graph, central_frame(graph, seed), around, parent);
  std::vector<Run<Dim>> runs;
  runs.reserve(at(restarts));
  for (Index r = 0; r < restarts; ++r)
    runs.emplace_back(shared, graph, around[at(r % n)], scale_rate, tolerance);
  const Index workers = worker_count(threads, restarts);
  Outcome out;
  while (out.iterations < max_iterations) {
    parallel_for(restarts, workers, [&](Index begin, Index end, Index) {
      for (Index r = begin; r < end; ++r) runs[at(r)].step();
    });
    ++out.iterations;
    // Done when every restart has finished, or one has converged and none still running
    // does better than it so far.
    double error = std::numeric_limits<double>::infinity();
    double converged = std::numeric_limits<double>::infinity();
    for (const Run<Dim>& run : runs) {
      error = std::min(error, run.last_error());
      if (run.converged()) converged = std::min(converged, run.result_error());
    }
    bool done = true;
    for (const Run<Dim>& run : runs)
      if (!run.finished() && !(run.result_error() >= converged)) done = false;
    report(progress, {"iterations", out.iterations, max_iterations, error}, where);
    if (done) break;
  }
  std::size_t chosen = 0;
  for (std::size_t r = 1; r < runs.size(); ++r)
    if (runs[r].result_error() < runs[chosen].result_error()) chosen = r;
  out.embedding = runs[chosen].result();
  out.error = runs[chosen].result_error();
  out.converged = runs[chosen].converged();
  return out;
}

/// Centres the embedding, rotates it onto its principal axes (decreasing variance) and
/// flips every row so that its entry of largest magnitude is positive.
template <Lazy = void>
void orient(Matrix& y) {
  y = (y.colwise() - y.rowwise().mean()).eval();
  Eigen::SelfAdjointEigenSolver<Matrix> eigen(y * y.transpose());
  if (eigen.info() == Eigen::Success) {
    const Matrix axes = eigen.eigenvectors().rowwise().reverse();
    y = (axes.transpose() * y).eval();
  }
  for (Index r = 0; r < y.rows(); ++r) {
    Index largest = 0;
    for (Index c = 1; c < y.cols(); ++c)
      if (std::abs(y(r, c)) > std::abs(y(r, largest))) largest = c;
    if (y(r, largest) < 0.0) y.row(r) *= -1.0;
  }
}

}  // namespace detail::sculpting

/// @brief Manifold Sculpting: iteratively scales the unwanted dimensions out of the data
/// while a hill climber restores every frame's neighbourhood.
///
/// `fit` finds the k nearest neighbours of every frame and records, for each neighbour j of
/// a frame i, the distance δ₀ and the angle θ₀ at j between i and the neighbour m of j most
/// collinear with i–j (the angle closest to π); η is the mean neighbour distance. With
/// `Params::pca_prealign` the frames are first rotated onto their principal axes, so the
/// dimensions to discard are the trailing ones (otherwise the first `dimension` channels
/// are kept). Then every iteration
/// 1. multiplies the discarded dimensions by σ = `Params::scale_rate` and scales the kept
///    ones up so that the mean neighbour distance is η again, and
/// 2. adjusts each frame's kept coordinates, in breadth-first order, to lower its error
///    ε_i = Σ_j w_ij [((δ_ij − δ₀_ij)/(2η))² + (max(0, θ₀_ij − θ_ij)/π)²]:
///    an angle only counts when it closes (straightening is free), as in the paper, and
///    w_ij is 1 for neighbours already adjusted in this iteration and 0.005 for the others.
///
/// The embedding is the kept coordinates.
///
/// @par What differs from the paper and from waffles
/// - One breadth-first order for all iterations, from a central frame (the middle of a long
///   breadth-first path found from a frame drawn with `Params::seed`), rather than a new
///   random start each time. Growing the embedding outward from one place keeps every
///   neighbourhood's orientation consistent with its neighbours'; with a new start each
///   iteration the swiss roll folds on most seeds (measured).
/// - The hill climber takes one damped Gauss-Newton step on ε_i (analytic derivatives),
///   halved up to three times until ε_i falls, instead of trying ± a global learning rate
///   along each axis. Neighbours stay put during the step, so their offsets and the
///   discarded dimensions' fixed contributions are computed once per frame.
/// - Stopping: the discarded dimensions count as negligible once their share of the
///   squared neighbour distances, scale² · Σ|J_i − J_j|² / Σδ₀², is at most
///   `Params::tolerance`; they are then dropped (scale 0), at once if that holds from the
///   start (flat data). The iterations then go on until 10 in a row have not lowered the
///   mean error by a fraction `tolerance` (and by at least 10⁻¹²), and the iterate with the
///   lowest mean error is kept.
/// - `Params::restarts` sculptings run side by side (on `Params::threads` threads): restart
///   r starts from the r-th frame in breadth-first order from the central frame (r = 0 is
///   the central frame itself), and the one with the lowest final error is kept (the first
///   among equals). A sculpting that folds ends with a clearly higher error, so two
///   restarts unroll the swiss roll far more reliably than one (measured).
///
/// @par Orientation
/// The embedding is centred and rotated onto its principal axes (row 0 has the most
/// variance), and each row is flipped so that its entry of largest magnitude is positive
/// (the first such entry when several tie): the same frames and settings always give the
/// same matrix.
///
/// @par Determinism
/// The same frames, settings and seed give a bit-identical embedding and report, whatever
/// the number of threads: every restart is computed on its own, and the choice between
/// them does not depend on the threads.
///
/// @par Complexity
/// O(N·k·(D + k) + D²·N) to set up, then O(R·N·k·d) per iteration for R restarts. The
/// squashing takes ln(tolerance / share)/(2·ln σ) iterations, share being the discarded
/// dimensions' initial share of the squared distances (at most 344 with the defaults; 310
/// for the swiss roll), the refinement at least 10 more. There is no out-of-sample
/// projection: use duet::NeighborProjector to place new frames.
///
/// @par Limitations
/// Sculpting is a local heuristic: on a few swiss-roll samples whose neighbourhood graph
/// links two layers of the roll it folds (about 1 in 20 at N = 1000, k = 14), and with few
/// neighbours for the dimension (k = 10 on an unevenly sampled plane, or d ≥ 3 with real
/// discarded dimensions) the restoration can amplify its own errors.
///
/// @par References
/// Gashler, Ventura & Martinez, "Iterative non-linear dimensionality reduction with
/// manifold sculpting", Advances in Neural Information Processing Systems 20, 2007.
/// @ingroup reducers
class ManifoldSculpting {
 public:
  /// @brief Settings; all fields have valid defaults.
  struct Params {
    Index k = 14;                 ///< neighbours per frame, 1 ≤ k < N
    Index dimension = 2;          ///< embedding dimension d, 1 ≤ d ≤ D
    double scale_rate = 0.99;     ///< σ, discarded dimensions' factor per iteration, in (0, 1)
    bool pca_prealign = true;     ///< rotate onto the principal axes before sculpting
    double tolerance = 1e-3;      ///< convergence threshold in (0, 1), see the class description
    Index max_iterations = 1000;  ///< cap on the iterations, ≥ 1
    Index restarts = 2;           ///< sculptings run side by side, the best kept, ≥ 1
    std::uint64_t seed = 1;       ///< seed of the search for the central frame
    Index threads = 0;            ///< threads for the restarts; 0 for one per hardware thread
    ProgressCallback progress{};  ///< told after every iteration; returning false cancels
  };

  /// @brief How the iterations ended.
  struct Report {
    Index iterations = 0;    ///< iterations run, at most Params::max_iterations
    double error = 0.0;      ///< mean error ε over the frames of the returned embedding
    bool converged = false;  ///< whether its stopping rule was met before the cap
  };

  ManifoldSculpting() = default;
  /// @brief Validates and keeps the settings.
  /// @param params the settings
  /// @throws duet::InvalidArgument naming the bad field
  explicit ManifoldSculpting(const Params& params) : params_(params) {
    constexpr const char* where = "ManifoldSculpting::ManifoldSculpting";
    detail::require(params.k >= 1, where, "Params::k is ", params.k, " (expected at least 1)");
    detail::require(params.dimension >= 1, where, "Params::dimension is ", params.dimension,
                    " (expected at least 1)");
    detail::require(params.scale_rate > 0.0 && params.scale_rate < 1.0, where,
                    "Params::scale_rate is ", params.scale_rate,
                    " (expected a factor in (0, 1))");
    detail::require(params.tolerance > 0.0 && params.tolerance < 1.0, where,
                    "Params::tolerance is ", params.tolerance,
                    " (expected a fraction in (0, 1))");
    detail::require(params.max_iterations >= 1, where, "Params::max_iterations is ",
                    params.max_iterations, " (expected at least 1)");
    detail::require(params.restarts >= 1, where, "Params::restarts is ", params.restarts,
                    " (expected at least 1)");
    detail::require(params.threads >= 0, where, "Params::threads is ", params.threads,
                    " (expected 0 for all hardware threads, or a positive count)");
  }

  /// @brief Learns the embedding of the frames.
  /// @param frames D×N training frames, one per column
  /// @return how the iterations ended (also kept as report())
  /// @throws duet::InvalidArgument if the frames are empty or not finite, D < dimension,
  ///         N < dimension + 2, k ≥ N, two frames are identical, or the neighbourhood graph
  ///         is disconnected
  /// @throws duet::NumericalError if the pre-alignment's eigen-solver fails
  /// @throws duet::Cancelled if the progress callback returns false
  /// @post On any exception the object is unchanged.
  /// @par Complexity
  /// See the class description.
  template <detail::Lazy = void>
  Report fit(FramesIn frames) {
    constexpr const char* where = "ManifoldSculpting::fit";
    detail::require_manifold_input(frames, params_.k, params_.dimension, where);
    const detail::NeighborGraph graph = detail::neighbor_graph(frames, params_.k, where);
    std::vector<Index> labels;
    const Index components = detail::connected_components(graph, labels);
    detail::require(components == 1, where, "the neighbourhood graph has ", components,
                    " components with Params::k = ", params_.k,
                    " (expected one connected graph; increase k)");
    const detail::sculpting::Shared shared =
        detail::sculpting::build(frames, graph, params_.dimension, params_.pca_prealign, where);
    detail::sculpting::Outcome outcome;
    switch (params_.dimension) {
      case 1: outcome = sculpt<1>(shared, graph); break;
      case 2: outcome = sculpt<2>(shared, graph); break;
      case 3: outcome = sculpt<3>(shared, graph); break;
      default: outcome = sculpt<Eigen::Dynamic>(shared, graph); break;
    }
    detail::sculpting::orient(outcome.embedding);
    // Commit only after everything succeeded.
    embedding_ = std::move(outcome.embedding);
    report_ = {outcome.iterations, outcome.error, outcome.converged};
    input_dimension_ = frames.rows();
    return report_;
  }

  /// @return the d×N coordinates of the training frames.
  [[nodiscard]] const Matrix& embedding() const noexcept { return embedding_; }
  /// @return the embedding dimension d (0 before fit).
  [[nodiscard]] Index dimension() const noexcept { return embedding_.rows(); }
  /// @return the number of channels D (0 before fit).
  [[nodiscard]] Index input_dimension() const noexcept { return input_dimension_; }
  /// @return the settings.
  [[nodiscard]] const Params& params() const noexcept { return params_; }
  /// @return how the last successful fit ended (all zero before fit).
  [[nodiscard]] const Report& report() const noexcept { return report_; }

  /// @cond internal
  static constexpr std::string_view serial_name = "ManifoldSculpting";  // @ref page_model_files
  template <class Archive>
  void serialize(Archive& ar) {
    ar(params_.k, params_.dimension, params_.scale_rate, params_.pca_prealign,
       params_.tolerance, params_.max_iterations, params_.restarts, params_.seed,
       params_.threads);
    ar.validate([&] { ManifoldSculpting check(params_); });
    ar(embedding_, report_.iterations, detail::AnyDouble{report_.error}, report_.converged,
       input_dimension_);
    const Index d = embedding_.rows();
    ar.check((d == 0 || d == params_.dimension) && input_dimension_ >= 0 &&
                 (d == 0) == (input_dimension_ == 0),
             "ManifoldSculpting sizes disagree (a ", d, "-row embedding, ", input_dimension_,
             " channels, Params::dimension ", params_.dimension, ")");
  }
  /// @endcond

 private:
  template <int Dim>
  detail::sculpting::Outcome sculpt(const detail::sculpting::Shared& shared,
                                    const detail::NeighborGraph& graph) const {
    return detail::sculpting::sculpt<Dim>(shared, graph, params_.seed, params_.restarts,
                                          params_.scale_rate, params_.tolerance,
                                          params_.max_iterations, params_.threads,
                                          params_.progress, "ManifoldSculpting::fit");
  }

  Params params_{};
  Matrix embedding_;
  Report report_{};
  Index input_dimension_ = 0;
};

static_assert(Reducer<ManifoldSculpting>);

}  // namespace duet
