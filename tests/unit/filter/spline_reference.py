#!/usr/bin/env python3
"""Prints the scipy reference values pasted into tests/unit/filter/spline_test.cpp.

Run (Debian's python3-scipy 1.10.1, numpy 1.24):
  env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE /usr/bin/python3 tests/unit/filter/spline_reference.py

Every input is printed with 17 significant digits, so the C++ test fits exactly the same
doubles. Values and the first three derivatives are at off-knot points, two of them outside
the knots (extrapolation with the end polynomial, scipy's default for CubicSpline and BSpline;
Akima1DInterpolator returns NaN there, so its pieces are re-wrapped in a PPoly that
extrapolates, which is what duet's AkimaSpline does).
"""
import numpy as np
import scipy
from scipy.interpolate import (Akima1DInterpolator, CubicSpline, PPoly,
                               make_smoothing_spline)


def cpp(name, values):
    body = ", ".join(f"{v:.17g}" for v in values)
    print(f"const std::vector<double> {name} = {{{body}}};")


def table(name, f, t):
    rows = [f(t, nu) for nu in range(4)]
    for nu, r in enumerate(rows):
        cpp(f"{name}_d{nu}", r)


print(f"// scipy {scipy.__version__}, numpy {np.__version__}")

# Interpolation data: 8 unevenly spaced knots.
x = np.array([0.0, 0.7, 1.5, 2.1, 3.0, 3.4, 4.6, 5.0])
y = np.array([0.3, -0.2, 1.1, 0.8, -0.5, 0.0, 1.7, 1.2])
t = np.array([-0.5, 0.35, 1.0, 2.05, 2.9, 3.7, 4.99, 5.6])
cpp("knots_x", x)
cpp("knots_y", y)
cpp("at", t)

for name, bc in [("natural", "natural"), ("not_a_knot", "not-a-knot"),
                 ("clamped", ((1, 0.5), (1, -1.0)))]:
    s = CubicSpline(x, y, bc_type=bc)
    table(name, lambda tt, nu: s(tt, nu), t)

ak = Akima1DInterpolator(x, y)
ak_pp = PPoly(ak.c, ak.x, extrapolate=True)
table("akima", lambda tt, nu: ak_pp(tt, nu), t)

# Akima with a flat stretch (equal secants), where the weights vanish.
xf = np.array([0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
yf = np.array([0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 3.0])
tf = np.array([0.5, 1.5, 2.5, 3.25, 4.5, 5.5])
akf = PPoly(Akima1DInterpolator(xf, yf).c, xf, extrapolate=True)
cpp("flat_x", xf)
cpp("flat_y", yf)
cpp("flat_at", tf)
table("akima_flat", lambda tt, nu: akf(tt, nu), tf)

# Smoothing data: 40 noisy samples of a smooth curve at jittered abscissae.
rng = np.random.default_rng(5)
n = 40
xs = np.sort(np.arange(n) * 0.25 + rng.uniform(-0.08, 0.08, n))
ys = np.sin(xs) + 0.3 * np.cos(2.3 * xs) + rng.normal(scale=0.15, size=n)
ts = np.array([-0.3, 0.51, 2.22, 4.9, 7.77, 9.4, 10.3])
cpp("noisy_x", xs)
cpp("noisy_y", ys)
cpp("noisy_at", ts)
for lam in (0.01, 0.5, 20.0):
    s = make_smoothing_spline(xs, ys, lam=lam)
    tag = f"{lam:g}".replace(".", "p")
    table(f"smooth_{tag}", lambda tt, nu: s(tt, nu), ts)


# scipy's GCV choice (lam=None): minimize_scalar, bounded to [0, n], on a linear scale.
def gcv(lam):
    s = make_smoothing_spline(xs, ys, lam=lam)
    # tr A by columns of the hat matrix (small n): A e_k is the fit to the k-th unit vector.
    tr = sum(make_smoothing_spline(xs, np.eye(n)[k], lam=lam)(xs[k]) for k in range(n))
    rss = np.sum((ys - s(xs)) ** 2)
    return n * rss / (n - tr) ** 2, tr


# make_smoothing_spline does not return the λ it chose: record it by wrapping scipy's own
# GCV search (the module-level function make_smoothing_spline calls).
import scipy.interpolate._bsplines as bsplines  # noqa: E402
chosen = []
search = bsplines._compute_optimal_gcv_parameter
bsplines._compute_optimal_gcv_parameter = lambda *a: chosen.append(search(*a)) or chosen[-1]
s_none = make_smoothing_spline(xs, ys)
bsplines._compute_optimal_gcv_parameter = search
lam_scipy = chosen[0]
assert np.max(np.abs(make_smoothing_spline(xs, ys, lam=lam_scipy)(ts) - s_none(ts))) == 0.0
g, tr = gcv(lam_scipy)
print(f"const double scipy_gcv_lambda = {lam_scipy:.17g};")
print(f"const double scipy_gcv_score = {g:.17g};")
print(f"const double scipy_gcv_dof = {tr:.17g};")
