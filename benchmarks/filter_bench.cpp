// Fitting the splines the filters are built on, and the filters on a whole take. The spline
// cases have peers in scipy: benchmarks/peers/splines.py runs both side by side.
#include <duet/data/defense.hpp>
#include <duet/filter/emotions.hpp>
#include <duet/filter/spline.hpp>

#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

namespace {

// The data splines.py fits too: x = linspace(0, 10, n), y = sin x + 0.1 sin 37x + 0.05 cos 101x.
struct Curve {
  std::vector<double> x, y;
  explicit Curve(long n) : x(static_cast<std::size_t>(n)), y(static_cast<std::size_t>(n)) {
    for (long i = 0; i < n; ++i) {
      const double t = 10.0 * static_cast<double>(i) / static_cast<double>(n - 1);
      x[static_cast<std::size_t>(i)] = t;
      y[static_cast<std::size_t>(i)] = std::sin(t) + 0.1 * std::sin(37.0 * t) + 0.05 * std::cos(101.0 * t);
    }
  }
};

void BM_SmoothingSpline_Gcv(benchmark::State& state) {
  const Curve c(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(duet::SmoothingSpline(c.x, c.y).lambda());
}
BENCHMARK(BM_SmoothingSpline_Gcv)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);

void BM_SmoothingSpline_Lambda(benchmark::State& state) {
  const Curve c(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(duet::SmoothingSpline(c.x, c.y, 1e-3)(5.0));
}
BENCHMARK(BM_SmoothingSpline_Lambda)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);

void BM_CubicSpline_NotAKnot(benchmark::State& state) {
  const Curve c(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(duet::CubicSpline(c.x, c.y)(5.0));
}
BENCHMARK(BM_CubicSpline_NotAKnot)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);

void BM_AkimaSpline(benchmark::State& state) {
  const Curve c(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(duet::AkimaSpline(c.x, c.y)(5.0));
}
BENCHMARK(BM_AkimaSpline)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);

// A whole emotion on the defense take's Nao (320 frames × 26 joints).
void BM_Sadness_Defense(benchmark::State& state) {
  const duet::Recording responder = duet::defense().responder;
  const duet::Sadness sadness;
  for (auto _ : state) benchmark::DoNotOptimize(sadness.apply(responder).frames.data());
}
BENCHMARK(BM_Sadness_Defense)->Unit(benchmark::kMillisecond);

}  // namespace
