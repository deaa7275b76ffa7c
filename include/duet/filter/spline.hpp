#pragma once

/// @file
/// @brief One-dimensional splines: cubic interpolating (natural, clamped, not-a-knot ends),
/// Akima, Catmull-Rom, and the penalised regression (smoothing) spline with an optional
/// choice of its penalty by generalised cross-validation; duet::Spline holds any of them.
///
/// Every kind is a piecewise cubic on the knots, so all share one evaluator: the interval
/// is found by binary search (O(log n)), nothing is allocated, nothing throws. Outside
/// [x.front(), x.back()] every spline extrapolates with its end polynomial (scipy's default).
/// See @ref page_splines for when to use which.

#include <duet/core/error.hpp>
#include <duet/core/types.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>
#include <utility>
#include <vector>

namespace duet {

/// @brief How a cubic interpolating spline ends.
/// @ingroup filters
enum class SplineEnd {
  Natural,   ///< zero second derivative at both ends
  Clamped,   ///< given first derivatives at both ends
  NotAKnot,  ///< continuous third derivative at the second and the last-but-one knot
};

/// @brief Every spline kind the library has (the thesis's six, 6.6).
/// @ingroup filters
enum class SplineKind {
  Natural,     ///< duet::CubicSpline with SplineEnd::Natural
  Clamped,     ///< duet::CubicSpline with SplineEnd::Clamped
  NotAKnot,    ///< duet::CubicSpline with SplineEnd::NotAKnot
  Akima,       ///< duet::AkimaSpline
  CatmullRom,  ///< duet::CatmullRomSpline
  Penalized,   ///< duet::SmoothingSpline, the penalised regression spline
};

/// @brief Settings for make_spline(); all fields have valid defaults.
/// @ingroup filters
struct SplineParams {
  SplineKind kind = SplineKind::Penalized;  ///< which spline to fit
  double start_slope = 0.0;  ///< Clamped only: dy/dx at the first knot
  double end_slope = 0.0;    ///< Clamped only: dy/dx at the last knot
  double lambda = -1.0;      ///< Penalized only: roughness penalty >= 0; negative = choose by GCV
};

namespace detail {

/// Throws InvalidArgument unless x and y are at least 2 finite knots, x strictly increasing.
inline void require_knots(std::span<const double> x, std::span<const double> y,
                          const char* where) {
  require(x.size() == y.size(), where, "x has ", x.size(), " values but y has ", y.size(),
          " (expected the same size)");
  require(x.size() >= 2, where, "x has ", x.size(), " knots (expected at least 2)");
  for (std::size_t i = 0; i < x.size(); ++i) {
    require(std::isfinite(x[i]), where, "x[", i, "] is ", x[i], " (expected a finite value)");
    require(std::isfinite(y[i]), where, "y[", i, "] is ", y[i], " (expected a finite value)");
    if (i > 0)
      require(x[i] > x[i - 1], where, "x[", i, "] is ", x[i], ", not greater than x[", i - 1,
              "] = ", x[i - 1], " (expected strictly increasing knots)");
  }
}

/// A piecewise cubic on knots x: on [x_i, x_{i+1}) it is
/// c[4i] + c[4i+1]·u + c[4i+2]·u² + c[4i+3]·u³ with u = t − x_i; the first and last pieces
/// extend beyond the ends.
class PiecewiseCubic {
 public:
  PiecewiseCubic() = default;
  PiecewiseCubic(std::vector<double> x, std::vector<double> c)
      : x_(std::move(x)), c_(std::move(c)) {}

  /// The value (order 0) or the order-th derivative; orders above 3 are 0, below 0 the value.
  /// NaN when empty.
  [[nodiscard]] double operator()(double t, int order = 0) const noexcept {
    if (x_.size() < 2) return std::numeric_limits<double>::quiet_NaN();
    // The last knot ≤ t among x_0 … x_{n−2} (the first piece for t < x_1, the last for
    // t ≥ x_{n−2}); at an interior knot, the piece to its right (as scipy's PPoly).
    const auto it = std::upper_bound(x_.begin() + 1, x_.end() - 1, t);
    const auto i = static_cast<std::size_t>(it - x_.begin() - 1);
    const double u = t - x_[i];
    const double* c = c_.data() + 4 * i;
    switch (order <= 0 ? 0 : order) {
      case 0: return c[0] + u * (c[1] + u * (c[2] + u * c[3]));
      case 1: return c[1] + u * (2.0 * c[2] + u * 3.0 * c[3]);
      case 2: return 2.0 * c[2] + 6.0 * c[3] * u;
      case 3: return 6.0 * c[3];
      default: return 0.0;
    }
  }
  [[nodiscard]] std::span<const double> knots() const noexcept { return x_; }
  [[nodiscard]] std::span<const double> coefficients() const noexcept { return c_; }

 private:
  std::vector<double> x_;
  std::vector<double> c_;
};

/// The cubic Hermite interpolant of (x, y) with slopes s at the knots.
inline PiecewiseCubic hermite(std::span<const double> x, std::span<const double> y,
                              std::span<const double> s) {
  const std::size_t n = x.size();
  std::vector<double> c(4 * (n - 1));
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double h = x[i + 1] - x[i];
    const double m = (y[i + 1] - y[i]) / h;
    c[4 * i] = y[i];
    c[4 * i + 1] = s[i];
    c[4 * i + 2] = (3.0 * m - 2.0 * s[i] - s[i + 1]) / h;
    c[4 * i + 3] = (s[i] + s[i + 1] - 2.0 * m) / (h * h);
  }
  return {std::vector<double>(x.begin(), x.end()), std::move(c)};
}

/// Solves the tridiagonal system (sub-diagonal dl, diagonal d, super-diagonal du) for b in
/// place by Gaussian elimination with partial pivoting (LAPACK's dgtsv). O(n). Returns false
/// for a singular system. The arrays are overwritten.
inline bool solve_tridiagonal(std::vector<double>& dl, std::vector<double>& d,
                              std::vector<double>& du, std::vector<double>& b) {
  const std::size_t n = d.size();
  if (n == 0) return true;
  std::vector<double> du2(n, 0.0);  // second super-diagonal from row interchanges
  for (std::size_t i = 0; i + 1 < n; ++i) {
    if (std::abs(d[i]) >= std::abs(dl[i])) {
      if (d[i] == 0.0) return false;
      const double fact = dl[i] / d[i];
      d[i + 1] -= fact * du[i];
      b[i + 1] -= fact * b[i];
    } else {
      const double fact = d[i] / dl[i];
      d[i] = dl[i];
      const double temp = d[i + 1];
      d[i + 1] = du[i] - fact * temp;
      if (i + 2 < n) {
        du2[i] = du[i + 1];
        du[i + 1] = -fact * du2[i];
      }
      du[i] = temp;
      const double bt = b[i];
      b[i] = b[i + 1];
      b[i + 1] = bt - fact * b[i + 1];
    }
  }
  if (d[n - 1] == 0.0) return false;
  b[n - 1] /= d[n - 1];
  if (n > 1) b[n - 2] = (b[n - 2] - du[n - 2] * b[n - 1]) / d[n - 2];
  for (std::size_t k = n - 2; k-- > 0;)
    b[k] = (b[k] - du[k] * b[k + 1] - du2[k] * b[k + 2]) / d[k];
  return true;
}

/// The knot slopes of scipy's CubicSpline with the given ends.
inline std::vector<double> cubic_slopes(std::span<const double> x, std::span<const double> y,
                                        SplineEnd end, double start_slope, double end_slope) {
  const std::size_t n = x.size();
  std::vector<double> h(n - 1), m(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    h[i] = x[i + 1] - x[i];
    m[i] = (y[i + 1] - y[i]) / h[i];
  }
  if (end == SplineEnd::NotAKnot && n == 2) return {m[0], m[0]};  // the line (scipy)
  if (end == SplineEnd::NotAKnot && n == 3) {
    // The one parabola through the three points (scipy): p' = m0 + c·(2t − x0 − x1).
    const double c = (m[1] - m[0]) / (x[2] - x[0]);
    return {m[0] - c * h[0], m[0] + c * h[0], m[0] + c * (h[0] + 2.0 * h[1])};
  }
  std::vector<double> dl(n - 1, 0.0), d(n, 0.0), du(n - 1, 0.0), b(n, 0.0);
  // Interior rows: C2 continuity at x_i (scipy's formulation in slopes).
  for (std::size_t i = 1; i + 1 < n; ++i) {
    dl[i - 1] = h[i];
    d[i] = 2.0 * (h[i - 1] + h[i]);
    du[i] = h[i - 1];
    b[i] = 3.0 * (h[i] * m[i - 1] + h[i - 1] * m[i]);
  }
  switch (end) {
    case SplineEnd::Natural:  // f''(x_0) = 0: 2·s_0 + s_1 = 3·m_0; likewise at the end
      d[0] = 2.0;
      du[0] = 1.0;
      b[0] = 3.0 * m[0];
      dl[n - 2] = 1.0;
      d[n - 1] = 2.0;
      b[n - 1] = 3.0 * m[n - 2];
      break;
    case SplineEnd::Clamped:
      d[0] = 1.0;
      b[0] = start_slope;
      d[n - 1] = 1.0;
      b[n - 1] = end_slope;
      break;
    case SplineEnd::NotAKnot: {  // f''' continuous at x_1 and x_{n−2} (scipy's rows)
      const double d0 = x[2] - x[0];
      d[0] = h[1];
      du[0] = d0;
      b[0] = ((h[0] + 2.0 * d0) * h[1] * m[0] + h[0] * h[0] * m[1]) / d0;
      const double d1 = x[n - 1] - x[n - 3];
      dl[n - 2] = d1;
      d[n - 1] = h[n - 3];
      b[n - 1] = (h[n - 2] * h[n - 2] * m[n - 3] + (2.0 * d1 + h[n - 2]) * h[n - 3] * m[n - 2]) / d1;
      break;
    }
  }
  const bool ok = solve_tridiagonal(dl, d, du, b);
  require<NumericalError>(ok, "CubicSpline", "the slope system is singular");
  return b;
}

/// Reinsch's natural cubic smoothing spline on fixed knots x (n ≥ 3): with h_i = x_{i+1} − x_i,
/// Q (n×(n−2)) the second divided differences and R ((n−2)×(n−2)) tridiagonal, the fitted
/// values are g = y − λ·Q·γ where (R + λ·QᵀQ)·γ = Qᵀy and γ are the second derivatives at the
/// interior knots. M = R + λ·QᵀQ is pentadiagonal and positive definite: banded LDLᵀ, O(n).
/// tr(I − A) = λ·tr(M⁻¹·QᵀQ) uses only the central band of M⁻¹ (Hutchinson & de Hoog 1985).
class SmoothingSystem {
 public:
  SmoothingSystem(std::span<const double> x, std::span<const double> y)
      : x_(x), y_(y), n_(x.size()), m_(x.size() - 2) {
    h_.resize(n_ - 1);
    for (std::size_t i = 0; i + 1 < n_; ++i) h_[i] = x[i + 1] - x[i];
    r0_.resize(m_);
    r1_.assign(m_, 0.0);
    p0_.resize(m_);
    p1_.assign(m_, 0.0);
    p2_.assign(m_, 0.0);
    qty_.resize(m_);
    // Column j of Q (interior knot j+1) has a_j, b_j, c_j in rows j, j+1, j+2.
    const auto a = [&](std::size_t j) { return 1.0 / h_[j]; };
    const auto b = [&](std::size_t j) { return -1.0 / h_[j] - 1.0 / h_[j + 1]; };
    const auto c = [&](std::size_t j) { return 1.0 / h_[j + 1]; };
    for (std::size_t j = 0; j < m_; ++j) {
      r0_[j] = (h_[j] + h_[j + 1]) / 3.0;
      if (j + 1 < m_) r1_[j] = h_[j + 1] / 6.0;
      p0_[j] = a(j) * a(j) + b(j) * b(j) + c(j) * c(j);
      if (j + 1 < m_) p1_[j] = b(j) * a(j + 1) + c(j) * b(j + 1);
      if (j + 2 < m_) p2_[j] = c(j) * a(j + 2);
      qty_[j] = (y[j + 2] - y[j + 1]) / h_[j + 1] - (y[j + 1] - y[j]) / h_[j];
    }
    dd_.resize(m_);
    l1_.assign(m_, 0.0);
    l2_.assign(m_, 0.0);
    gamma_.resize(m_);
    g_.resize(n_);
    s0_.resize(m_);
    s1_.assign(m_, 0.0);
    s2_.assign(m_, 0.0);
  }

  /// A natural scale of λ: tr R / tr QᵀQ, where the two terms of M weigh the same.
  [[nodiscard]] double scale() const {
    double r = 0.0, p = 0.0;
    for (std::size_t j = 0; j < m_; ++j) {
      r += r0_[j];
      p += p0_[j];
    }
    return r / p;
  }

  /// Fits at λ ≥ 0: fills gamma_ and g_; returns false if M could not be factorised or the
  /// fit is not finite.
  bool solve(double lambda) {
    for (std::size_t i = 0; i < m_; ++i) {
      const double e0 = r0_[i] + lambda * p0_[i];
      const double e1 = r1_[i] + lambda * p1_[i];
      const double e2 = lambda * p2_[i];
      double di = e0;
      if (i >= 1) di -= l1_[i - 1] * l1_[i - 1] * dd_[i - 1];
      if (i >= 2) di -= l2_[i - 2] * l2_[i - 2] * dd_[i - 2];
      if (!(di > 0.0)) return false;
      dd_[i] = di;
      double off = e1;
      if (i >= 1) off -= l2_[i - 1] * l1_[i - 1] * dd_[i - 1];
      l1_[i] = i + 1 < m_ ? off / di : 0.0;
      l2_[i] = i + 2 < m_ ? e2 / di : 0.0;
    }
    for (std::size_t i = 0; i < m_; ++i) {  // L z = Qᵀy
      double z = qty_[i];
      if (i >= 1) z -= l1_[i - 1] * gamma_[i - 1];
      if (i >= 2) z -= l2_[i - 2] * gamma_[i - 2];
      gamma_[i] = z;
    }
    for (std::size_t i = 0; i < m_; ++i) gamma_[i] /= dd_[i];
    for (std::size_t k = m_; k-- > 0;) {  // Lᵀ γ = D⁻¹ z
      if (k + 1 < m_) gamma_[k] -= l1_[k] * gamma_[k + 1];
      if (k + 2 < m_) gamma_[k] -= l2_[k] * gamma_[k + 2];
    }
    for (std::size_t i = 0; i < n_; ++i) {  // g = y − λ·Q·γ
      double qg = 0.0;
      if (i < m_) qg += gamma_[i] / h_[i];
      if (i >= 1 && i - 1 < m_) qg += gamma_[i - 1] * (-1.0 / h_[i - 1] - 1.0 / h_[i]);
      if (i >= 2) qg += gamma_[i - 2] / h_[i - 1];
      g_[i] = y_[i] - lambda * qg;
      if (!std::isfinite(g_[i])) return false;  // λ so large that the system overflowed
    }
    lambda_ = lambda;
    return true;
  }

  /// After solve(): RSS = Σ (y − g)².
  [[nodiscard]] double rss() const {
    double s = 0.0;
    for (std::size_t i = 0; i < n_; ++i) s += (y_[i] - g_[i]) * (y_[i] - g_[i]);
    return s;
  }

  /// After solve(): n − tr A = λ·tr(M⁻¹·QᵀQ), from the central band of M⁻¹.
  [[nodiscard]] double residual_dof() {
    // Σ = M⁻¹ = L⁻ᵀ D⁻¹ L⁻¹ satisfies LᵀΣ = D⁻¹L⁻¹, upper part: for j ≥ i,
    // Σ_ij = δ_ij / D_i − L1_i·Σ_{i+1,j} − L2_i·Σ_{i+2,j}.
    for (std::size_t i = m_; i-- > 0;) {
      const double a11 = i + 1 < m_ ? s0_[i + 1] : 0.0;  // Σ_{i+1,i+1}
      const double a12 = i + 2 < m_ ? s1_[i + 1] : 0.0;  // Σ_{i+1,i+2}
      const double a22 = i + 2 < m_ ? s0_[i + 2] : 0.0;  // Σ_{i+2,i+2}
      s2_[i] = i + 2 < m_ ? -l1_[i] * a12 - l2_[i] * a22 : 0.0;
      s1_[i] = i + 1 < m_ ? -l1_[i] * a11 - l2_[i] * a12 : 0.0;
      s0_[i] = 1.0 / dd_[i] - l1_[i] * s1_[i] - l2_[i] * s2_[i];
    }
    double tr = 0.0;
    for (std::size_t i = 0; i < m_; ++i)
      tr += s0_[i] * p0_[i] + 2.0 * (s1_[i] * p1_[i] + s2_[i] * p2_[i]);
    return lambda_ * tr;
  }

  /// After solve(): GCV(λ) = n·RSS / (n − tr A)².
  [[nodiscard]] double gcv() {
    const double r = residual_dof();
    return static_cast<double>(n_) * rss() / (r * r);
  }

  /// After solve(): the fitted natural cubic spline.
  [[nodiscard]] PiecewiseCubic spline() const {
    std::vector<double> c(4 * (n_ - 1));
    for (std::size_t i = 0; i + 1 < n_; ++i) {
      const double gi = i >= 1 ? gamma_[i - 1] : 0.0;       // f''(x_i)
      const double gj = i + 1 < n_ - 1 ? gamma_[i] : 0.0;   // f''(x_{i+1})
      const double h = h_[i];
      c[4 * i] = g_[i];
      c[4 * i + 1] = (g_[i + 1] - g_[i]) / h - h * (2.0 * gi + gj) / 6.0;
      c[4 * i + 2] = gi / 2.0;
      c[4 * i + 3] = (gj - gi) / (6.0 * h);
    }
    return {std::vector<double>(x_.begin(), x_.end()), std::move(c)};
  }

 private:
  std::span<const double> x_, y_;
  std::size_t n_, m_;
  std::vector<double> h_, r0_, r1_, p0_, p1_, p2_, qty_;
  std::vector<double> dd_, l1_, l2_, gamma_, g_, s0_, s1_, s2_;
  double lambda_ = 0.0;
};

}  // namespace detail

/// @brief A C² cubic interpolating spline, as scipy.interpolate.CubicSpline.
///
/// The slopes at the knots solve one tridiagonal system (Gaussian elimination with partial
/// pivoting, O(n)); the end conditions are SplineEnd::Natural (f'' = 0), SplineEnd::Clamped
/// (given f') or SplineEnd::NotAKnot (f''' continuous at the second and the last-but-one
/// knot, the default). With NotAKnot, 2 knots give the line and 3 knots the one parabola
/// through them, as scipy does.
///
/// @par Complexity
/// Construction O(n); evaluation O(log n), no allocation.
/// @ingroup filters
class CubicSpline {
 public:
  /// @brief An empty spline; it evaluates to NaN.
  CubicSpline() = default;
  /// @brief Interpolates (x, y).
  /// @param x the knots, finite and strictly increasing, at least 2
  /// @param y the values at the knots, finite, as many as x
  /// @param end the end conditions
  /// @param start_slope SplineEnd::Clamped only: dy/dx at x.front()
  /// @param end_slope SplineEnd::Clamped only: dy/dx at x.back()
  /// @throws duet::InvalidArgument for bad knots (naming the index) or non-finite slopes
  CubicSpline(std::span<const double> x, std::span<const double> y,
              SplineEnd end = SplineEnd::NotAKnot, double start_slope = 0.0,
              double end_slope = 0.0) {
    detail::require_knots(x, y, "CubicSpline");
    if (end == SplineEnd::Clamped) {
      detail::require(std::isfinite(start_slope), "CubicSpline", "start_slope is ",
                      start_slope, " (expected a finite value)");
      detail::require(std::isfinite(end_slope), "CubicSpline", "end_slope is ", end_slope,
                      " (expected a finite value)");
    }
    const std::vector<double> s = detail::cubic_slopes(x, y, end, start_slope, end_slope);
    piece_ = detail::hermite(x, y, s);
  }
  /// @brief The value at t.
  /// @param t where to evaluate (outside the knots: the end cubic)
  /// @return f(t)
  /// @rtsafe
  [[nodiscard]] double operator()(double t) const noexcept { return piece_(t); }
  /// @brief A derivative at t.
  /// @param t where to evaluate
  /// @param order 1, 2 or 3 (0 or below: the value; above 3: 0)
  /// @return the order-th derivative of f at t (at a knot, the right-hand piece's)
  /// @rtsafe
  [[nodiscard]] double derivative(double t, int order = 1) const noexcept {
    return piece_(t, order);
  }
  /// @return the knots (empty for a default-constructed spline).
  [[nodiscard]] std::span<const double> knots() const noexcept { return piece_.knots(); }

 private:
  friend class Spline;
  detail::PiecewiseCubic piece_;
};

/// @brief Akima's interpolating spline, as scipy.interpolate.Akima1DInterpolator (scipy 1.10).
///
/// A C¹ cubic Hermite spline whose slope at each knot is a weighted mean of the neighbouring
/// secant slopes m: t_i = (|m_{i+1} − m_i|·m_{i−1} + |m_{i−1} − m_{i−2}|·m_i) / (the sum of the
/// two weights), with two extra secants extrapolated linearly at each end; where both weights
/// vanish (below 1e-9 of the largest), t_i is the mean of m_{i−2} and m_{i+1}. It overshoots less
/// than a cubic spline near sudden changes. Unlike scipy, which returns NaN outside the knots,
/// it extrapolates with its end cubics; with 2 knots it is the line (scipy needs 3).
///
/// @par Complexity
/// Construction O(n); evaluation O(log n), no allocation.
/// @ingroup filters
class AkimaSpline {
 public:
  /// @brief An empty spline; it evaluates to NaN.
  AkimaSpline() = default;
  /// @brief Interpolates (x, y).
  /// @param x the knots, finite and strictly increasing, at least 2
  /// @param y the values at the knots, finite, as many as x
  /// @throws duet::InvalidArgument for bad knots, naming the index
  AkimaSpline(std::span<const double> x, std::span<const double> y) {
    detail::require_knots(x, y, "AkimaSpline");
    const std::size_t n = x.size();
    // Secants m[2 .. n], two extrapolated on each side (scipy's layout, n + 3 values).
    std::vector<double> m(n + 3);
    for (std::size_t i = 0; i + 1 < n; ++i) m[i + 2] = (y[i + 1] - y[i]) / (x[i + 1] - x[i]);
    if (n == 2) {
      m[0] = m[1] = m[3] = m[4] = m[2];
    } else {
      m[1] = 2.0 * m[2] - m[3];
      m[0] = 2.0 * m[1] - m[2];
      m[n + 1] = 2.0 * m[n] - m[n - 1];
      m[n + 2] = 2.0 * m[n + 1] - m[n];
    }
    std::vector<double> f1(n), f2(n), s(n);
    double largest = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      f1[i] = std::abs(m[i + 3] - m[i + 2]);
      f2[i] = std::abs(m[i + 1] - m[i]);
      largest = std::max(largest, f1[i] + f2[i]);
    }
    for (std::size_t i = 0; i < n; ++i) {
      const double f12 = f1[i] + f2[i];
      s[i] = f12 > 1e-9 * largest ? (f1[i] * m[i + 1] + f2[i] * m[i + 2]) / f12
                                  : 0.5 * (m[i + 3] + m[i]);
    }
    piece_ = detail::hermite(x, y, s);
  }
  /// @brief The value at t.
  /// @param t where to evaluate (outside the knots: the end cubic)
  /// @return f(t)
  /// @rtsafe
  [[nodiscard]] double operator()(double t) const noexcept { return piece_(t); }
  /// @brief A derivative at t.
  /// @param t where to evaluate
  /// @param order 1, 2 or 3 (0 or below: the value; above 3: 0)
  /// @return the order-th derivative of f at t (at a knot, the right-hand piece's)
  /// @rtsafe
  [[nodiscard]] double derivative(double t, int order = 1) const noexcept {
    return piece_(t, order);
  }
  /// @return the knots (empty for a default-constructed spline).
  [[nodiscard]] std::span<const double> knots() const noexcept { return piece_.knots(); }

 private:
  friend class Spline;
  detail::PiecewiseCubic piece_;
};

/// @brief The Catmull-Rom spline: a C¹ cubic Hermite spline with slopes
/// (y_{i+1} − y_{i−1}) / (x_{i+1} − x_{i−1}) at interior knots and the one-sided secants
/// (y_1 − y_0) / (x_1 − x_0) and (y_{n−1} − y_{n−2}) / (x_{n−1} − x_{n−2}) at the ends.
///
/// Local: moving one knot changes only the two pieces on each side of it.
///
/// @par Complexity
/// Construction O(n); evaluation O(log n), no allocation.
/// @ingroup filters
class CatmullRomSpline {
 public:
  /// @brief An empty spline; it evaluates to NaN.
  CatmullRomSpline() = default;
  /// @brief Interpolates (x, y).
  /// @param x the knots, finite and strictly increasing, at least 2
  /// @param y the values at the knots, finite, as many as x
  /// @throws duet::InvalidArgument for bad knots, naming the index
  CatmullRomSpline(std::span<const double> x, std::span<const double> y) {
    detail::require_knots(x, y, "CatmullRomSpline");
    const std::size_t n = x.size();
    std::vector<double> s(n);
    s[0] = (y[1] - y[0]) / (x[1] - x[0]);
    s[n - 1] = (y[n - 1] - y[n - 2]) / (x[n - 1] - x[n - 2]);
    for (std::size_t i = 1; i + 1 < n; ++i) s[i] = (y[i + 1] - y[i - 1]) / (x[i + 1] - x[i - 1]);
    piece_ = detail::hermite(x, y, s);
  }
  /// @brief The value at t.
  /// @param t where to evaluate (outside the knots: the end cubic)
  /// @return f(t)
  /// @rtsafe
  [[nodiscard]] double operator()(double t) const noexcept { return piece_(t); }
  /// @brief A derivative at t.
  /// @param t where to evaluate
  /// @param order 1, 2 or 3 (0 or below: the value; above 3: 0)
  /// @return the order-th derivative of f at t (at a knot, the right-hand piece's)
  /// @rtsafe
  [[nodiscard]] double derivative(double t, int order = 1) const noexcept {
    return piece_(t, order);
  }
  /// @return the knots (empty for a default-constructed spline).
  [[nodiscard]] std::span<const double> knots() const noexcept { return piece_.knots(); }

 private:
  friend class Spline;
  detail::PiecewiseCubic piece_;
};

/// @brief The penalised regression spline: the natural cubic smoothing spline that minimises
/// Σᵢ (yᵢ − f(xᵢ))² + λ·∫ f''(u)² du, as scipy.interpolate.make_smoothing_spline(x, y, lam=λ)
/// (whose objective is the same, without a constant factor).
///
/// Solved by Reinsch's algorithm: the minimiser is a natural cubic spline with knots at x,
/// its second derivatives γ at the interior knots solve the pentadiagonal, positive definite
/// system (R + λ·QᵀQ)·γ = Qᵀy (banded LDLᵀ, O(n)) and its values are y − λ·Q·γ.
/// λ = 0 interpolates (the natural cubic spline); λ → ∞ tends to the least-squares line.
///
/// With λ < 0 the penalty is chosen by generalised cross-validation: it minimises
/// GCV(λ) = n·RSS(λ) / (n − tr A(λ))², with A(λ) the hat matrix, over log λ: a grid in steps
/// of 0.25 decades of λ/λ₀ from 10⁻⁴ to 10⁴·n⁴, where λ₀ = tr R / tr QᵀQ (the two terms of the
/// system weigh the same), then golden-section search within one step either side of the
/// best grid point (to 1e-10 decades). The first minimum on the grid wins ties. tr A comes
/// from the central band of (R + λ·QᵀQ)⁻¹ (Hutchinson and de Hoog, 1985) without forming A,
/// O(n) per λ. With 2 knots the spline is the line through them (λ reported 0).
///
/// @par Complexity
/// Construction O(n) at a given λ, O(n·log n) with GCV (about 16·log₁₀ n + 80 fits);
/// evaluation O(log n), no allocation.
/// @ingroup filters
class SmoothingSpline {
 public:
  /// @brief An empty spline; it evaluates to NaN.
  SmoothingSpline() = default;
  /// @brief Fits the smoothing spline to (x, y).
  /// @param x the knots (data abscissae), finite and strictly increasing, at least 2
  /// @param y the data values, finite, as many as x
  /// @param lambda the roughness penalty λ ≥ 0; negative: chosen by GCV
  /// @throws duet::InvalidArgument for bad knots (naming the index) or λ NaN or +∞
  /// @throws duet::NumericalError if the banded system cannot be factorised
  SmoothingSpline(std::span<const double> x, std::span<const double> y, double lambda = -1.0) {
    detail::require_knots(x, y, "SmoothingSpline");
    detail::require(!std::isnan(lambda) && lambda != std::numeric_limits<double>::infinity(),
                    "SmoothingSpline", "lambda is ", lambda,
                    " (expected a finite value >= 0, or negative to choose it by GCV)");
    if (x.size() == 2) {
      const std::array<double, 2> s{(y[1] - y[0]) / (x[1] - x[0]), (y[1] - y[0]) / (x[1] - x[0])};
      piece_ = detail::hermite(x, y, s);
      lambda_ = lambda < 0.0 ? 0.0 : lambda;
      dof_ = 2.0;
      gcv_ = std::numeric_limits<double>::quiet_NaN();
      return;
    }
    detail::SmoothingSystem system(x, y);
    if (lambda < 0.0) lambda = choose_by_gcv(system, x.size());
    const bool ok = system.solve(lambda);
    detail::require<NumericalError>(ok, "SmoothingSpline", "the banded system at lambda = ",
                                    lambda, " could not be solved (not positive definite, "
                                    "or overflowing)");
    lambda_ = lambda;
    const double n = static_cast<double>(x.size());
    if (lambda > 0.0) {
      const double r = system.residual_dof();
      dof_ = n - r;
      gcv_ = n * system.rss() / (r * r);
    } else {
      dof_ = n;
      gcv_ = std::numeric_limits<double>::quiet_NaN();
    }
    piece_ = system.spline();
  }
  /// @brief The value at t.
  /// @param t where to evaluate (outside the knots: the end cubic)
  /// @return f(t)
  /// @rtsafe
  [[nodiscard]] double operator()(double t) const noexcept { return piece_(t); }
  /// @brief A derivative at t.
  /// @param t where to evaluate
  /// @param order 1, 2 or 3 (0 or below: the value; above 3: 0)
  /// @return the order-th derivative of f at t (at a knot, the right-hand piece's)
  /// @rtsafe
  [[nodiscard]] double derivative(double t, int order = 1) const noexcept {
    return piece_(t, order);
  }
  /// @return the penalty λ used (the GCV choice if one was asked for).
  [[nodiscard]] double lambda() const noexcept { return lambda_; }
  /// @return the effective degrees of freedom tr A(λ): n at λ = 0, towards 2 as λ → ∞.
  [[nodiscard]] double effective_dof() const noexcept { return dof_; }
  /// @return GCV(λ) = n·RSS / (n − tr A)² at the λ used (NaN at λ = 0 or with 2 knots).
  [[nodiscard]] double gcv() const noexcept { return gcv_; }
  /// @return the knots (empty for a default-constructed spline).
  [[nodiscard]] std::span<const double> knots() const noexcept { return piece_.knots(); }

 private:
  friend class Spline;

  static double choose_by_gcv(detail::SmoothingSystem& system, std::size_t n) {
    const double scale = system.scale();
    const auto score = [&](double u) {  // GCV at λ = scale·10^u; +∞ if it cannot be solved
      if (!system.solve(scale * std::pow(10.0, u))) return std::numeric_limits<double>::infinity();
      const double g = system.gcv();
      return std::isfinite(g) ? g : std::numeric_limits<double>::infinity();
    };
    constexpr double step = 0.25;
    const double lo = -4.0, hi = 4.0 + 4.0 * std::log10(static_cast<double>(n));
    const int steps = static_cast<int>(std::ceil((hi - lo) / step));
    double best_u = lo, best = score(lo);
    for (int k = 1; k <= steps; ++k) {
      const double u = lo + step * k;
      const double s = score(u);
      if (s < best) {
        best = s;
        best_u = u;
      }
    }
    // Golden-section search on [best_u − step, best_u + step].
    const double ratio = (std::sqrt(5.0) - 1.0) / 2.0;
    double a = best_u - step, b = best_u + step;
    double c = b - ratio * (b - a), d = a + ratio * (b - a);
    double fc = score(c), fd = score(d);
    while (b - a > 1e-10) {
      if (fc < fd) {
        b = d;
        d = c;
        fd = fc;
        c = b - ratio * (b - a);
        fc = score(c);
      } else {
        a = c;
        c = d;
        fc = fd;
        d = a + ratio * (b - a);
        fd = score(d);
      }
    }
    double u = 0.5 * (a + b);
    if (score(u) > best) u = best_u;  // never worse than the grid
    return scale * std::pow(10.0, u);
  }

  detail::PiecewiseCubic piece_;
  double lambda_ = 0.0;
  double dof_ = 0.0;
  double gcv_ = std::numeric_limits<double>::quiet_NaN();
};

/// @brief Any of the spline kinds behind one value type (all are piecewise cubics on their
/// knots, so this holds the pieces, not a pointer).
///
/// @par Complexity
/// Evaluation O(log n), no allocation.
/// @ingroup filters
class Spline {
 public:
  /// @brief An empty spline; it evaluates to NaN.
  Spline() = default;
  /// @brief Holds a cubic interpolating spline.
  /// @param s the spline
  /// @param end its ends (reported by kind())
  explicit Spline(const CubicSpline& s, SplineEnd end = SplineEnd::NotAKnot)
      : piece_(s.piece_),
        kind_(end == SplineEnd::Natural   ? SplineKind::Natural
              : end == SplineEnd::Clamped ? SplineKind::Clamped
                                          : SplineKind::NotAKnot) {}
  /// @brief Holds an Akima spline.
  /// @param s the spline
  explicit Spline(const AkimaSpline& s) : piece_(s.piece_), kind_(SplineKind::Akima) {}
  /// @brief Holds a Catmull-Rom spline.
  /// @param s the spline
  explicit Spline(const CatmullRomSpline& s) : piece_(s.piece_), kind_(SplineKind::CatmullRom) {}
  /// @brief Holds a smoothing spline.
  /// @param s the spline
  explicit Spline(const SmoothingSpline& s)
      : piece_(s.piece_), kind_(SplineKind::Penalized), lambda_(s.lambda_) {}

  /// @brief The value at t.
  /// @param t where to evaluate (outside the knots: the end cubic)
  /// @return f(t)
  /// @rtsafe
  [[nodiscard]] double operator()(double t) const noexcept { return piece_(t); }
  /// @brief A derivative at t.
  /// @param t where to evaluate
  /// @param order 1, 2 or 3 (0 or below: the value; above 3: 0)
  /// @return the order-th derivative of f at t (at a knot, the right-hand piece's)
  /// @rtsafe
  [[nodiscard]] double derivative(double t, int order = 1) const noexcept {
    return piece_(t, order);
  }
  /// @brief Evaluates at every t (convenience; allocates the result).
  /// @param t where to evaluate
  /// @return f(t) for every entry of t
  [[nodiscard]] Vector evaluate(const Vector& t) const {
    Vector out(t.size());
    for (Index i = 0; i < t.size(); ++i) out[i] = piece_(t[i]);
    return out;
  }
  /// @return the kind held (SplineKind::NotAKnot for an empty spline).
  [[nodiscard]] SplineKind kind() const noexcept { return kind_; }
  /// @return SplineKind::Penalized: the penalty used (the GCV choice if asked for); else 0.
  [[nodiscard]] double lambda() const noexcept { return lambda_; }
  /// @return the knots (empty for an empty spline).
  [[nodiscard]] std::span<const double> knots() const noexcept { return piece_.knots(); }

 private:
  detail::PiecewiseCubic piece_;
  SplineKind kind_ = SplineKind::NotAKnot;
  double lambda_ = 0.0;
};

/// @brief Fits the spline of `params.kind` through (or, for SplineKind::Penalized, near)
/// (x, y).
/// @param x the knots, finite and strictly increasing, at least 2
/// @param y the values at the knots, finite, as many as x
/// @param params the kind and its settings
/// @return the spline
/// @throws duet::InvalidArgument for bad knots (fewer than 2, not strictly increasing,
///         non-finite, sizes differ), naming the index, or bad settings (naming the field)
/// @par Complexity
/// O(n), or O(n·log n) for SplineKind::Penalized with λ chosen by GCV.
/// @ingroup filters
inline Spline make_spline(std::span<const double> x, std::span<const double> y,
                          const SplineParams& params = {}) {
  detail::require_knots(x, y, "make_spline");
  switch (params.kind) {
    case SplineKind::Natural:
      return Spline(CubicSpline(x, y, SplineEnd::Natural), SplineEnd::Natural);
    case SplineKind::Clamped:
      detail::require(std::isfinite(params.start_slope), "make_spline",
                      "SplineParams::start_slope is ", params.start_slope,
                      " (expected a finite value)");
      detail::require(std::isfinite(params.end_slope), "make_spline",
                      "SplineParams::end_slope is ", params.end_slope,
                      " (expected a finite value)");
      return Spline(CubicSpline(x, y, SplineEnd::Clamped, params.start_slope, params.end_slope),
                    SplineEnd::Clamped);
    case SplineKind::NotAKnot:
      return Spline(CubicSpline(x, y, SplineEnd::NotAKnot), SplineEnd::NotAKnot);
    case SplineKind::Akima: return Spline(AkimaSpline(x, y));
    case SplineKind::CatmullRom: return Spline(CatmullRomSpline(x, y));
    case SplineKind::Penalized:
      detail::require(!std::isnan(params.lambda) &&
                          params.lambda != std::numeric_limits<double>::infinity(),
                      "make_spline", "SplineParams::lambda is ", params.lambda,
                      " (expected a finite value >= 0, or negative to choose it by GCV)");
      return Spline(SmoothingSpline(x, y, params.lambda));
  }
  throw InvalidArgument(detail::message("make_spline: SplineParams::kind is ",
                                        static_cast<int>(params.kind),
                                        " (expected a SplineKind)"));
}

}  // namespace duet
