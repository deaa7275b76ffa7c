// The live step of duet::PhaseMapper on a 300-state template: the goal is at most 2 µs
// per step (numpy, dense over the states, takes tens of µs: benchmarks/peers/phase.py runs
// both side by side).
//
// BM_PhaseMapper_Step/<p>/<beam>: p user features (24 or 6), q = 24 responder channels,
// max_skip 4 and a template at the medoid's full rate (Template::Params::resolution 1, so 300
// states); beam 6 is Params::beam = 1e-6 (the default), beam 0 is the exact filter (every
// state kept). The mapper is fitted on 5 seeded synthetic takes of 300 frames (smooth
// curves of a time-warped phase, plus noise); the held-out take (another seed) is stepped
// frame by frame, cycling through it with a reset at its end. Counter `states` is the mean
// number of states in the beam per step. The user-offset estimate is on, as by default
// (Params::user_offset_prior 100).
//
// BM_PhaseMapper_Plain/<p>: the same without the user-offset estimate (user_offset_prior ∞:
// the plain template HMM, the filter numpy's peer runs).
//
// BM_PhaseMapper_Blend/<p>: the same as Step with the nearest-neighbour blend on
// (Params::nearest_weight 0.3, nearest_count 20; 1,500 training frames, about 5 per state).
//
//   build/bench/benchmarks/duet_benchmarks --benchmark_filter=BM_PhaseMapper
//   env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE /usr/bin/python3 benchmarks/peers/phase.py
//       --bench build/bench/benchmarks/duet_benchmarks
//
// Built with -DEIGEN_RUNTIME_NO_MALLOC and without NDEBUG (standalone only: every translation
// unit of a program must agree on it), the timed loop also runs with Eigen's allocations
// forbidden, so a step that allocates fails an assertion.
#include <duet/core/random.hpp>
#include <duet/core/types.hpp>
#include <duet/map/phase_mapper.hpp>

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <vector>

namespace {

constexpr duet::Index template_frames = 300, responder_channels = 24, training_takes = 5;

// One take of `frames` frames: channel c of each person is sin(2π(f_c·φ + o_c)) of the phase
// φ(u) = u + a·sin(2πu)/(2π), u = t/(frames − 1), a time warp that never runs backwards
// (|a| < 1) and differs per take, plus N(0, 0.05²) sensor noise. The frequencies f_c ∈ [0.5, 2]
// and offsets o_c are the same in every take (seed 12345: the same bodies).
struct Take {
  duet::Matrix user, responder;
};

Take take(duet::Index p, duet::Index frames, std::uint64_t seed) {
  duet::Rng bodies(12345);
  const auto curve = [&bodies](duet::Index rows) {
    duet::Matrix c(rows, 2);  // frequency, offset
    for (duet::Index i = 0; i < rows; ++i) {
      c(i, 0) = 0.5 + 1.5 * duet::uniform01(bodies);
      c(i, 1) = duet::uniform01(bodies);
    }
    return c;
  };
  const duet::Matrix user_curve = curve(p), responder_curve = curve(responder_channels);
  duet::Rng rng(seed);
  const double warp = 0.6 * duet::uniform01(rng) - 0.3;
  Take out{duet::Matrix(p, frames), duet::Matrix(responder_channels, frames)};
  constexpr double tau = 2.0 * std::numbers::pi;
  for (duet::Index t = 0; t < frames; ++t) {
    const double u = static_cast<double>(t) / static_cast<double>(frames - 1);
    const double phase = u + warp * std::sin(tau * u) / tau;
    for (duet::Index c = 0; c < p; ++c)
      out.user(c, t) = std::sin(tau * (user_curve(c, 0) * phase + user_curve(c, 1))) +
                       0.05 * duet::standard_normal(rng);
    for (duet::Index c = 0; c < responder_channels; ++c)
      out.responder(c, t) =
          std::sin(tau * (responder_curve(c, 0) * phase + responder_curve(c, 1))) +
          0.05 * duet::standard_normal(rng);
  }
  return out;
}

// The mapper for p user features, the given beam, blend weight and user-offset prior (the
// default's unless given), fitted on takes with seeds 1..5.
duet::PhaseMapper fitted(duet::Index p, double beam, double nearest_weight = 0.0,
                         double user_offset_prior =
                             duet::PhaseMapper::Params{}.user_offset_prior) {
  std::vector<duet::Matrix> users, responders;
  for (duet::Index k = 0; k < training_takes; ++k) {
    Take demo = take(p, template_frames, static_cast<std::uint64_t>(k + 1));
    users.push_back(std::move(demo.user));
    responders.push_back(std::move(demo.responder));
  }
  duet::PhaseMapper::Params params;
  params.templates.resolution = 1.0;
  params.max_skip = 4;
  params.beam = beam;
  params.nearest_weight = nearest_weight;
  params.user_offset_prior = user_offset_prior;
  duet::PhaseMapper mapper(params);
  mapper.fit(users, responders);
  if (mapper.states() != template_frames) {
    std::fprintf(stderr, "phase_bench: the template has %ld states (expected %ld)\n",
                 static_cast<long>(mapper.states()), static_cast<long>(template_frames));
    std::abort();
  }
  return mapper;
}

// Steps `mapper` through a held-out take for as long as the benchmark runs; counter `states`.
void step_through(benchmark::State& state, const duet::PhaseMapper& mapper, duet::Index p) {
  const duet::Matrix stream = take(p, template_frames, 100).user;  // held out
  duet::PhaseMapper::State s = mapper.initial_state();
  duet::Vector y(responder_channels);
  duet::Index t = 0;
  double width = 0.0;
#ifdef EIGEN_RUNTIME_NO_MALLOC
  Eigen::internal::set_is_malloc_allowed(false);
#endif
  for (auto _ : state) {
    mapper.step(s, stream.col(t), y);
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
    width += static_cast<double>(s.last - s.first + 1);
    if (++t == stream.cols()) {
      t = 0;
      mapper.reset(s);
    }
  }
#ifdef EIGEN_RUNTIME_NO_MALLOC
  Eigen::internal::set_is_malloc_allowed(true);
#endif
  state.SetItemsProcessed(state.iterations());
  state.counters["states"] = width / static_cast<double>(state.iterations());
}

void BM_PhaseMapper_Step(benchmark::State& state) {
  const duet::Index p = state.range(0);
  const double beam =
      state.range(1) == 0 ? 0.0 : std::pow(10.0, -static_cast<double>(state.range(1)));
  step_through(state, fitted(p, beam), p);
  char label[32];
  std::snprintf(label, sizeof label, beam == 0.0 ? "exact" : "beam %g", beam);
  state.SetLabel(label);
}
// The default beam's argument: its exponent (6 for 1e-6), which names it only while the
// default is a power of ten; otherwise the benchmarks stop here rather than time another beam.
long default_beam_exponent() {
  const double beam = duet::PhaseMapper::Params{}.beam;
  const long exponent = std::lround(-std::log10(beam));
  if (std::abs(std::pow(10.0, -static_cast<double>(exponent)) - beam) > 1e-9 * beam) {
    std::fprintf(stderr, "phase_bench: the default beam %g is not a power of ten\n", beam);
    std::abort();
  }
  return exponent;
}
// The default beam beside the exact filter's 0.
BENCHMARK(BM_PhaseMapper_Step)->ArgsProduct({{24, 6}, {default_beam_exponent(), 0}});

void BM_PhaseMapper_Plain(benchmark::State& state) {
  const duet::Index p = state.range(0);
  constexpr double never = std::numeric_limits<double>::infinity();
  step_through(state, fitted(p, duet::PhaseMapper::Params{}.beam, 0.0, never), p);
}
BENCHMARK(BM_PhaseMapper_Plain)->Arg(24)->Arg(6);

void BM_PhaseMapper_Blend(benchmark::State& state) {
  const duet::Index p = state.range(0);
  step_through(state, fitted(p, duet::PhaseMapper::Params{}.beam, 0.3), p);
}
BENCHMARK(BM_PhaseMapper_Blend)->Arg(24)->Arg(6);

}  // namespace
