#pragma once

/// @file
/// @brief Adam and L-BFGS on a flat parameter vector, for duet::Mlp and usable on their own.
///
/// An objective is any callable `double f(const Vector& x, Vector& gradient)` that returns
/// f(x) and writes ∇f(x) into `gradient` (already sized like `x`).

#include <duet/core/error.hpp>
#include <duet/core/types.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace duet::detail {

/// @brief Settings of duet::detail::Adam; the defaults are Kingma & Ba's and scikit-learn's.
struct AdamParams {
  double learning_rate = 1e-3;  ///< step size, > 0
  double beta1 = 0.9;           ///< decay of the first-moment estimate, in [0, 1)
  double beta2 = 0.999;         ///< decay of the second-moment estimate, in [0, 1)
  double epsilon = 1e-8;        ///< added to the root of the second moment, > 0
};

/// @brief The Adam update rule (Kingma & Ba 2015) on a flat parameter vector, in the form
/// scikit-learn uses: the bias corrections fold into the step size,
/// lrₜ = lr·√(1 − β₂ᵗ)/(1 − β₁ᵗ), and x ← x − lrₜ·m/(√v + ε).
///
/// The caller computes each gradient (a minibatch's, or the full one) and passes it to
/// update(); Adam keeps only the two moment estimates and the step count.
/// @par Complexity
/// O(n) per update, no allocation after construction.
class Adam {
 public:
  Adam() = default;
  /// @brief Zero moments for `n` parameters.
  /// @param n the parameter count, ≥ 1
  /// @param params the settings
  /// @throws duet::InvalidArgument naming a bad setting
  explicit Adam(Index n, const AdamParams& params = {})
      : params_(params), m_(Vector::Zero(n)), v_(Vector::Zero(n)) {
    require(n >= 1, "Adam::Adam", "n is ", n, " (expected at least 1 parameter)");
    require(std::isfinite(params.learning_rate) && params.learning_rate > 0.0, "Adam::Adam",
            "AdamParams::learning_rate is ", params.learning_rate, " (expected a value > 0)");
    require(params.beta1 >= 0.0 && params.beta1 < 1.0, "Adam::Adam", "AdamParams::beta1 is ",
            params.beta1, " (expected a value in [0, 1))");
    require(params.beta2 >= 0.0 && params.beta2 < 1.0, "Adam::Adam", "AdamParams::beta2 is ",
            params.beta2, " (expected a value in [0, 1))");
    require(std::isfinite(params.epsilon) && params.epsilon > 0.0, "Adam::Adam",
            "AdamParams::epsilon is ", params.epsilon, " (expected a value > 0)");
  }

  /// @brief One Adam step along `gradient`.
  /// @param x the parameters, updated in place (n values)
  /// @param gradient the gradient at `x` (n values)
  void update(Vector& x, const Vector& gradient) noexcept {
    ++steps_;
    const double t = static_cast<double>(steps_);
    const double b1 = params_.beta1, b2 = params_.beta2;
    m_.array() = b1 * m_.array() + (1.0 - b1) * gradient.array();
    v_.array() = b2 * v_.array() + (1.0 - b2) * gradient.array().square();
    const double rate =
        params_.learning_rate * std::sqrt(1.0 - std::pow(b2, t)) / (1.0 - std::pow(b1, t));
    x.array() -= rate * m_.array() / (v_.array().sqrt() + params_.epsilon);
  }

  /// @return the number of updates made so far.
  [[nodiscard]] Index steps() const noexcept { return steps_; }
  /// @return the settings.
  [[nodiscard]] const AdamParams& params() const noexcept { return params_; }

 private:
  AdamParams params_{};
  Vector m_, v_;
  Index steps_ = 0;
};

/// @brief What adam_minimize() and lbfgs_minimize() report.
struct MinimizeResult {
  double value = 0.0;       ///< f at the returned point
  Index iterations = 0;     ///< iterations made
  Index evaluations = 0;    ///< objective evaluations made
  /// a tolerance was met before the iteration limit (for L-BFGS also: no lower point could
  /// be found, which happens at a minimum to machine precision)
  bool converged = false;
};

/// @brief Runs full-gradient Adam from `x` for at most `iterations` steps.
///
/// Stops early when the gradient's largest entry falls to `gradient_tolerance` or below.
/// @tparam F an objective `double(const Vector&, Vector&)`
/// @param f the objective
/// @param x the start, overwritten with the last iterate
/// @param iterations the step limit, ≥ 1
/// @param params Adam's settings
/// @param gradient_tolerance the stopping threshold on ‖∇f‖∞, ≥ 0
/// @return the final value and counts
/// @throws duet::InvalidArgument for bad settings
template <class F>
MinimizeResult adam_minimize(F&& f, Vector& x, Index iterations, const AdamParams& params = {},
                             double gradient_tolerance = 0.0) {
  require(iterations >= 1, "adam_minimize", "iterations is ", iterations,
          " (expected at least 1)");
  Adam adam(x.size(), params);
  Vector gradient(x.size());
  MinimizeResult result;
  for (Index i = 0; i < iterations; ++i) {
    result.value = f(static_cast<const Vector&>(x), gradient);
    ++result.evaluations;
    if (gradient.lpNorm<Eigen::Infinity>() <= gradient_tolerance) {
      result.converged = true;
      return result;
    }
    adam.update(x, gradient);
    ++result.iterations;
  }
  result.value = f(static_cast<const Vector&>(x), gradient);
  ++result.evaluations;
  return result;
}

/// @brief Settings of duet::detail::Lbfgs.
struct LbfgsParams {
  Index memory = 10;                ///< correction pairs kept, ≥ 1
  double relative_tolerance = 1e-6; ///< converged when (f₀ − f₁) ≤ tol·max(|f₀|, |f₁|), ≥ 0
  double gradient_tolerance = 0.0;  ///< converged when ‖∇f‖∞ ≤ this, ≥ 0
  double c1 = 1e-4;                 ///< sufficient-decrease (Armijo) constant, in (0, c2)
  double c2 = 0.9;                  ///< curvature constant of the strong Wolfe conditions, in (c1, 1)
  Index max_line_search = 25;       ///< objective evaluations per line search, ≥ 1
};

/// @brief How one L-BFGS iteration ended.
enum class LbfgsStatus {
  Running,    ///< a step was taken and no tolerance is met yet
  Converged,  ///< a step was taken and a tolerance is met
  Stalled,    ///< no step lowering f could be found, even along the steepest descent
};

/// @brief Limited-memory BFGS (Nocedal & Wright, Numerical Optimization, 2nd ed., alg. 7.4)
/// with a line search satisfying the strong Wolfe conditions (alg. 3.5 and 3.6, with
/// safeguarded cubic interpolation), driven one iteration at a time.
///
/// Call start() once at the initial point, then iterate() until it stops returning
/// LbfgsStatus::Running (or until the caller stops, e.g. for early stopping). The first
/// step has length 1/‖∇f‖ along −∇f; later ones start from the unit step, with the initial
/// Hessian scaled by sᵀy / yᵀy. When a line search fails the memory is cleared and the
/// steepest descent tried once more before the run reports LbfgsStatus::Stalled.
/// @par Complexity
/// O(m·n) per iteration plus the objective evaluations (usually one); no allocation after
/// start().
class Lbfgs {
 public:
  Lbfgs() = default;
  /// @brief Prepares storage for `n` parameters.
  /// @param n the parameter count, ≥ 1
  /// @param params the settings
  /// @throws duet::InvalidArgument naming a bad setting
  explicit Lbfgs(Index n, const LbfgsParams& params = {}) : params_(params) {
    constexpr const char* where = "Lbfgs::Lbfgs";
    require(n >= 1, where, "n is ", n, " (expected at least 1 parameter)");
    require(params.memory >= 1, where, "LbfgsParams::memory is ", params.memory,
            " (expected at least 1)");
    require(params.relative_tolerance >= 0.0, where, "LbfgsParams::relative_tolerance is ",
            params.relative_tolerance, " (expected a value >= 0)");
    require(params.gradient_tolerance >= 0.0, where, "LbfgsParams::gradient_tolerance is ",
            params.gradient_tolerance, " (expected a value >= 0)");
    require(params.c1 > 0.0 && params.c1 < params.c2 && params.c2 < 1.0, where,
            "LbfgsParams::c1 is ", params.c1, " and c2 is ", params.c2,
            " (expected 0 < c1 < c2 < 1)");
    require(params.max_line_search >= 1, where, "LbfgsParams::max_line_search is ",
            params.max_line_search, " (expected at least 1)");
    s_.resize(n, params.memory);
    y_.resize(n, params.memory);
    rho_.resize(params.memory);
    alpha_.resize(params.memory);
    gradient_.resize(n);
    direction_.resize(n);
    trial_x_.resize(n);
    trial_gradient_.resize(n);
    best_x_.resize(n);
    best_gradient_.resize(n);
  }

  /// @brief Evaluates the objective at the starting point and clears the memory.
  /// @tparam F an objective `double(const Vector&, Vector&)`
  /// @param f the objective
  /// @param x the starting point (n values)
  /// @return f(x)
  template <class F>
  double start(F&& f, const Vector& x) {
    value_ = f(x, gradient_);
    evaluations_ = 1;
    stored_ = 0;
    newest_ = -1;
    iterations_ = 0;
    return value_;
  }

  /// @brief One iteration: a search direction from the memory, a strong Wolfe line search
  /// along it, and a memory update.
  /// @tparam F an objective `double(const Vector&, Vector&)`
  /// @param f the objective
  /// @param x the current point (the one given to start() or left by the last iterate()),
  /// moved to the new point
  /// @return how the iteration ended
  template <class F>
  LbfgsStatus iterate(F&& f, Vector& x) {
    if (gradient_.lpNorm<Eigen::Infinity>() <= params_.gradient_tolerance)
      return LbfgsStatus::Converged;
    const double before = value_;
    bool steepest = stored_ == 0;
    direction_from_memory();
    double slope = gradient_.dot(direction_);
    if (!(slope < 0.0)) {  // not a descent direction (rounding): restart from −g
      stored_ = 0;
      direction_from_memory();
      slope = gradient_.dot(direction_);
      steepest = true;
    }
    double step = steepest ? 1.0 / std::max(gradient_.norm(), 1e-300) : 1.0;
    if (steepest) step = std::min(step, 1.0);
    if (!line_search(f, x, step, slope)) {
      if (steepest) return LbfgsStatus::Stalled;
      stored_ = 0;  // the memory misled us; try the steepest descent once
      direction_from_memory();
      slope = gradient_.dot(direction_);
      step = std::min(1.0, 1.0 / std::max(gradient_.norm(), 1e-300));
      if (!line_search(f, x, step, slope)) return LbfgsStatus::Stalled;
    }
    ++iterations_;
    const double decrease = before - value_;
    if (decrease <= params_.relative_tolerance * std::max(std::abs(before), std::abs(value_)) ||
        gradient_.lpNorm<Eigen::Infinity>() <= params_.gradient_tolerance)
      return LbfgsStatus::Converged;
    return LbfgsStatus::Running;
  }

  /// @return f at the current point.
  [[nodiscard]] double value() const noexcept { return value_; }
  /// @return ∇f at the current point.
  [[nodiscard]] const Vector& gradient() const noexcept { return gradient_; }
  /// @return the objective evaluations since start().
  [[nodiscard]] Index evaluations() const noexcept { return evaluations_; }
  /// @return the iterations completed since start().
  [[nodiscard]] Index iterations() const noexcept { return iterations_; }
  /// @return the settings.
  [[nodiscard]] const LbfgsParams& params() const noexcept { return params_; }

 private:
  // direction_ = −H·g by the two-loop recursion over the stored pairs, newest first.
  void direction_from_memory() {
    direction_ = -gradient_;
    const Index m = s_.cols();
    for (Index k = 0; k < stored_; ++k) {
      const Index i = (newest_ - k + m) % m;
      alpha_[i] = rho_[i] * s_.col(i).dot(direction_);
      direction_ -= alpha_[i] * y_.col(i);
    }
    if (stored_ > 0) direction_ *= gamma_;
    for (Index k = stored_ - 1; k >= 0; --k) {
      const Index i = (newest_ - k + m) % m;
      const double beta = rho_[i] * y_.col(i).dot(direction_);
      direction_ += (alpha_[i] - beta) * s_.col(i);
    }
  }

  // Evaluates the trial point x + step·direction into trial_x_ / trial_gradient_.
  template <class F>
  double trial(F&& f, const Vector& x, double step, double& slope) {
    trial_x_ = x + step * direction_;
    const double value = f(static_cast<const Vector&>(trial_x_), trial_gradient_);
    ++evaluations_;
    slope = trial_gradient_.dot(direction_);
    return value;
  }

  // Moves to the accepted trial point and stores the correction pair.
  void accept(Vector& x, double value) {
    const Index m = s_.cols();
    const Index next = (newest_ + 1) % m;
    s_.col(next) = trial_x_ - x;
    y_.col(next) = trial_gradient_ - gradient_;
    const double sy = s_.col(next).dot(y_.col(next));
    const double yy = y_.col(next).squaredNorm();
    if (sy > std::numeric_limits<double>::epsilon() * yy && yy > 0.0) {
      rho_[next] = 1.0 / sy;
      gamma_ = sy / yy;
      newest_ = next;
      stored_ = std::min<Index>(stored_ + 1, m);
    }
    x.swap(trial_x_);
    gradient_.swap(trial_gradient_);
    value_ = value;
  }

  // A point satisfying the strong Wolfe conditions along direction_, from x with f = value_
  // and slope φ'(0) = slope0 < 0. On success moves x there and returns true. If the search
  // runs out of evaluations it still takes the lowest point seen that satisfies the
  // sufficient-decrease condition, when there is one.
  template <class F>
  bool line_search(F&& f, Vector& x, double step, double slope0) {
    const double f0 = value_;
    const double c1 = params_.c1, c2 = params_.c2;
    double best_value = f0;
    bool have_best = false;
    auto remember = [&](double value, double step_) {
      if (value < best_value && value <= f0 + c1 * step_ * slope0) {
        best_value = value;
        best_x_ = trial_x_;
        best_gradient_ = trial_gradient_;
        have_best = true;
      }
    };
    auto accept_best = [&]() {
      if (!have_best) return false;
      trial_x_ = best_x_;
      trial_gradient_ = best_gradient_;
      accept(x, best_value);
      return true;
    };
    double prev_step = 0.0, prev_value = f0, prev_slope = slope0;
    double lo = 0.0, f_lo = f0, d_lo = slope0, hi = 0.0, f_hi = 0.0, d_hi = 0.0;
    bool zooming = false;
    Index left = params_.max_line_search;
    // Bracketing phase.
    while (!zooming) {
      if (left-- <= 0) return accept_best();
      double slope = 0.0;
      const double value = trial(f, x, step, slope);
      if (!std::isfinite(value)) {  // overshot into overflow: shrink
        lo = prev_step; f_lo = prev_value; d_lo = prev_slope;
        step = prev_step + 0.1 * (step - prev_step);
        if (step - prev_step <= 1e-16 * std::max(1.0, step)) return accept_best();
        continue;
      }
      remember(value, step);
      if (value > f0 + c1 * step * slope0 || (prev_step > 0.0 && value >= prev_value)) {
        lo = prev_step; f_lo = prev_value; d_lo = prev_slope;
        hi = step; f_hi = value; d_hi = slope;
        zooming = true;
        break;
      }
      if (std::abs(slope) <= -c2 * slope0) {
        accept(x, value);
        return true;
      }
      if (slope >= 0.0) {
        lo = step; f_lo = value; d_lo = slope;
        hi = prev_step; f_hi = prev_value; d_hi = prev_slope;
        zooming = true;
        break;
      }
      prev_step = step; prev_value = value; prev_slope = slope;
      step *= 4.0;
    }
    // Zoom phase: lo always satisfies sufficient decrease and has the lowest value so far.
    while (left-- > 0) {
      const double width = hi - lo;
      if (std::abs(width) <= 1e-16 * std::max(1.0, std::abs(lo))) break;
      double candidate = cubic_minimizer(lo, f_lo, d_lo, hi, f_hi, d_hi);
      const double a = std::min(lo, hi), b = std::max(lo, hi), margin = 0.1 * (b - a);
      if (!std::isfinite(candidate) || candidate < a + margin || candidate > b - margin)
        candidate = 0.5 * (lo + hi);
      double slope = 0.0;
      const double value = trial(f, x, candidate, slope);
      remember(value, candidate);
      if (!std::isfinite(value) || value > f0 + c1 * candidate * slope0 || value >= f_lo) {
        hi = candidate; f_hi = std::isfinite(value) ? value : std::numeric_limits<double>::max();
        d_hi = std::isfinite(slope) ? slope : 0.0;
      } else {
        if (std::abs(slope) <= -c2 * slope0) {
          accept(x, value);
          return true;
        }
        if (slope * (hi - lo) >= 0.0) {
          hi = lo; f_hi = f_lo; d_hi = d_lo;
        }
        lo = candidate; f_lo = value; d_lo = slope;
      }
    }
    return accept_best();
  }

  // The minimiser of the cubic through (a, fa, da) and (b, fb, db) (N&W eq. 3.59).
  static double cubic_minimizer(double a, double fa, double da, double b, double fb,
                                double db) noexcept {
    const double d1 = da + db - 3.0 * (fa - fb) / (a - b);
    const double radicand = d1 * d1 - da * db;
    if (!(radicand >= 0.0)) return std::numeric_limits<double>::quiet_NaN();
    const double d2 = (b > a ? 1.0 : -1.0) * std::sqrt(radicand);
    return b - (b - a) * (db + d2 - d1) / (db - da + 2.0 * d2);
  }

  LbfgsParams params_{};
  Matrix s_, y_;
  Vector rho_, alpha_;
  Vector gradient_, direction_, trial_x_, trial_gradient_, best_x_, best_gradient_;
  double value_ = 0.0;
  double gamma_ = 1.0;
  Index stored_ = 0;
  Index newest_ = -1;
  Index evaluations_ = 0;
  Index iterations_ = 0;
};

/// @brief Runs L-BFGS from `x` until a tolerance is met, it stalls, or `iterations` pass.
/// @tparam F an objective `double(const Vector&, Vector&)`
/// @param f the objective
/// @param x the start, overwritten with the last iterate
/// @param iterations the iteration limit, ≥ 1
/// @param params the settings
/// @return the final value and counts
/// @throws duet::InvalidArgument for bad settings
template <class F>
MinimizeResult lbfgs_minimize(F&& f, Vector& x, Index iterations,
                              const LbfgsParams& params = {}) {
  require(iterations >= 1, "lbfgs_minimize", "iterations is ", iterations,
          " (expected at least 1)");
  Lbfgs solver(x.size(), params);
  solver.start(f, x);
  MinimizeResult result;
  LbfgsStatus status = LbfgsStatus::Running;
  while (status == LbfgsStatus::Running && solver.iterations() < iterations)
    status = solver.iterate(f, x);
  result.value = solver.value();
  result.iterations = solver.iterations();
  result.evaluations = solver.evaluations();
  result.converged = status != LbfgsStatus::Running;
  return result;
}

}  // namespace duet::detail
